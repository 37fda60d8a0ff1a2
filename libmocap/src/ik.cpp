#include "mocap/ik.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <string>

#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/fk.h"

namespace mocap {
namespace {

constexpr int kMaxChildren = 16;
constexpr double kTiny = 1e-12;

// Rotation taking unit-ish direction a onto b with the smallest angle.
Eigen::Quaterniond Swing(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return Eigen::Quaterniond::FromTwoVectors(a, b);
}

Eigen::Vector3d Capped(const Eigen::Vector3d& d, double cap) {
  const double n = d.norm();
  return n > cap && n > 0 ? Eigen::Vector3d(d * (cap / n)) : d;
}

}  // namespace

namespace {

// FitPoseToPositions with the twist reference given either in the world (world_reference) or
// relative to each joint's fitted parent (local_reference); both null: the parent's rotation.
void FitPose(const Skeleton& skeleton, const Eigen::Vector3d* positions,
             const Eigen::Quaterniond* world_reference, const Eigen::Quaterniond* local_reference,
             Eigen::Quaterniond* local_rotations, Eigen::Quaterniond* world_rotations) {
  const int n = skeleton.num_joints();
  // World rotations are needed for parents, and child lists for every joint: on the stack for
  // skeletons of up to 64 joints, so that a frame allocates nothing.
  constexpr int kStack = 64;
  Eigen::Quaterniond stack_world[kStack];
  int stack_links[2 * kStack];
  std::vector<Eigen::Quaterniond> heap_world;
  std::vector<int> heap_links;
  Eigen::Quaterniond* world = world_rotations;
  int* links = stack_links;
  if (n > kStack) {
    heap_links.resize(2 * static_cast<std::size_t>(n));
    links = heap_links.data();
  }
  if (!world) {
    if (n <= kStack) {
      world = stack_world;
    } else {
      heap_world.resize(n);
      world = heap_world.data();
    }
  }
  int* first_child = links;
  int* next_sibling = links + n;
  for (int j = 0; j < n; ++j) first_child[j] = next_sibling[j] = -1;
  for (int k = n - 1; k >= 0; --k) {
    const int p = skeleton.parents[k];
    if (p < 0) continue;
    next_sibling[k] = first_child[p];
    first_child[p] = k;
  }
  int children[kMaxChildren];
  for (int j = 0; j < n; ++j) {
    const int p = skeleton.parents[j];
    const Eigen::Quaterniond parent = p < 0 ? Eigen::Quaterniond::Identity() : world[p];
    const Eigen::Quaterniond ref = world_reference ? world_reference[j]
                                   : local_reference
                                       ? Eigen::Quaterniond(parent * local_reference[j])
                                       : parent;
    int nc = 0;
    for (int k = first_child[j]; k >= 0 && nc < kMaxChildren; k = next_sibling[k])
      if (skeleton.offsets[k].squaredNorm() > kTiny &&
          (positions[k] - positions[j]).squaredNorm() > kTiny)
        children[nc++] = k;
    Eigen::Quaterniond w = ref;
    if (nc == 1) {
      const int c = children[0];
      w = Swing(ref * skeleton.offsets[c], positions[c] - positions[j]) * ref;
    } else if (nc >= 2) {
      // Least-squares rotation of the rest directions onto the observed ones (Kabsch).
      Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
      for (int i = 0; i < nc; ++i) {
        const int c = children[i];
        h += (positions[c] - positions[j]).normalized() *
             skeleton.offsets[c].normalized().transpose();
      }
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const auto& sv = svd.singularValues();
      if (sv(1) < 1e-9 * std::max(1.0, sv(0))) {
        const int c = children[0];  // collinear children: one direction is all we know
        w = Swing(ref * skeleton.offsets[c], positions[c] - positions[j]) * ref;
      } else {
        Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
        d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
        w = Eigen::Quaterniond(svd.matrixU() * d * svd.matrixV().transpose());
      }
    }
    w.normalize();
    world[j] = w;
    local_rotations[j] = (parent.conjugate() * w).normalized();
  }
}

}  // namespace

void FitPoseToPositions(const Skeleton& skeleton, const Eigen::Vector3d* positions,
                        const Eigen::Quaterniond* twist_reference,
                        Eigen::Quaterniond* local_rotations, Eigen::Quaterniond* world_rotations) {
  FitPose(skeleton, positions, twist_reference, nullptr, local_rotations, world_rotations);
}

void FitPoseKeepingTwist(const Skeleton& skeleton, const Eigen::Vector3d* positions,
                         const Eigen::Quaterniond* local_reference,
                         Eigen::Quaterniond* local_rotations, Eigen::Quaterniond* world_rotations) {
  FitPose(skeleton, positions, nullptr, local_reference, local_rotations, world_rotations);
}

Motion FitMotionToPositions(const Skeleton& skeleton, const std::vector<Eigen::Vector3d>& positions,
                            int num_frames, double frame_time) {
  const int n = skeleton.num_joints();
  if (positions.size() != static_cast<std::size_t>(num_frames) * n)
    throw Error("FitMotionToPositions: " + std::to_string(positions.size()) + " positions for " +
                std::to_string(num_frames) + " frames of " + std::to_string(n) + " joints");
  Motion m = Motion::Zero(num_frames, n, frame_time);
  for (int f = 0; f < num_frames; ++f) {
    FitPoseToPositions(skeleton, &positions[m.Index(f, 0)], nullptr, &m.rotations[m.Index(f, 0)],
                       nullptr);
    for (int j = 0; j < n; ++j)
      m.translation(f, j) =
          skeleton.parents[j] < 0 ? positions[m.Index(f, j)] : skeleton.offsets[j];
  }
  return m;
}

void SolveTwoBone(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  const Eigen::Vector3d& goal, Eigen::Quaterniond* delta_a,
                  Eigen::Quaterniond* delta_b, bool may_straighten) {
  const double lab = (b - a).norm();
  const double lcb = (c - b).norm();
  *delta_a = Eigen::Quaterniond::Identity();
  *delta_b = Eigen::Quaterniond::Identity();
  if (lab < kTiny || lcb < kTiny) return;
  const double eps = 1e-6 * (lab + lcb);
  // Never stretch the chain beyond its current extension: straightening a nearly straight
  // knee to reach a goal moves the knee far more than the goal asks.
  const double current = may_straighten ? lab + lcb : (c - a).norm();
  const double lat =
      std::clamp((goal - a).norm(), std::abs(lab - lcb) + eps,
                 std::max(std::abs(lab - lcb) + eps, std::min(current, lab + lcb - eps)));
  // Bend at b so that |c - a| becomes lat.
  const Eigen::Vector3d ba = (a - b) / lab;
  const Eigen::Vector3d bc = (c - b) / lcb;
  const double angle0 = std::acos(std::clamp(ba.dot(bc), -1.0, 1.0));
  const double angle1 =
      std::acos(std::clamp((lab * lab + lcb * lcb - lat * lat) / (2 * lab * lcb), -1.0, 1.0));
  Eigen::Vector3d axis = ba.cross(bc);
  if (axis.norm() < 1e-9) {
    // Straight chain: bend about an axis perpendicular to it (the one nearest world X).
    axis = (c - a).cross(Eigen::Vector3d::UnitZ());
    if (axis.norm() < 1e-9) axis = (c - a).cross(Eigen::Vector3d::UnitX());
  }
  axis.normalize();
  const Eigen::Quaterniond bend(Eigen::AngleAxisd(angle1 - angle0, axis));
  const Eigen::Vector3d c1 = b + bend * (c - b);
  const Eigen::Vector3d from = c1 - a;
  const Eigen::Vector3d to = goal - a;
  const Eigen::Quaterniond swing =
      from.norm() > kTiny && to.norm() > kTiny ? Swing(from, to) : Eigen::Quaterniond::Identity();
  *delta_a = swing;
  *delta_b = swing * bend;
}

namespace {

void RequireMocap21(const Skeleton& skeleton, const Motion& motion, const char* what) {
  using namespace mocap21;
  bool ok = skeleton.num_joints() == kCount && motion.num_joints == kCount;
  for (int j = 0; ok && j < kCount; ++j) ok = skeleton.names[j] == kNames[j];
  if (!ok) throw Error(std::string(what) + ": the skeleton is not mocap21");
}

}  // namespace

void ReachFeet(const Skeleton& skeleton, Motion* motion,
               const std::vector<Eigen::Vector3d>& positions) {
  using namespace mocap21;
  constexpr double kReach = 1e-4;  // metres
  RequireMocap21(skeleton, *motion, "ReachFeet");
  const int nf = motion->num_frames;
  if (positions.size() != static_cast<std::size_t>(nf) * kCount)
    throw Error("ReachFeet: " + std::to_string(positions.size()) + " positions for " +
                std::to_string(nf) + " frames of " + std::to_string(kCount) + " joints");
  std::vector<Eigen::Vector3d> pos(kCount);
  std::vector<Eigen::Quaterniond> rot(kCount);
  for (int f = 0; f < nf; ++f) {
    const Eigen::Vector3d* want = &positions[static_cast<std::size_t>(f) * kCount];
    for (int side = 0; side < 2; ++side) {
      const int upper = side == 0 ? LeftUpperLeg : RightUpperLeg;
      const int lower = upper + 1, foot = upper + 2, toes = upper + 3;
      ForwardKinematicsFrame(skeleton, *motion, f, pos.data(), rot.data());
      // Within kReach the foot is where it should be: a pose fitted to its own positions (float
      // features of real motion) stays as it is, where a nearly straight knee would turn by a
      // tenth of a degree for a micrometre.
      if ((pos[foot] - want[foot]).norm() <= kReach && (pos[toes] - want[toes]).norm() <= kReach)
        continue;
      Eigen::Quaterniond da, db;
      SolveTwoBone(pos[upper], pos[lower], pos[foot], want[foot], &da, &db);
      const Eigen::Quaterniond wa = da * rot[upper];
      const Eigen::Quaterniond wb = db * rot[lower];
      motion->rotation(f, upper) = (rot[skeleton.parents[upper]].conjugate() * wa).normalized();
      motion->rotation(f, lower) = (wa.conjugate() * wb).normalized();
      motion->rotation(f, foot) = (wb.conjugate() * rot[foot]).normalized();
      // The foot, now at its ankle goal, keeps its world orientation: turn it onto the toes.
      ForwardKinematicsFrame(skeleton, *motion, f, pos.data(), rot.data());
      const Eigen::Vector3d from = pos[toes] - pos[foot];
      const Eigen::Vector3d to = want[toes] - pos[foot];
      if (from.norm() > kTiny && to.norm() > kTiny)
        motion->rotation(f, foot) =
            (rot[lower].conjugate() * Swing(from, to) * rot[foot]).normalized();
    }
  }
}

void PinFeet(const Skeleton& skeleton, Motion* motion, const Eigen::MatrixXf& contacts,
             const FootPinOptions& options, FootPinReport* report) {
  using namespace mocap21;
  RequireMocap21(skeleton, *motion, "PinFeet");
  const int nf = motion->num_frames;
  if (contacts.rows() != nf || contacts.cols() != 4)
    throw Error("PinFeet: contacts must be " + std::to_string(nf) + " x 4");
  if (report) {
    report->slide_before_cm = FootSlidingCm(skeleton, *motion, contacts);
    report->contact_frames = static_cast<int>((contacts.array() > 0.5f).count());
  }
  const std::vector<Eigen::Vector3d>* ref = options.reference;
  if (ref && ref->size() != static_cast<std::size_t>(nf) * kCount)
    throw Error("PinFeet: the reference has " + std::to_string(ref->size()) +
                " positions, the motion " + std::to_string(nf) + " frames of " +
                std::to_string(kCount) + " joints");
  if (nf == 0) return;
  const int blend = std::max(0, options.blend_frames);
  std::vector<Eigen::Vector3d> pos(kCount);
  std::vector<Eigen::Quaterniond> rot(kCount);
  // Goal and weight per frame for each of the 4 contact joints.
  const int joints[4] = {LeftFoot, LeftToes, RightFoot, RightToes};
  WorldPose world = ForwardKinematics(skeleton, *motion);
  std::vector<Eigen::Vector3d> goal(static_cast<std::size_t>(nf) * 4);
  std::vector<double> weight(static_cast<std::size_t>(nf) * 4, 0.0);
  for (int k = 0; k < 4; ++k) {
    const int j = joints[k];
    int f = 0;
    while (f < nf) {
      if (contacts(f, k) <= 0.5f) {
        ++f;
        continue;
      }
      int e = f;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero(), ref_mean = Eigen::Vector3d::Zero();
      for (; e < nf && contacts(e, k) > 0.5f; ++e) {
        mean += world.position(e, j);
        if (ref) ref_mean += (*ref)[static_cast<std::size_t>(e) * kCount + j];
      }
      mean /= (e - f);
      ref_mean /= (e - f);
      for (int g = std::max(0, f - blend); g < std::min(nf, e + blend); ++g) {
        double w = 1.0;
        if (g < f) w = 1.0 - static_cast<double>(f - g) / (blend + 1);
        if (g >= e) w = 1.0 - static_cast<double>(g - e + 1) / (blend + 1);
        const std::size_t i = static_cast<std::size_t>(g) * 4 + k;
        if (w > weight[i]) {
          weight[i] = w;
          goal[i] =
              ref ? mean + ((*ref)[static_cast<std::size_t>(g) * kCount + j] - ref_mean) : mean;
        }
      }
      f = e;
    }
  }
  for (int f = 0; f < nf; ++f) {
    for (int side = 0; side < 2; ++side) {
      const int upper = side == 0 ? LeftUpperLeg : RightUpperLeg;
      const int lower = upper + 1, foot = upper + 2, toes = upper + 3;
      const std::size_t ia = static_cast<std::size_t>(f) * 4 + side * 2;
      const std::size_t it = ia + 1;
      if (weight[ia] <= 0 && weight[it] <= 0) continue;
      ForwardKinematicsFrame(skeleton, *motion, f, pos.data(), rot.data());
      if (weight[ia] > 0) {
        Eigen::Vector3d target = goal[ia];
        target.y() = pos[foot].y();
        target = pos[foot] + Capped(weight[ia] * (target - pos[foot]), options.max_correction);
        Eigen::Quaterniond da, db;
        SolveTwoBone(pos[upper], pos[lower], pos[foot], target, &da, &db);
        const Eigen::Quaterniond wa = da * rot[upper];
        const Eigen::Quaterniond wb = db * rot[lower];
        const Eigen::Quaterniond wfoot = rot[foot];  // keep the foot's world orientation
        motion->rotation(f, upper) = (rot[skeleton.parents[upper]].conjugate() * wa).normalized();
        motion->rotation(f, lower) = (wa.conjugate() * wb).normalized();
        motion->rotation(f, foot) = (wb.conjugate() * wfoot).normalized();
        ForwardKinematicsFrame(skeleton, *motion, f, pos.data(), rot.data());
      }
      if (weight[it] > 0) {
        Eigen::Vector3d target = goal[it];
        target.y() = pos[toes].y();
        target = pos[toes] + Capped(weight[it] * (target - pos[toes]), options.max_correction);
        const Eigen::Vector3d from = pos[toes] - pos[foot];
        const Eigen::Vector3d to = target - pos[foot];
        if (from.norm() > kTiny && to.norm() > kTiny) {
          const Eigen::Quaterniond wf = Swing(from, to) * rot[foot];
          motion->rotation(f, foot) = (rot[lower].conjugate() * wf).normalized();
        }
      }
    }
  }
  if (report) report->slide_after_cm = FootSlidingCm(skeleton, *motion, contacts);
}

}  // namespace mocap
