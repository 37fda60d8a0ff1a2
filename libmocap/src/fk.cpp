#include "mocap/fk.h"

#include <string>

#include "mocap/error.h"

namespace mocap {

void ForwardKinematicsFrame(const Skeleton& skeleton, const Motion& motion, int frame,
                            Eigen::Vector3d* world_pos, Eigen::Quaterniond* world_rot) {
  const int n = skeleton.num_joints();
  const Eigen::Quaterniond* rot = &motion.rotations[motion.Index(frame, 0)];
  const Eigen::Vector3d* tr = &motion.translations[motion.Index(frame, 0)];
  for (int j = 0; j < n; ++j) {
    const int p = skeleton.parents[j];
    if (p < 0) {
      world_rot[j] = rot[j];
      world_pos[j] = tr[j];
    } else {
      world_rot[j] = world_rot[p] * rot[j];
      world_pos[j] = world_pos[p] + world_rot[p] * tr[j];
    }
  }
}

void ForwardKinematics(const Skeleton& skeleton, const Motion& motion, WorldPose* out) {
  if (motion.num_joints != skeleton.num_joints())
    throw Error("motion has " + std::to_string(motion.num_joints) + " joints, skeleton " +
                std::to_string(skeleton.num_joints()));
  WorldPose& w = *out;
  w.num_frames = motion.num_frames;
  w.num_joints = motion.num_joints;
  const std::size_t total = static_cast<std::size_t>(w.num_frames) * w.num_joints;
  // Exactly the clip's size: resizing down keeps the capacity, so a buffer reused across clips
  // keeps its pages, and a shorter clip after a longer one leaves no stale frames behind.
  w.positions.resize(total);
  w.rotations.resize(total);
  for (int f = 0; f < motion.num_frames; ++f)
    ForwardKinematicsFrame(skeleton, motion, f, &w.positions[motion.Index(f, 0)],
                           &w.rotations[motion.Index(f, 0)]);
}

WorldPose ForwardKinematics(const Skeleton& skeleton, const Motion& motion) {
  WorldPose w;
  ForwardKinematics(skeleton, motion, &w);
  return w;
}

std::vector<Eigen::Vector3d> RestPositions(const Skeleton& skeleton) {
  std::vector<Eigen::Vector3d> out(skeleton.num_joints());
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const int p = skeleton.parents[j];
    out[j] = p < 0 ? skeleton.offsets[j] : out[p] + skeleton.offsets[j];
  }
  return out;
}

}  // namespace mocap
