// Retargeting: any source skeleton's motion onto a canonical skeleton (mocap21 or mvn23).
//
// A JointMap names, for every joint of the target skeleton, the source joint that drives it
// ("" = unmapped). Presets are recognized from joint names (Bandai-Namco, CMU cgspeed, Xsens
// MVN, Mixamo with any `mixamorigN:` prefix, Xia / deep-motion-editing, zzzark); a skeleton no
// preset names completely is matched by meaning ("by-meaning": words of the names such as
// thigh / upleg / hip, shin / knee, collar / clavicle, left / l / _L, and the hierarchy: the
// chest is where the arms branch off; twist and roll bones are passed over), which covers Daz
// (lThigh, lShin, abdomen, lCollar, lShldr, lForeArm), Aalto (Ab, Chest), Perception Neuron
// and 3ds Max Biped names; anything else takes a user map file (JSON, see LoadJointMap).
//
// Joints the source lacks: a joint between two mapped ones (a Spine, a Chest or a Neck the
// source does not have, mvn23's Chest2 and Chest3) lies on the straight line between them and
// takes a share of their twist; a toe is placed at the canonical rest offset from its foot and
// turns with the source foot (aligned so that the ankle is at rest in the alignment pose).
// RetargetReport::synthesized says which joints were made and how.
//
// Method (docs/features.md): the source is posed by forward kinematics; its world frame is
// turned so that its up axis (hips to head, averaged over the clip, snapped to an axis) is +Y.
// Each target joint's world rotation is fitted to the directions from the mapped joint to its
// mapped children (several children: least-squares fit of all of them, which fixes twist;
// one child: the smallest swing from a twist reference). The twist reference is the source
// joint's own world rotation times a constant alignment rotation measured once, in the
// source's rest pose when that pose is a standing body (T-pose, A-pose) and at the first frame
// otherwise (Bandai-Namco's identity pose has bones along X), so differing rest conventions do
// not leak into the result. A joint with several children whose source bones move against the
// source joint (CMU's and Xia's Hips -> Spine through LowerBack and legs through LHipJoint,
// MVN's spine through Chest) is fitted to the source's own shape instead: the bones' mean
// directions over the clip, in the source joint's frame, are posed rigidly onto each frame's
// (least squares; centre-line bones weigh a quarter, so the pelvis follows the legs more than
// a bending lower back), and the canonical bones take the pose that best fits that mean shape.
// For rigid bones this is the same rotation as the plain fit; sources whose bones are all
// rigid (Bandai-Namco) are fitted exactly as before. Bone lengths are the target's. The root (Hips)
// translation is the source's, scaled by target leg length / source leg length (this also converts
// units), and shifted so that the floor (found from the feet, see FloorHeight) is at y = 0.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "mocap/bvh.h"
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
// "zzzark", "cmu-3dsmax", "mocap21" (a skeleton already canonical, e.g. the output of
// `mocap retarget`), and "by-meaning" (matched by meaning, see above).
std::vector<std::string> JointMapPresetNames();

// The preset whose names fit `source` best (for Mixamo the `mixamorigN:` prefix found in the
// file is kept in the map); when none maps every required joint, the map by meaning. Throws
// mocap::Error listing the unmapped target joints of the closest preset and of the map by
// meaning when neither fits.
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
// Checks the map against a source skeleton: every source name exists, every target joint is
// mapped or can be made (in between two mapped joints, or a toe below a mapped foot). Throws
// mocap::Error listing the unmapped or unknown joints.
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
  std::string joint;  // target joint; the bone from its parent to it
  // The bone seen from the target parent joint: the source bone's direction in the target
  // parent's frame, each frame. rest_deg is its constant part, the angle between its mean
  // direction over the clip and the canonical bone (a difference of proportions or rest pose:
  // a pelvis shaped otherwise, hip joints held off their rest all clip long). mean_deg and
  // worst_deg are each frame's departure from that mean: what the retargeted motion misses.
  // 0 where the target follows the source's bone exactly (every chain bone).
  double rest_deg = 0.0;
  double mean_deg = 0.0;
  double worst_deg = 0.0;
  int worst_frame = 0;
  // The plain angle between target and source bone directions, proportions included.
  double raw_mean_deg = 0.0;
  double raw_worst_deg = 0.0;
  bool synthesized = false;  // a joint with no source joint at either end (a synthesized toe)
};

struct RetargetReport {
  std::string preset;                // map used ("by-meaning" when matched by meaning)
  std::string source_units;          // "m", "cm", "mm" or "in", guessed from the height
  double source_height = 0.0;        // FigureHeight along the source's up axis, source units
  double root_scale = 0.0;           // target leg length / source leg length
  std::string source_up;             // "+Y", "+Z", ...
  std::string alignment;             // "rest" or "frame0"
  std::vector<std::string> sources;  // per target joint, the source joint ("" = none)
  // Target joints the source lacks and how each was made (one line each), e.g. a toe placed at
  // the canonical rest offset from the foot, or a Chest on the line from Spine to Neck.
  std::vector<std::string> synthesized;
  // Joints fitted to the source's own shape because some of their source bones move against
  // the source joint (see Retarget), one line each.
  std::vector<std::string> shape_fitted;
  std::vector<RetargetJointError> joints;  // target order, root excluded
  double mean_deg = 0.0;                   // over all bones (not synthesized) and frames
  double worst_deg = 0.0;
  std::string worst_joint;
  int worst_frame = 0;
  double raw_mean_deg = 0.0;  // the same for the plain angles
  double raw_worst_deg = 0.0;
};

