// Feature layouts: 70 numbers a frame (spec section 2, docs/features.md), and the way back.
//
// positions70 (on mocap21, metres, Y up), frame f:
//   Root frame: on the ground (y = 0) under the Hips, turned about Y by the heading h(f) so
//   that the body faces +Z. Facing = horizontal part of cross(across, +Y), where across is
//   (LeftUpperLeg - RightUpperLeg) + (LeftUpperArm - RightUpperArm), Gaussian-smoothed over
//   time (FeatureOptions::facing_sigma_s); h = atan2(facing.x, facing.z).
//   0..62  the 21 joint positions in that root frame, x y z per joint, mocap21 order.
//   63, 64 root velocity along the root frame's x and z, m/s: R(h(f))^-1 (r(f+1) - r(f)) * fps,
//          r = ground point under the Hips; the last frame repeats the one before.
//   65     turning speed about +Y, rad/s: wrap(h(f+1) - h(f)) * fps (last frame repeats).
//   66..69 contacts (0 or 1) of LeftFoot, LeftToes, RightFoot, RightToes (ContactOptions).
// euler70 (on mvn23): 0 = Hips height (m), then 23 joints x 3 Euler angles in degrees, in
//   mvn23 order and in FeatureOptions::euler_order (MVN writes YXZ): the BVH channels of an
//   MVN file without the root's X and Z position. Angles are unwrapped over time (continuous).
//   Beside the window, FeatureClip::root_extra (frames x 2) keeps the Hips' planar world
//   velocity (x, z) in m/s (forward difference, last frame repeats) so that the trajectory can
//   be rebuilt; positions70 has root_extra of 0 columns.
// Min-max or mean/std normalization is not applied here (windows.h owns statistics).
//
// Decoding positions70: integrate heading and root from FeatureClip::start (origin facing +Z
// by default), place the joints (the Hips' x and z in the root frame are taken as 0, what they
// are by definition, whatever the frames hold), fit mocap21 rotations with bone lengths fixed
// (ik.h), then pin feet where the contact flags are set (optional). Decoding euler70: angles are
// the local rotations; the root path is integrated from root_extra.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "mocap/bvh.h"
#include "mocap/motion.h"
#include "mocap/retarget.h"
#include "mocap/rotation.h"
#include "mocap/skeleton.h"

