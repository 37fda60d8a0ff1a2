#include "mocap/skeleton.h"

#include <string>

#include "mocap/error.h"

namespace mocap {

int Skeleton::Find(std::string_view name) const {
  for (int j = 0; j < num_joints(); ++j)
    if (names[j] == name) return j;
  return -1;
}

int Skeleton::Add(std::string name, int parent, const Eigen::Vector3d& offset, bool end_site) {
  const int index = num_joints();
  if (parent >= index || parent < -1) throw UsageError("Skeleton::Add: parent out of order");
  names.push_back(std::move(name));
  parents.push_back(parent);
  offsets.push_back(offset);
  is_end_site.push_back(end_site);
  return index;
}

std::vector<int> Skeleton::Children(int j) const {
  std::vector<int> out;
  for (int k = j + 1; k < num_joints(); ++k)
    if (parents[k] == j) out.push_back(k);
  return out;
}

void Skeleton::Validate() const {
  const std::size_t n = names.size();
  if (parents.size() != n || offsets.size() != n || is_end_site.size() != n)
    throw Error("skeleton arrays differ in size");
  for (std::size_t j = 0; j < n; ++j) {
    if (parents[j] < -1 || parents[j] >= static_cast<int>(j))
      throw Error("skeleton joint '" + names[j] + "' has parent " + std::to_string(parents[j]) +
                  ", not before it");
    if (!offsets[j].allFinite()) throw Error("skeleton joint '" + names[j] + "' offset not finite");
  }
}

bool SameSkeleton(const Skeleton& a, const Skeleton& b) {
  if (a.names != b.names || a.parents != b.parents || a.offsets.size() != b.offsets.size())
    return false;
  for (std::size_t j = 0; j < a.offsets.size(); ++j)
    if ((a.offsets[j] - b.offsets[j]).norm() > 1e-9 * (1 + a.offsets[j].norm())) return false;
  return true;
}

}  // namespace mocap
