#include "mocap/motion.h"

#include <cmath>
#include <string>

#include "mocap/error.h"

namespace mocap {

Motion Motion::Zero(int frames, int joints, double frame_time) {
  Motion m;
  m.frame_time = frame_time;
  m.num_frames = frames;
  m.num_joints = joints;
  const std::size_t n = static_cast<std::size_t>(frames) * static_cast<std::size_t>(joints);
  m.rotations.assign(n, Eigen::Quaterniond::Identity());
  m.translations.assign(n, Eigen::Vector3d::Zero());
  return m;
}

void Motion::Validate() const {
  const std::size_t n = static_cast<std::size_t>(num_frames) * static_cast<std::size_t>(num_joints);
  if (num_frames < 0 || num_joints < 0 || rotations.size() != n || translations.size() != n)
    throw Error("motion arrays do not match " + std::to_string(num_frames) + " frames x " +
                std::to_string(num_joints) + " joints");
  if (!(frame_time > 0) || !std::isfinite(frame_time))
    throw Error("motion frame time must be positive and finite");
  for (std::size_t i = 0; i < n; ++i) {
    if (!rotations[i].coeffs().allFinite() || !translations[i].allFinite())
      throw Error("motion has a non-finite value at frame " + std::to_string(i / num_joints + 1) +
                  ", joint " + std::to_string(i % num_joints));
  }
}

}  // namespace mocap
