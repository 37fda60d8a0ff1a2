// Per-thread world-pose buffers for the feature pipeline's hot path.
//
// Retargeting and feature extraction pose every frame of a clip; allocating those arrays per
// clip (a few hundred kB) costs page faults that showed up at 18% of the pipeline's time.
// These buffers keep their capacity between calls on the same thread (they grow to the
// longest clip seen and are never shrunk). Each caller uses its own slot so that nested use
// never aliases.
#pragma once

#include "mocap/fk.h"

namespace mocap::detail {

enum PoseSlot : int { kRetargetSource = 0, kFeatureCanonical = 1, kPoseSlots = 2 };

// Forward kinematics of every frame into the thread's buffer for `slot`.
const WorldPose& ThreadWorldPose(PoseSlot slot, const Skeleton& skeleton, const Motion& motion);

}  // namespace mocap::detail
