#include "detail/gltf_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace mocap::detail {
namespace {

using Eigen::Vector3d;

void AddQuad(const std::array<Vector3d, 4>& q, const Vector3d& box_centre, int joint,
             BodyMesh* mesh) {
  Vector3d n = (q[1] - q[0]).cross(q[3] - q[0]);
  const Vector3d face_centre = 0.25 * (q[0] + q[1] + q[2] + q[3]);
  std::array<int, 4> order{0, 1, 2, 3};
  if (n.dot(face_centre - box_centre) < 0) {
    order = {0, 3, 2, 1};
    n = -n;
  }
  n.normalize();
  const auto base = static_cast<std::uint32_t>(mesh->joint.size());
  for (int k : order) {
    for (int c = 0; c < 3; ++c) {
      mesh->positions.push_back(static_cast<float>(q[k][c]));
      mesh->normals.push_back(static_cast<float>(n[c]));
    }
    mesh->joint.push_back(joint);
  }
  for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) mesh->indices.push_back(base + i);
}

// A box from a to b with square ends of half-sides ha (at a) and hb (at b).
void AddBox(const Vector3d& a, const Vector3d& b, double ha, double hb, int joint, BodyMesh* mesh) {
  const Vector3d d = (b - a).normalized();
  int least = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(d[k]) < std::abs(d[least])) least = k;
  const Vector3d u = d.cross(Vector3d::Unit(least)).normalized();
  const Vector3d v = d.cross(u);
  const double su[4] = {-1, 1, 1, -1};
  const double sv[4] = {-1, -1, 1, 1};
  std::array<Vector3d, 4> s, e;
  for (int i = 0; i < 4; ++i) {
    s[i] = a + ha * (su[i] * u + sv[i] * v);
    e[i] = b + hb * (su[i] * u + sv[i] * v);
  }
  const Vector3d centre = 0.5 * (a + b);
  AddQuad(s, centre, joint, mesh);
  AddQuad(e, centre, joint, mesh);
  for (int i = 0; i < 4; ++i) {
    const int k = (i + 1) % 4;
    AddQuad({s[i], s[k], e[k], e[i]}, centre, joint, mesh);
  }
}

}  // namespace

BodyMesh MakeBodyMesh(const Skeleton& skeleton, const std::vector<Eigen::Vector3d>& rest_world,
                      double width_ratio, double max_width) {
  BodyMesh mesh;
  const int n = skeleton.num_joints();
  mesh.positions.reserve(static_cast<std::size_t>(n) * 72);
  mesh.normals.reserve(static_cast<std::size_t>(n) * 72);
  mesh.joint.reserve(static_cast<std::size_t>(n) * 24);
  mesh.indices.reserve(static_cast<std::size_t>(n) * 36);
  std::vector<int> children(n, 0);
  for (int j = 0; j < n; ++j)
    if (skeleton.parents[j] >= 0) ++children[skeleton.parents[j]];
  for (int j = 0; j < n; ++j) {
    const int p = skeleton.parents[j];
    if (p < 0) continue;
    // A root with a single child is a placement joint (Bandai-Namco's joint_Root on the
    // floor, a game rig's "root"): a box from it to the pelvis would be a pole, not a body.
    if (skeleton.parents[p] < 0 && children[p] == 1) continue;
    const double len = (rest_world[j] - rest_world[p]).norm();
    if (!(len >= 1e-3)) continue;
    const double half = 0.5 * std::min(width_ratio * len, max_width);
    AddBox(rest_world[p], rest_world[j], half, 0.4 * half, p, &mesh);
  }
  if (mesh.joint.empty()) {
    for (int j = 0; j < n; ++j) {
      if (skeleton.parents[j] >= 0) continue;
      const Vector3d h(0, 0.05, 0);
      AddBox(rest_world[j] - h, rest_world[j] + h, 0.05, 0.05, j, &mesh);
    }
  }
  return mesh;
}

}  // namespace mocap::detail
