// Motion from other formats: FBX, glTF 2.0 (.gltf, .glb) and COLLADA (.dae), read through assimp
// into the same file form as a BVH (BvhDocument), so that every command that takes a BVH clip
// (info, convert, retarget, windows, transfer, ...) takes them too.
//
// What becomes the skeleton: the nodes an animation channel moves and the nodes a mesh is
// skinned to (its bones), plus leaf nodes without meshes hanging from them (as End Sites). Other
// nodes are folded: nodes above the skeleton (a scene root, an `Armature`, a `Z_UP` turn, a
// centimetre scale, or an armature node keyed with one pose for the whole clip, as Blender's FBX
// export writes it) into the roots, nodes between two joints into the lower one, and assimp's
// FBX pivot helpers (`X_$AssimpFbx$_Translation`, `_PreRotation`, ... which assimp makes when a
// pivot cannot be baked, and which may carry the animation) into the joint they belong to. Every
// frame, each node's world transform is taken from the animation (keys interpolated linearly,
// rotations by slerp, at the frame times), and each joint's BVH rotation and offset are read off
// its own and its skeleton parent's world transforms: positions are in the file's world units
// (every scale above the skeleton applied), so what the clip does in the world is what the
// BvhDocument does, whatever the file's pivots, rest rotations or units. A joint gets translation
// channels when it is a root or its offset moves during the clip.
//
// Frames: the animation's keys give the rate (the channel with the most keys: its span over its
// key count when they are evenly spaced, else their median spacing; a round rate when within
// float rounding of one, so a file's own rounded frame time such as 0.016667 s is kept);
// SceneImportOptions::fps overrides. A file without animation gives one frame, its rest pose.
//
// COLLADA joints take the node's name, not its id (Blender's ids carry the armature's name).
//
// Checked by round trip: glTF written by `mocap convert` (tests/mocap/scene_test.cpp), and FBX and
// COLLADA written by Blender 3.4 from corpus BVH files (the `scene_blender_oracle` test, where
// Blender is installed). Assimp 5.2's own FBX and COLLADA exports of a BVH do not read back
// (binary FBX fails to tokenize, ASCII FBX loses the root joint and keeps one key per second,
// COLLADA fails to resolve its matrices), so they are not used.
#pragma once

#include <string>
#include <vector>

#include "mocap/bvh.h"

namespace mocap {

struct SceneImportOptions {
  // The animation to read: its name, or its index as text ("0"); empty = the first.
  std::string animation;
  // Frames per second to sample at; 0 = from the keys (see above).
  double fps = 0.0;
};

struct SceneImportReport {
  std::string format;                   // "glTF", "FBX", "COLLADA", ... (assimp's importer)
  std::vector<std::string> animations;  // every animation's name, in file order
  std::string animation;                // the one read ("" when the file has none)
  double fps = 0.0;                     // the rate sampled at
  std::vector<std::string> folded;      // helper and in-between nodes folded into joints
};

// A scene path may end in `#ANIMATION`, an animation's name or index (`hero.glb#run`,
// `hero.glb#2`), so that every command that takes a clip can read any animation of a file
// that holds several. Splits PATH into the file and the animation when it ends so, the part
// before the last '#' has a scene extension, and PATH itself names no file; else returns
// false with *file = PATH and *animation empty.
bool SplitSceneAnimation(const std::string& path, std::string* file, std::string* animation);

// True for the extensions ImportScene reads: .fbx, .gltf, .glb, .dae (any case), with or
// without a `#ANIMATION` suffix.
bool IsSceneFile(const std::string& path);

// Reads the file through assimp; a `#ANIMATION` suffix of the path chooses the animation (as
// SceneImportOptions::animation, which must then be empty or the same). Throws mocap::IoError
// when it cannot be opened, mocap::Error (starting with the path) when assimp refuses it, when
// the animation asked for does not exist (the message lists those it has), or when no node is
// animated or skinned (nothing to call a skeleton).
BvhDocument ImportScene(const std::string& path, const SceneImportOptions& options = {},
                        SceneImportReport* report = nullptr);

// Any clip: ImportScene for IsSceneFile paths, ReadBvhFile otherwise ("-" is standard input,
// BVH). `options` are the BVH reader's: a scene always gives at least one frame (its rest pose
// when it has no animation), so require_frames holds for it, and it collects no warnings.
// `report`, if given, is filled for a scene file and left alone for a BVH file.
BvhDocument ReadMotionFile(const std::string& path, const BvhReadOptions& options = {},
                           SceneImportReport* report = nullptr);

}  // namespace mocap
