// Retargeting: any source skeleton's motion onto a canonical skeleton (mocap21 or mvn23).
//
// A JointMap names, for every joint of the target skeleton, the source joint that drives it
// ("" = unmapped). Presets are recognized from joint names (Bandai-Namco, CMU cgspeed, Xsens
// MVN, Mixamo with any `mixamorigN:` prefix, Xia / deep-motion-editing, zzzark); anything else
// takes a user map file (JSON, see LoadJointMap).
//
// Method (docs/features.md): the source is posed by forward kinematics; its world frame is
// turned so that its up axis (hips to head, averaged over the clip, snapped to an axis) is +Y.
// Each target joint's world rotation is fitted to the directions from the mapped joint to its
// mapped children (several children: least-squares fit of all of them, which fixes twist;
// one child: the smallest swing from a twist reference). The twist reference is the source
// joint's own world rotation times a constant alignment rotation measured once, in the
// source's rest pose when that pose is a standing body (T-pose, A-pose) and at the first frame
// otherwise (Bandai-Namco's identity pose has bones along X), so differing rest conventions do
// not leak into the result. Unmapped target joints between mapped ones (mvn23's Chest2 and
// Chest3 from a two-segment spine) lie on the straight line of the source segment and take an
// equal share of its twist. Bone lengths are the target's. The root (Hips) translation is the
// source's, scaled by target leg length / source leg length (this also converts units), and
// shifted so that the floor (found from the feet, see FloorHeight) is at y = 0.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "mocap/motion.h"
#include "mocap/skeleton.h"

namespace mocap {

enum class RetargetTarget { Mocap21, Mvn23 };
std::string_view RetargetTargetName(RetargetTarget t);      // "mocap21", "mvn23"
RetargetTarget ParseRetargetTarget(std::string_view name);  // throws UsageError
// The canonical skeleton of a target (Mocap21Skeleton() or Mvn23Skeleton()).
Skeleton TargetSkeleton(RetargetTarget t);

struct JointMap {
  RetargetTarget target = RetargetTarget::Mocap21;
  std::string preset;               // preset name ("bandai-namco", ...) or "file:<path>"
  std::vector<std::string> source;  // one per target joint, in target order; "" = unmapped
};

// Names of the built-in presets: "bandai-namco", "cmu", "xsens-mvn", "mixamo", "xia",
// "zzzark", "mocap21" (a skeleton already canonical, e.g. the output of `mocap retarget`).
std::vector<std::string> JointMapPresetNames();

// The preset whose names fit `source` best (for Mixamo the `mixamorigN:` prefix found in the
// file is kept in the map). Throws mocap::Error listing the unmapped target joints of the
// closest preset when none maps every required joint.
JointMap DetectJointMap(const Skeleton& source, RetargetTarget target = RetargetTarget::Mocap21);
// A named preset, resolved against `source` (prefix detection); throws when joints are missing.
JointMap PresetJointMap(std::string_view preset, const Skeleton& source,
                        RetargetTarget target = RetargetTarget::Mocap21);

// JSON map file:
//   { "target": "mocap21",                     (optional, default mocap21)
//     "joints": { "Hips": "pelvis", "Spine": "spine_01", ... } }
// keys are target joint names; joints not listed are unmapped. Throws ParseError / IoError.
JointMap LoadJointMap(const std::string& path);
JointMap ParseJointMap(std::string_view json, std::string_view source_name = "<string>");
// Checks the map against a source skeleton: every source name exists, every required target
// joint is mapped (for mvn23, Chest2 and Chest3 may be unmapped). Throws mocap::Error listing
// the unmapped or unknown joints.
void CheckJointMap(const JointMap& map, const Skeleton& source);

struct RetargetOptions {
  // Map to use; empty source list = DetectJointMap(source, target). Default: detect.
  JointMap map;
  RetargetTarget target = RetargetTarget::Mocap21;
  // Shift the root so that the floor is at y = 0 (FloorHeight of the result). Default: true.
  bool floor_to_zero = true;
  // Where the constant twist alignment is measured: 0 = auto (rest pose if it is a standing
  // body, else frame 0), 1 = always the rest pose, 2 = always frame 0. Default: 0.
  int align = 0;
};

struct RetargetJointError {
  std::string joint;      // target joint; the bone from its parent to it
  double mean_deg = 0.0;  // mean angle between target and source bone directions
  double worst_deg = 0.0;
  int worst_frame = 0;
};

struct RetargetReport {
  std::string preset;                      // map used
  std::string source_units;                // "m", "cm", "mm" or "in", guessed from the height
  double source_height = 0.0;              // rest height head to feet, source units
  double root_scale = 0.0;                 // target leg length / source leg length
  std::string source_up;                   // "+Y", "+Z", ...
  std::string alignment;                   // "rest" or "frame0"
  std::vector<RetargetJointError> joints;  // target order, root excluded
  double mean_deg = 0.0;                   // over all bones and frames
  double worst_deg = 0.0;
  std::string worst_joint;
  int worst_frame = 0;
};

// Source motion onto the target skeleton (TargetSkeleton(options.target)). Frame time is kept.
// Throws mocap::Error when the map does not fit or the motion is empty.
Motion Retarget(const Skeleton& source, const Motion& motion, const RetargetOptions& options = {},
                RetargetReport* report = nullptr);

// Units guessed from a standing height: "m" (0.5..3), "cmu" (15..40: CMU's 1/0.45 inch, as
// cgspeed's BVH conversions keep it), "in" (40..100), "cm" (100..300), "mm" (500..3000), else
// "unknown". Only reported: the root scale comes from the leg lengths whatever the units.
std::string GuessUnits(double height);

}  // namespace mocap
