// Motion operations: resample, cut, mirror, put on the origin, find the floor.
//
// All work on a Skeleton + Motion pair of any skeleton (canonical or not) and return new
// values; units are the motion's own, Y is up (mirroring is across the X = 0 plane, the
// canonical left/right axis). Rotations are unit quaternions in the joint's parent frame.
#pragma once

#include <string>
#include <vector>

#include "mocap/motion.h"
#include "mocap/skeleton.h"

namespace mocap {

// Resamples to `fps` frames per second: translations linearly, rotations by quaternion slerp
// (shortest arc). The output covers the same duration: floor(duration * fps * (1 + 1e-5))
// frames, at least 1 (rounded frame times such as 0.0333333 allowed for), frame i at time
// i / fps. Throws UsageError if fps <= 0.
Motion Resample(const Motion& motion, double fps);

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

// Floor height (Y) in the motion's units: per frame the lowest joint, then the `quantile` of
// those over the clip (robust to a few frames of noise). Default quantile 0.05.
double FloorHeight(const Skeleton& skeleton, const Motion& motion, double quantile = 0.05);

}  // namespace mocap
