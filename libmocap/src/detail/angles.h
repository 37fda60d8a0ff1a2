// The angle between two directions, shared by the retargeter's report (retarget.cpp) and the
// feet levelling's cap on a leg's turn (retarget_rig.cpp). Private to libmocap.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "mocap/rotation.h"

namespace mocap::detail {

// Degrees between directions a and b; 0 when either is (nearly) zero.
inline double AngleDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (a.norm() <= 1e-12 || b.norm() <= 1e-12) return 0.0;
  return RadToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

}  // namespace mocap::detail
