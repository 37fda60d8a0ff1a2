// Motion operations: resample, cut, mirror, put on the origin, find the floor, measure height.
//
// All work on a Skeleton + Motion pair of any skeleton (canonical or not) and return new
// values; units are the motion's own, Y is up (mirroring is across the X = 0 plane, the
// canonical left/right axis). Rotations are unit quaternions in the joint's parent frame.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mocap/fk.h"
#include "mocap/motion.h"
#include "mocap/skeleton.h"

namespace mocap {

// Whether `fps` is the rate of a motion with this frame time, allowing for a frame time
// written rounded: |fps * frame_time - 1| <= 1e-4 (0.0333333 s and 0.008333 s are 30 and 120
// fps; 0.0333 s is not 30).
bool SameFrameRate(double frame_time, double fps);

// Resamples to `fps` frames per second: translations linearly, rotations by quaternion slerp
// (shortest arc). The output covers the same duration: floor(duration * fps * (1 + 1e-5))
// frames, at least 1 (rounded frame times such as 0.0333333 allowed for), frame i at time
// i / fps. At the motion's own rate (SameFrameRate) it is the identity: the motion itself,
// its frame time as it was. Throws UsageError if fps <= 0 or the motion has no frames.
Motion Resample(const Motion& motion, double fps);

// The motion played `factor` times as long (below 1: faster) at its own frame time: Resample to
// factor / frame_time frames a second, then labelled at the old rate, so frame i is the source
// at frame i / factor and there are floor(frames * factor) frames, at least 1. Factor 1 is the
// identity. Throws UsageError if factor <= 0 (or not finite) or the motion has no frames.
Motion Retime(const Motion& motion, double factor);

// Frames [first, first + count); count < 0 means "to the end". Throws UsageError when the
// range is empty or out of bounds.
Motion Cut(const Motion& motion, int first, int count = -1);

// Partner of each joint by name: Left/Right, left/right, L/R affixes ("Shoulder_L",
// "LeftArm", "mixamorig:LeftHand", "lhand" style "l"/"r" prefixes, "LHipJoint"); itself when
// no partner exists.
std::vector<int> MirrorPartners(const Skeleton& skeleton);

// Left/right mirror across the X = 0 plane: each joint takes its partner's motion, reflected
// (translation x -> -x; quaternion (w, x, y, z) -> (w, x, -y, -z)). The skeleton's offsets are
// mirrored too, so mirroring a symmetric skeleton returns the same skeleton and applying the
// operation twice gives back the input exactly.
void Mirror(const Skeleton& skeleton, const Motion& motion, Skeleton* out_skeleton,
            Motion* out_motion);
// Convenience for symmetric skeletons (the canonical ones): only the motion.
Motion Mirror(const Skeleton& skeleton, const Motion& motion);

// Moves and turns the whole motion about Y so that at frame `frame` the root is above the
// origin (x = z = 0, height kept) and the body faces +Z (facing from the hip line, or, without
// recognizable hips, from the root's own rotation).
Motion RootToOrigin(const Skeleton& skeleton, const Motion& motion, int frame = 0);

// Height of the figure of a clip: the one definition of height that `mocap info` and the
// retarget report (RetargetReport::source_height) share. Per frame, the extent along `up` (a
// unit vector; default the file's Y) of every joint, End Sites included: the highest minus the
// lowest. Then the median of those over the frames (the upper one of the middle two for an even
// count), so that a first frame that crouches or raises the arms, a T-pose calibration frame or a
// few frames of noise do not change it. It measures joints, not a surface: a head End Site at the
// top of the head counts, an End Site at the head joint does not reach above it. In the motion's
// units; 0 for no frames.
double FigureHeight(const WorldPose& pose, const Eigen::Vector3d& up = Eigen::Vector3d::UnitY());
// The same from a skeleton and motion (forward kinematics of every frame).
double FigureHeight(const Skeleton& skeleton, const Motion& motion,
                    const Eigen::Vector3d& up = Eigen::Vector3d::UnitY());

// The length unit a human figure of `height` (file units, e.g. FigureHeight's) was most likely
// written in, and metres per unit: "m" (0.5..3), "cmu" (15..40: CMU's ASF unit, 1/0.45 inch,
// as cgspeed's BVH conversions, Xia and fairmotion keep it), "in" (40..100), "cm" (100..300),
// "mm" (500..3000); else "unknown" with 0 metres per unit. The one unit guess of the library:
// retargeting reports it, glTF export scales by it.
struct LengthUnit {
  const char* name;
  double to_metres;
};
LengthUnit GuessLengthUnit(double height);

// Floor height (Y) in the motion's units: per frame the lowest joint, then the `quantile` of
// those over the clip (robust to a few frames of noise). Default quantile 0.05.
double FloorHeight(const Skeleton& skeleton, const Motion& motion, double quantile = 0.05);

}  // namespace mocap
