#include "detail/pose_cache.h"

#include <array>
#include <string>

#include "mocap/error.h"

namespace mocap::detail {

const WorldPose& ThreadWorldPose(PoseSlot slot, const Skeleton& skeleton, const Motion& motion) {
  thread_local std::array<WorldPose, kPoseSlots> buffers;
  if (motion.num_joints != skeleton.num_joints())
    throw Error("motion has " + std::to_string(motion.num_joints) + " joints, skeleton " +
                std::to_string(skeleton.num_joints()));
  WorldPose& w = buffers[slot];
  w.num_frames = motion.num_frames;
  w.num_joints = motion.num_joints;
  const std::size_t total = static_cast<std::size_t>(w.num_frames) * w.num_joints;
  if (w.positions.size() < total) {
    w.positions.resize(total);
    w.rotations.resize(total);
  }
  for (int f = 0; f < motion.num_frames; ++f)
    ForwardKinematicsFrame(skeleton, motion, f, &w.positions[motion.Index(f, 0)],
                           &w.rotations[motion.Index(f, 0)]);
  return w;
}

}  // namespace mocap::detail
