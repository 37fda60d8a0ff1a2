// Motion: per-frame local joint transforms as dense arrays.
//
// For frame f and joint j, rotation(f, j) and translation(f, j) are the joint's local rotation
// and translation relative to its parent (translation replaces the skeleton offset; a joint
// without translation channels has its rest offset here). Storage is frame-major,
// index f * num_joints + j, so one frame is a contiguous run and a window maps onto a tensor.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace mocap {

struct Motion {
  double frame_time = 1.0 / 30.0;  // seconds per frame
  int num_frames = 0;
  int num_joints = 0;
  std::vector<Eigen::Quaterniond> rotations;  // num_frames * num_joints, unit quaternions
  std::vector<Eigen::Vector3d> translations;  // num_frames * num_joints

  // A motion of n frames, rotations identity and translations zero.
  static Motion Zero(int frames, int joints, double frame_time);
  Eigen::Quaterniond& rotation(int f, int j) { return rotations[Index(f, j)]; }
  const Eigen::Quaterniond& rotation(int f, int j) const { return rotations[Index(f, j)]; }
  Eigen::Vector3d& translation(int f, int j) { return translations[Index(f, j)]; }
  const Eigen::Vector3d& translation(int f, int j) const { return translations[Index(f, j)]; }
  double fps() const { return frame_time > 0 ? 1.0 / frame_time : 0.0; }
  double duration() const { return num_frames * frame_time; }
  std::size_t Index(int f, int j) const {
    return static_cast<std::size_t>(f) * static_cast<std::size_t>(num_joints) +
           static_cast<std::size_t>(j);
  }
  // Throws mocap::Error on size mismatch or a non-finite value.
  void Validate() const;
};

}  // namespace mocap
