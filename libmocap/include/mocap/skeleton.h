// Skeleton: a plain value describing a joint hierarchy.
//
// Joints are stored in topological order: parents[j] < j, and -1 marks a root (a hierarchy may
// hold several roots). End Sites are kept as ordinary leaf joints with is_end_site = true and
// the name "<parent>_end", so forward kinematics places them like any joint; code that wants
// only real joints skips them. Offsets are the rest translation of each joint in its parent's
// frame, in the units of the source (BVH files are often centimetres; canonical skeletons of
// libmocap are metres, Y up).
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace mocap {

struct Skeleton {
  std::vector<std::string> names;
  std::vector<int> parents;              // -1 for a root; parents[j] < j otherwise
  std::vector<Eigen::Vector3d> offsets;  // rest offset from the parent, parent frame
  std::vector<bool> is_end_site;         // true for End Site leaves

  int num_joints() const { return static_cast<int>(names.size()); }
  // Index of the joint with this exact name, or -1.
  int Find(std::string_view name) const;
  // Adds a joint and returns its index; parent must be < the new index (or -1).
  int Add(std::string name, int parent, const Eigen::Vector3d& offset, bool end_site = false);
  // Children of joint j, in index order.
  std::vector<int> Children(int j) const;
  // Throws mocap::Error if the arrays disagree in size or parents are not topological.
  void Validate() const;
};

// The same skeleton: the same joint names and parents in the same order, and offsets equal to a
// billionth of their length (a rig read from another clip of the same exporter and actor).
bool SameSkeleton(const Skeleton& a, const Skeleton& b);

}  // namespace mocap
