#include "mocap/canonical.h"

#include <string>

namespace mocap {

Skeleton Mocap21Skeleton() {
  using V = Eigen::Vector3d;
  // Hips at 0.95 m; legs 0.42 + 0.40 m; ankle 0.08 m above the floor; toes 0.14 m forward.
  const std::array<V, mocap21::kCount> off = {
      V(0, 0.95, 0),    V(0, 0.10, 0),     V(0, 0.15, 0),      V(0, 0.20, 0),     V(0, 0.10, 0),
      V(0.04, 0.17, 0), V(0.13, 0, 0),     V(0.28, 0, 0),      V(0.25, 0, 0),     V(-0.04, 0.17, 0),
      V(-0.13, 0, 0),   V(-0.28, 0, 0),    V(-0.25, 0, 0),     V(0.09, -0.05, 0), V(0, -0.42, 0),
      V(0, -0.40, 0),   V(0, -0.05, 0.14), V(-0.09, -0.05, 0), V(0, -0.42, 0),    V(0, -0.40, 0),
      V(0, -0.05, 0.14)};
  Skeleton s;
  for (int j = 0; j < mocap21::kCount; ++j)
    s.Add(std::string(mocap21::kNames[j]), mocap21::kParents[j], off[j]);
  return s;
}

Skeleton Mvn23Skeleton() {
  using V = Eigen::Vector3d;
  const std::array<V, mvn23::kCount> off = {
      V(0, 0.95, 0),      V(0, 0.08, 0),    V(0, 0.08, 0),     V(0, 0.08, 0),     V(0, 0.08, 0),
      V(0, 0.16, 0),      V(0, 0.10, 0),    V(-0.03, 0.12, 0), V(-0.14, 0, 0),    V(-0.28, 0, 0),
      V(-0.25, 0, 0),     V(0.03, 0.12, 0), V(0.14, 0, 0),     V(0.28, 0, 0),     V(0.25, 0, 0),
      V(-0.09, -0.05, 0), V(0, -0.42, 0),   V(0, -0.40, 0),    V(0, -0.05, 0.14), V(0.09, -0.05, 0),
      V(0, -0.42, 0),     V(0, -0.40, 0),   V(0, -0.05, 0.14)};
  Skeleton s;
  for (int j = 0; j < mvn23::kCount; ++j)
    s.Add(std::string(mvn23::kNames[j]), mvn23::kParents[j], off[j]);
  return s;
}

}  // namespace mocap