namespace mocap {

// The feature layouts. positions70 and euler70 are this project's (70 numbers a frame, made
// from and decoded to BVH); custom is any D numbers a frame of the user's own that the models
// train on as they are, with no skeleton behind them (nothing extracts or decodes it).
enum class Layout { Positions70, Euler70, Custom };
constexpr int kFeatureDims = 70;
// Frames x values, row-major like .npy files, windows and torch tensors: a buffer of frames
// maps onto it (Eigen::Map<const FeatureMatrix>) without a copy loop.
using FeatureMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
std::string_view LayoutName(Layout layout);  // "positions70", "euler70", "custom"
Layout ParseLayout(std::string_view name);   // throws UsageError listing the names
int LayoutVersion(Layout layout);            // 1 for all
bool HasSkeleton(Layout layout);             // true but for custom
RetargetTarget LayoutTarget(Layout layout);  // Mocap21 / Mvn23; custom throws UsageError
// Decodes onto mocap21, so onto any rig (ResultOnRig, retarget.h): positions70 only.
bool DecodesOntoAnyRig(Layout layout);
int RootExtraDims(Layout layout);  // 0 / 2 / 0

namespace positions70 {
constexpr int kJointsBegin = 0;  // 21 x 3
constexpr int kRootVelX = 63;
constexpr int kRootVelZ = 64;
constexpr int kTurn = 65;
constexpr int kContactsBegin = 66;  // LeftFoot, LeftToes, RightFoot, RightToes
}  // namespace positions70

// A joint is in contact when its world speed is below max_speed and its height above the
// floor (y = 0) below the joint's threshold. Speed: |p(f+1) - p(f-1)| * fps / 2 (one-sided at
// the ends). Defaults are for mocap21's rest heights (ankle 0.08 m, toes 0.03 m).
struct ContactOptions {
  double max_speed = 0.35;    // m/s
  double foot_height = 0.13;  // LeftFoot / RightFoot (ankles), metres
  double toes_height = 0.07;  // LeftToes / RightToes, metres
};

struct FeatureOptions {
  Layout layout = Layout::Positions70;
  ContactOptions contacts;
  // Standard deviation of the Gaussian smoothing of the facing direction, seconds; 0 = none.
  // Default 0.1 s.
  double facing_sigma_s = 0.1;
  // euler70 only: Euler order of the angles. Default YXZ (as Xsens MVN writes BVH).
  EulerOrder euler_order = EulerOrder::Parse("YXZ");
  // Decoding positions70: pin feet on contact frames. Default true.
  bool pin_feet = true;
  // Decoding: frames over which a pinned foot blends back to its free path. Default 4.
  int pin_blend_frames = 4;
  // Decoding: the farthest a pin moves a joint (metres; FootPinOptions::max_correction).
  // Default 0.005: a round trip of captured motion needs no more. Model output drifts further,
  // so transfers, decodes and generations write with kModelPinReach.
  double pin_max_correction = 0.005;
  // Decoding positions70 with pin_feet: the frames (the clip's frame count, 70 columns) of the
  // clip a residual transfer started from, or null. The pins then keep that clip's own drift of
  // each foot over a contact and take out only what the transfer added (FootPinOptions::
  // reference): at strength 0 the content clip comes back as it was, its feet unmoved. A plain
  // decode is made anew and has no such reference. Not owned; another frame count is refused.
  const FeatureMatrix* pin_reference = nullptr;
  // Decoding positions70: a motion on mocap21 with the clip's frame count (the content clip's
  // own retarget, for a transfer) whose bones' twist the decoded ones take (FitPoseKeepingTwist,
  // ik.h): joint positions do not fix how a forearm or the head turns about its bone. Null: the
  // IK's own twist. Not owned; a frame count other than the clip's is refused.
  const Motion* twist_reference = nullptr;
  // Decoding positions70: the legs bent so that the ankles and toes stand where the features
  // put them (ReachFeet, ik.h), rather than where the skeleton's bone lengths carry them from
  // the hips. A model's legs come out shorter or longer than the skeleton's; without this the
  // feet of a shorter one sink into the floor, and a reader of the written file, which finds
  // the floor from the feet, sees the whole body lifted. Default true.
  bool reach_feet = true;
};
// The pin reach for motion that a model made (see FeatureOptions::pin_max_correction).
inline constexpr double kModelPinReach = 0.15;

// World placement of the first frame: ground point of the root and heading about +Y
// (radians, 0 = facing +Z).
struct RootStart {
  double x = 0.0;
  double z = 0.0;
  double heading = 0.0;
};

struct FeatureClip {
  Layout layout = Layout::Positions70;
  double fps = 30.0;
  FeatureMatrix frames;      // num_frames x 70
  FeatureMatrix root_extra;  // num_frames x RootExtraDims(layout)
  RootStart start;           // where frame 0 was in the world
  int num_frames() const { return static_cast<int>(frames.rows()); }
};

// Features of a motion already on the layout's canonical skeleton (Retarget first). Throws
// mocap::Error when the skeleton is not the layout's (joint count or names differ).
FeatureClip ExtractFeatureClip(const Skeleton& canonical, const Motion& canonical_motion,
                               const FeatureOptions& options = {});
FeatureMatrix ExtractFeatures(const Skeleton& canonical, const Motion& canonical_motion,
                              const FeatureOptions& options = {});

struct DecodeReport {
  int contact_frames = 0;        // joint-frames flagged in contact (4 joints)
  double slide_before_cm = 0.0;  // mean horizontal motion of a contact joint per contact
  double slide_after_cm = 0.0;   //   frame, in cm, before / after pinning
  double ik_mean_cm = 0.0;       // fitted skeleton against the decoded positions (no pinning)
  double ik_worst_cm = 0.0;
};

// Frames back to a Motion on the layout's canonical skeleton at `fps`. euler70 needs
// root_extra (frames x 2; null = standing still). Throws mocap::Error on a column count
// other than 70 or a non-finite value.
Motion DecodeFeatures(const FeatureMatrix& frames, double fps, const FeatureOptions& options,
                      DecodeReport* report = nullptr, const FeatureMatrix* root_extra = nullptr,
                      const RootStart& start = {});
Motion DecodeFeatureClip(const FeatureClip& clip, const FeatureOptions& options,
                         DecodeReport* report = nullptr);

// --- One-call pipeline: read, retarget, resample, features ---------------------------------

struct PipelineOptions {
  FeatureOptions features;
  RetargetOptions retarget;  // target is overridden by the layout's
  double fps = 0.0;          // target frame rate; 0 = keep the file's. Default 0.
};

// Source motion onto the layout's canonical skeleton, resampled (the "retargeted input" that
// round trips are measured against).
Motion ToCanonical(const Skeleton& source, const Motion& motion, const PipelineOptions& options,
                   RetargetReport* report = nullptr);
// ToCanonical, then ExtractFeatureClip. `canonical` (may be null): also the canonical motion the
// features were taken from (a transfer's twist reference, FeatureOptions::twist_reference).
FeatureClip MotionToFeatures(const Skeleton& source, const Motion& motion,
                             const PipelineOptions& options, RetargetReport* report = nullptr,
                             Motion* canonical = nullptr);
FeatureClip DocumentToFeatures(const BvhDocument& doc, const PipelineOptions& options,
                               RetargetReport* report = nullptr, Motion* canonical = nullptr);
FeatureClip BvhToFeatures(const std::string& path, const PipelineOptions& options,
                          RetargetReport* report = nullptr);
// The way back, on the layout's canonical skeleton.
Motion FeaturesToMotion(const FeatureClip& clip, const FeatureOptions& options,
                        DecodeReport* report = nullptr);

// The way back to a file: decodes the clip (FeaturesToMotion) and writes it on the layout's
// canonical skeleton (metres, Y up): BVH for a path ending in .bvh (any case) or "-" (standard
// output), in the layout's rotation order; glTF for .glb or .gltf, one animation named after
// the file's stem. Written atomically (ExportGltfFile, WriteBvhFile). Returns the motion
// written. Throws UsageError for another extension, and what decoding and writing throw.
Motion WriteFeatureClip(const FeatureClip& clip, const FeatureOptions& options,
                        const std::string& path, DecodeReport* report = nullptr);

// WriteFeatureClip onto a rig (`transfer --rig`, `decode --rig`, `generate --rig`): the decoded
// clip (a positions70 layout: DecodesOntoAnyRig) on `rig`'s skeleton through ResultOnRig
// (retarget.h), `content` the clip it came from when there is one (may be null): BVH for .bvh or
// "-", glTF for .glb or .gltf, in the rig's units (GuessUnitsToMetres). Written atomically.
// Returns the written motion on the rig's skeleton (in `skeleton` when not null).
Motion WriteFeatureClipOnRig(const FeatureClip& clip, const FeatureOptions& options,
                             const std::string& path, const BvhDocument& rig,
                             const BvhDocument* content, Skeleton* skeleton = nullptr,
                             DecodeReport* report = nullptr);

// The BVH document WriteFeatureClip writes for a .bvh path: the decoded motion (returned in
// `motion` when not null) on the layout's canonical skeleton, in the layout's rotation order.
BvhDocument FeatureClipToBvh(const FeatureClip& clip, const FeatureOptions& options,
                             Motion* motion = nullptr, DecodeReport* report = nullptr);

// BVH to features to Motion to world positions, against the retargeted input (ToCanonical):
// per joint and frame position error of the decoded motion with the options' pinning, and
// without pinning, plus foot sliding before / after pinning. Joint positions compared are
// those of the layout's canonical skeleton (mocap21 / mvn23).
struct RoundTripReport {
  Layout layout = Layout::Positions70;
  int frames = 0;
  double fps = 0.0;
  double mean_cm = 0.0;  // with pinning as in FeatureOptions::pin_feet
  double worst_cm = 0.0;
  std::string worst_joint;
  int worst_frame = 0;
  double mean_unpinned_cm = 0.0;  // decoded positions before pinning
  double worst_unpinned_cm = 0.0;
  double slide_input_cm = 0.0;   // retargeted input, same contact flags
  double slide_before_cm = 0.0;  // decoded, before pinning
  double slide_after_cm = 0.0;   // decoded, after pinning
  int contact_frames = 0;
};
RoundTripReport RoundTrip(const Skeleton& source, const Motion& motion,
                          const PipelineOptions& options, RetargetReport* retarget = nullptr);

// Mean horizontal distance (cm, if the motion is in metres) that each of mocap21's LeftFoot,
// LeftToes, RightFoot, RightToes moves between consecutive frames where its contact flag
// (column 0..3 of `contacts`) is set in both. 0 when there is no such pair.
double FootSlidingCm(const Skeleton& mocap21_skeleton, const Motion& motion,
                     const Eigen::MatrixXf& contacts);

// positions70 (beyond the paper): the root velocity (columns 63, 64) rebuilt from the feet a
// model says are planted. For each foot joint (LeftFoot, LeftToes, RightFoot, RightToes) in
// contact on frames f and f+1, the velocity that keeps it fixed is
// (l_f - R(turn_f / fps) l_{f+1}) * fps (x and z; l: its root-frame position, R about +Y). Each
// joint weighs clamp((c - 0.3) / 0.4, 0, 1), c the smaller of its two contact values (columns
// 66..69); the weighted mean over the joints and 5 frames (a decoder's feet jitter a little,
// the root should not) replaces the frame's own velocity by the share min(1, the frame's
// weight), so frames without contact keep theirs. The last frame repeats the one before.
// `frames` is n x 70 row-major in physical units (metres, m/s, rad/s). A decoder's root speed
// need not match its steps; this makes the feet carry the body. (Moving the body so that the
// planted feet touch the floor was tried as well: it raised skating on the demo's transfers,
// 0.327 against 0.298, and is not done.)
void RootFromStance(float* frames, int n, double fps);

// A positions70 clip (frames x 70) played `factor` times as long at its own rate, as
// mocap::Retime plays a motion: floor(frames * factor) frames (at least 1), frame i sampled at
// source frame i / factor. Joint positions are interpolated linearly between the two nearest
// frames, the root's velocities and turn rate too and scaled by 1 / factor (the same path in
// less time), the contact flags taken from the nearer frame. Factor 1 returns the clip. Throws
// UsageError if factor <= 0 (or not finite), frames < 1 or the sizes disagree.
std::vector<float> RetimePositions70(const std::vector<float>& clip, int frames, double factor,
                                     int* out_frames);

// Foot skating judged from the motion alone, without contact flags (a model's flags are its
// own output, and the decoder pins the feet where they are set): a foot joint (LeftFoot,
// LeftToes, RightFoot, RightToes of mocap21) is in contact on a frame when it is within
// `height_m` of its lowest point in the clip, and a pair of consecutive contact frames skates
// when the joint moves more than `speed_m_per_s` / fps horizontally between them. Defaults:
// 5 cm and 0.75 m/s (2.5 cm per frame at 30 fps). Positions in metres.
struct SkatingOptions {
  double height_m = 0.05;
  double speed_m_per_s = 0.75;
};
struct SkatingReport {
  int contact_pairs = 0;  // consecutive contact frame pairs, four joints together
  int skating_pairs = 0;  // of those, the ones that move faster than the threshold
  double share() const { return contact_pairs ? double(skating_pairs) / contact_pairs : 0.0; }
};
SkatingReport FootSkating(const Skeleton& mocap21_skeleton, const Motion& motion,
                          const SkatingOptions& options = {});

}  // namespace mocap
