// The body mesh of the glTF export: a tapered box per bone, in the bind (rest) space of the
// file, metres, glTF axes. Private to libmocap.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "mocap/skeleton.h"

namespace mocap::detail {

struct BodyMesh {
  std::vector<float> positions;        // xyz per vertex
  std::vector<float> normals;          // unit, xyz per vertex (flat per face)
  std::vector<int> joint;              // the one joint each vertex is skinned to (weight 1)
  std::vector<std::uint32_t> indices;  // triangles, counter-clockwise seen from outside
};

// One box per (parent, child) pair whose rest distance is at least 1 mm, from the parent's
// rest position to the child's, skinned to the parent; none out of a root that has a single
// child (a placement joint on the floor rather than a pelvis). The box's cross-section is a square
// of side min(width_ratio * length, max_width) at the parent, shrinking to 40% at the child.
// A skeleton without such a bone gets a 10 cm cube on each root so it still shows.
BodyMesh MakeBodyMesh(const Skeleton& skeleton, const std::vector<Eigen::Vector3d>& rest_world,
                      double width_ratio, double max_width);

}  // namespace mocap::detail
