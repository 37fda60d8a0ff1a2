#include "detail/pose_cache.h"

#include <array>

namespace mocap::detail {

const WorldPose& ThreadWorldPose(PoseSlot slot, const Skeleton& skeleton, const Motion& motion) {
  thread_local std::array<WorldPose, kPoseSlots> buffers;
  ForwardKinematics(skeleton, motion, &buffers[slot]);
  return buffers[slot];
}

}  // namespace mocap::detail