// Source motion onto the target skeleton (TargetSkeleton(options.target)). Frame time is kept.
// Throws mocap::Error when the map does not fit or the motion is empty.
Motion Retarget(const Skeleton& source, const Motion& motion, const RetargetOptions& options = {},
                RetargetReport* report = nullptr);

// Retargeting onto any skeleton (a rig: another BVH's skeleton, or the clip's own).
//
// The motion goes through the canonical skeleton: a mocap21 motion (Retarget's output, or a
// decoded feature clip) drives each rig joint the rig's own map names (DetectJointMap(rig) or a
// map file), and the rig keeps its hierarchy, names, offsets, units, channels and rotation
// orders. Method: the rig's own clip is retargeted once, which gives its up axis, its leg scale,
// its floor, and an alignment pose (its rest pose when that stands, else its first frame, the
// rule Retarget uses). In that pose each mapped rig joint's world rotation Q and its canonical
// joint's world rotation C (carried into the rig's world: W, the rig's up axis from +Y) give a
// constant alignment A = (W C)^-1 Q, and every frame the rig joint takes the world rotation
// W C(t) A. A bone that follows one canonical bone then points where the canonical bone points
// (its direction agrees with it in the alignment pose, and both are rigid); twist follows the
// canonical joint's. Unmapped rig joints (fingers, extra spine or neck joints, twist bones) keep
// the rig's rest pose, or the local rotations of RigOptions::keep. The root (the rig joint of
// the canonical Hips) is placed at W p(t) / s, s the canonical over rig leg length, raised by the
// rig clip's own floor offset, through the nearest joint at or above it that has translation
// channels; on another rig than the motion's own its planted feet are then levelled
// (RigOptions::level_feet). A clip retargeted onto its own skeleton comes back: Retarget's
// canonical rotations are the source's times a constant alignment wherever the source's bones are
// rigid, and this alignment is its inverse (README, "Your own character", gives the measured round
// trips).
struct RigOptions {
  // Rig joints by canonical (mocap21) joint; empty source list = DetectJointMap(rig).
  JointMap map;
  // Local rotations and translations for the rig joints no canonical joint drives: a motion on
  // the rig's skeleton with the canonical motion's frame count (the content clip's own, when the
  // rig is its skeleton). Null: those joints keep the rig's rest pose.
  const Motion* keep = nullptr;
  // Without keep (a rig other than the motion's own): on the canonical motion's contact frames
  // the rig's planted feet stand as high above the rig's floor as the canonical feet above
  // theirs, by leg length: the body moves up or down (along the rig's up axis, through the root
  // carrier), carried across the frames between contacts and smoothed over 5 frames, and what
  // that leaves of a planted foot's offset (a rig whose legs differ in length) is taken out by
  // the leg's own two-bone IK on its thigh, knee and ankle (the foot's world rotation kept,
  // blended over 4 frames around each contact, each bone turned at most 4 degrees). The arms
  // and the spine do not turn. The floors are the 5th percentile of each figure's lowest foot
  // joint (the rig's own clip, or its rest pose). False: the root where the canonical root
  // says, nothing else.
  bool level_feet = true;
};

struct RigReport {
  std::string preset;               // the rig's map ("by-meaning" when matched by meaning)
  std::string rig_up;               // "+Y", "+Z", ...
  std::string alignment;            // "rest" or "frame0": the rig's alignment pose
  double root_scale = 0.0;          // rig leg length / canonical leg length
  std::string root_carrier;         // rig joint whose translation channels move the root
  std::vector<std::string> driven;  // "rig joint <- canonical joint", rig order
  std::vector<std::string> kept;    // rig joints that keep the rest pose or RigOptions::keep
  bool kept_content = false;        // ResultOnRig: the rig is the content's own skeleton
  // RigOptions::level_feet: the planted foot frames levelled, and how far they are off the
  // canonical's clearance before and after (the worst and the mean), in metres by leg length
  // (0 when not levelled).
  int contact_frames = 0;
  double feet_off_before = 0.0, feet_off_after = 0.0;
  double feet_mean_before = 0.0, feet_mean_after = 0.0;
};

// A mocap21 motion onto the rig of a BVH document (its frames, if any, are the rig's own clip:
// up axis, floor and alignment pose; a document without frames is taken in its rest pose).
// Returns a document with the rig's layout and the canonical motion's frames and frame time.
// Throws mocap::Error when the rig's map does not fit, or the rig has no joint with translation
// channels at or above its hips.
BvhDocument CanonicalToRig(const Motion& canonical, const BvhDocument& rig,
                           const RigOptions& options = {}, RigReport* report = nullptr);

// A result decoded on mocap21 (a transfer or a decode of `content`, or `content`'s own
// retarget) onto `rig`, as `mocap transfer` and `mocap retarget --to` write it. When the rig is
// the content clip's own skeleton (SameSkeleton), the content, resampled to the result's rate,
// is RigOptions::keep: the joints mocap21 lacks keep the content's own rotations, and a result
// equal to the content's canonical retarget gives the content back. `content` may be null.
// `map`: the rig's joint map (empty: detected). Values are rounded to the rig file's decimals,
// and to no fewer than 6 (1e-6 degrees or units). Throws mocap::Error when the resampled
// content and the result differ in frame count. A result decoded from joint positions takes the
// content's twist in the decode (FeatureOptions::twist_reference), not here.
BvhDocument ResultOnRig(const Motion& result, const BvhDocument& rig, const BvhDocument* content,
                        const JointMap& map = {}, RigReport* report = nullptr);

}  // namespace mocap
