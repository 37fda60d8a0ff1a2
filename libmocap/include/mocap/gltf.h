// glTF 2.0 export of a skeleton and its motions as an animated, skinned character.
//
// Layout of the file: one node per joint (End Sites included), named after the joint, with
// translation and rotation only (never a matrix), parented as in the skeleton; the root joint
// is a node of the scene (a skeleton with several roots gets one extra, untransformed node
// "Armature" above them, so the joints share a common root as the spec requires). One skin
// lists every joint in skeleton order with column-major inverse bind matrices of the rest pose
// (identity local rotations, skeleton offsets). Optionally one mesh, made here: a tapered box
// per bone from a joint to each child, skinned with weight 1 to the joint the bone hangs from,
// on a node of its own at the scene root (no box leaves a root with a single child: such a
// root is a placement joint, like Bandai-Namco's joint_Root on the floor). Each clip becomes one
// animation: one rotation sampler per joint (unit quaternions, sign-continuous from key to key),
// one translation sampler per joint whose translation moves or differs from its rest offset, key
// times f * frame_time.
//
// Units and axes: glTF is metres, Y up, the character facing +Z. Translations are multiplied by
// units_to_metres (0.01 for centimetre BVH files; the caller decides), and `orientation` is
// applied at the roots to turn the source axes into glTF's (identity for Y-up, +Z-forward data).
// Node default transforms are the rest pose.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "mocap/motion.h"
#include "mocap/skeleton.h"

namespace mocap {

enum class GltfInterpolation { kLinear, kStep };

struct GltfOptions {
  // Scale from source units to metres. Default 1 (source already in metres); use 0.01 for
  // centimetres.
  double units_to_metres = 1.0;
  // Rotation taking source axes to glTF axes (Y up, +Z forward), applied at the roots.
  // Default identity. For a Z-up source use GltfZUpToYUp().
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  // Key interpolation of every sampler. Default kLinear.
  GltfInterpolation interpolation = GltfInterpolation::kLinear;
  // Write the tapered-box body mesh and its skin. Default true (skeleton-only files show
  // nothing in most viewers).
  bool mesh = true;
  // Body thickness: box width at a bone's start as a fraction of the bone's length, capped
  // by max_bone_width_m (metres). Defaults 0.25 and 0.12.
  double bone_width_ratio = 0.25;
  double max_bone_width_m = 0.12;
  // Value of asset.generator. Default "mocap-style libmocap".
  std::string generator = "mocap-style libmocap";
};

// One named motion of the skeleton; becomes one glTF animation.
struct GltfClip {
  std::string name;
  Motion motion;
};

// A guess for GltfOptions::units_to_metres from the rest pose's size: GuessLengthUnit (ops.h)
// of the largest extent of the rest joint positions (so CMU, Xia, PyMO and fairmotion figures
// come out at human height); for a size no human unit explains, 0.01 above 4 units (no person
// is 4 m tall), else 1. Callers that know the units should say so instead.
double GuessUnitsToMetres(const Skeleton& skeleton);

// -90 degrees about X: Z-up data (Blender, 3ds Max) to Y up.
Eigen::Quaterniond GltfZUpToYUp();

// Builds the file in memory. binary = true gives the .glb bytes; binary = false gives the
// .gltf JSON whose buffer refers to `bin_uri` and fills *bin with that buffer's bytes.
// Throws mocap::UsageError on no clips, a joint count that differs from the skeleton or a bad
// option; mocap::Error on a clip with no frames, a frame time that is not positive and finite,
// or a non-finite value (the message names the clip, frame and joint). Before anything is
// returned or written, the whole model is checked against what glTF 2.0 requires: node
// transforms finite; every accessor non-empty, inside its buffer, its float data finite (a
// source value too large for a 32-bit float is caught here), min and max present on POSITION
// attributes and animation key times and, wherever given, finite and equal to the data's. A
// failure throws mocap::Error naming the accessor, so no invalid file is ever written.
std::string ExportGltfString(const Skeleton& skeleton, const std::vector<GltfClip>& clips,
                             const GltfOptions& options, bool binary,
                             const std::string& bin_uri = "", std::string* bin = nullptr);

// Writes PATH by its extension: ".glb" one binary file, ".gltf" the JSON plus PATH-stem.bin
// beside it (both atomic, the .bin first). Other extensions throw mocap::UsageError.
void ExportGltfFile(const std::string& path, const Skeleton& skeleton,
                    const std::vector<GltfClip>& clips, const GltfOptions& options = {});

// The same as ExportGltfFile.
void ExportGltf(const std::string& path, const Skeleton& skeleton,
                const std::vector<GltfClip>& clips, const GltfOptions& options = {});
// One clip, named "clip".
void ExportGltf(const std::string& path, const Skeleton& skeleton, const Motion& motion,
                const GltfOptions& options = {});

}  // namespace mocap
