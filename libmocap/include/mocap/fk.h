// Forward kinematics: local transforms of a Motion to world positions and rotations.
//
// One pass over joints in index order (parents come first), no recursion. Outputs are
// caller-owned spans sized num_joints (one frame) or num_frames * num_joints (all frames,
// frame-major like Motion). Positions are in the motion's units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "mocap/motion.h"
#include "mocap/skeleton.h"

namespace mocap {

// World transforms of one frame. world_pos / world_rot must hold skeleton.num_joints() entries.
void ForwardKinematicsFrame(const Skeleton& skeleton, const Motion& motion, int frame,
                            Eigen::Vector3d* world_pos, Eigen::Quaterniond* world_rot);

struct WorldPose {
  int num_frames = 0;
  int num_joints = 0;
  std::vector<Eigen::Vector3d> positions;     // frame-major
  std::vector<Eigen::Quaterniond> rotations;  // frame-major
  const Eigen::Vector3d& position(int f, int j) const {
    return positions[static_cast<std::size_t>(f) * num_joints + j];
  }
};

// All frames.
WorldPose ForwardKinematics(const Skeleton& skeleton, const Motion& motion);
// All frames into `out`, reusing its storage (no allocation when it is already large enough).
void ForwardKinematics(const Skeleton& skeleton, const Motion& motion, WorldPose* out);

// Rest pose world positions (identity rotations, skeleton offsets).
std::vector<Eigen::Vector3d> RestPositions(const Skeleton& skeleton);

}  // namespace mocap
