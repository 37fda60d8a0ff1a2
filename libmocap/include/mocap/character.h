// A user's skinned glTF character, animated by a motion: `mocap convert IN.bvh --onto
// CHARACTER.glb -o OUT.glb` and `mocap transfer ... --onto CHARACTER.glb`.
//
// Reading: the .glb's JSON and binary chunks are kept as they are. The joints of every skin
// (their union: a character with one skin per mesh lists the same joints in each) become a
// rig: a skeleton in the scene's world frame (glTF's units and its Y up, after every node above
// the joints, such as a Z_UP node or a scale), whose rest pose is the nodes' own transforms.
// Its joints are matched to mocap21 by the same presets, matching by meaning and `--map` files
// as BVH rigs (retarget.h). A detected map must describe a standing body (the head above the
// hips, within 45 degrees of +Y, and the feet below them): a quadruped whose names look human
// (the Khronos Fox) is refused, and takes a map file when the user wants it anyway.
//
// Animating: the motion goes onto the rig by CanonicalToRig (retarget.h), which gives each rig
// joint a world rotation and position each frame. Every node of the character then moves
// rigidly with its nearest joint at or above it, and each joint's new local rotation (and, where
// it moves, translation) is what its glTF parent node implies. A mapped joint whose glTF parent
// is not the joint of its canonical parent (RobotExpressive's feet hang from the root, not from
// the shins) follows that canonical parent's joint, so its translation is animated too.
// Joints the map does not name keep their rest pose. Feet: where the character's legs are
// proportioned otherwise than the motion's, or its lowest foot joint is not a toe, a planted
// foot would float or sink; on the motion's contact frames the body is raised or lowered by the
// mean of what the planted feet are off their rest height (the lower of ankle and toe), smoothed
// over 5 frames, so that no bone turns away from the motion's direction.
// The result is one new animation, appended: its key times, rotations and translations are appended
// to the binary buffer, behind the bytes already there, and every existing accessor, buffer view,
// mesh, material, texture, image, skin and animation is left as it was (the same JSON, the same
// bytes at the same offsets). Joint nodes given by a `matrix` are rewritten as translation,
// rotation and scale (glTF does not allow animating a matrix node); nothing else changes.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mocap/gltf.h"
#include "mocap/motion.h"
#include "mocap/retarget.h"
#include "mocap/skeleton.h"

namespace mocap {

struct CharacterOptions {
  // The character's joints by canonical (mocap21) joint; empty source list = DetectJointMap on
  // the character's joints, which must then stand as a humanoid (see above). Default: detect.
  JointMap map;
};

struct CharacterReport {
  std::string preset;               // the character's map ("by-meaning", "file:...")
  std::string alignment;            // "rest" or "frame0" (CanonicalToRig's alignment pose)
  double root_scale = 0.0;          // character leg length / canonical leg length
  std::string root_carrier;         // the joint whose translation moves the body
  std::vector<std::string> driven;  // "joint <- canonical joint"
  std::vector<std::string> kept;    // joints that keep their rest pose
  // Joints that follow another joint than their glTF parent: "Foot.L follows LowerLeg.L
  // (its glTF parent is Bone)".
  std::vector<std::string> reparented;
  std::string animation;     // the new animation's name (made unique among the file's)
  int animation_index = -1;  // its index in the file's animations
  int frames = 0;
  int channels = 0;              // animation channels written
  double height = 0.0;           // rest-pose height of the character (world units, along +Y)
  double units_to_metres = 0.0;  // the character's world units (glTF: 1)
  // Feet on the canonical motion's contact frames (a leg's frames wholly in contact): how far
  // the lower of the character's ankle and toe is from its rest height, in the character's
  // units, before and after the feet are put on the ground (mean and worst).
  int contact_frames = 0;
  double foot_lift_before_mean = 0.0, foot_lift_before_worst = 0.0;
  double foot_lift_mean = 0.0, foot_lift_worst = 0.0;
};

class GltfCharacter {
 public:
  // Reads a binary glTF (.glb) character with at least one skin and checks its joint map.
  // Throws IoError (unreadable file), ParseError (a JSON chunk that is not JSON: its line and
  // column), mocap::Error (not a .glb, a broken chunk layout, a node tree with a cycle, a
  // transform that is not finite, no skin), SkeletonError (no map fits, not a standing humanoid),
  // every message starting with the file's name. A .gltf (JSON) file is refused with a note on
  // packing it into a .glb.
  static GltfCharacter Read(const std::string& path, const CharacterOptions& options = {});

  GltfCharacter(GltfCharacter&&) noexcept;
  GltfCharacter& operator=(GltfCharacter&&) noexcept;
  ~GltfCharacter();

  const std::string& path() const;
  // The skin joints (union of the skins), parents before children, with their rest pose as
  // offsets in the world frame of the scene (glTF units, Y up), in the glTF hierarchy (each
  // joint's parent is its nearest joint ancestor). Names are the nodes' ("node N" when a node
  // has none; a repeated name gets "#N", N its node index).
  const Skeleton& skeleton() const;
  // glTF node index of each skeleton joint.
  const std::vector<int>& nodes() const;
  const JointMap& map() const;

  // The character's .glb bytes with each clip (a mocap21 motion, e.g. Retarget's output or a
  // decoded transfer) as one more animation, in order, named after the clip (" 2", " 3", ...
  // appended when the file already has an animation of that name; "mocap" for no name).
  // `reports` (may be null) gets one report per clip. Throws mocap::Error on no clip, an empty
  // or non-finite motion, or a joint count that is not mocap21's.
  std::string Animate(const std::vector<GltfClip>& clips,
                      std::vector<CharacterReport>* reports = nullptr) const;
  // Animate, written atomically to `path` (which must end in .glb).
  void AnimateToFile(const std::vector<GltfClip>& clips, const std::string& path,
                     std::vector<CharacterReport>* reports = nullptr) const;

 private:
  struct Impl;
  explicit GltfCharacter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mocap
