// Forward kinematics against hand-computed poses.
#include "mocap/fk.h"

#include <gtest/gtest.h>

#include "mocap/rotation.h"
#include "support/test_support.h"

namespace {

using Eigen::Vector3d;

// A three-joint chain along X: root at (1, 2, 3), child 10 units along +X, grandchild 5 more.
mocap::Skeleton Chain() {
  mocap::Skeleton s;
  s.Add("root", -1, Vector3d(1, 2, 3));
  s.Add("a", 0, Vector3d(10, 0, 0));
  s.Add("b", 1, Vector3d(5, 0, 0));
  return s;
}

TEST(ForwardKinematics, RestPoseIsSumOfOffsets) {
  const auto s = Chain();
  auto m = mocap::Motion::Zero(1, 3, 1.0 / 30);
  for (int j = 0; j < 3; ++j) m.translation(0, j) = s.offsets[j];
  const auto w = mocap::ForwardKinematics(s, m);
  EXPECT_VEC_NEAR(w.position(0, 2), Vector3d(16, 2, 3), 1e-12);
}

TEST(ForwardKinematics, QuarterTurnsByHand) {
  // Root turns 90 degrees about Z: +X becomes +Y. Joint a turns 90 degrees about Y in its frame:
  // its child offset (5,0,0) becomes (0,0,-5) in a's parent frame, then Z-turn keeps Z.
  const auto s = Chain();
  auto m = mocap::Motion::Zero(1, 3, 1.0 / 30);
  for (int j = 0; j < 3; ++j) m.translation(0, j) = s.offsets[j];
  m.rotation(0, 0) = Eigen::Quaterniond(Eigen::AngleAxisd(mocap::kPi / 2, Vector3d::UnitZ()));
  m.rotation(0, 1) = Eigen::Quaterniond(Eigen::AngleAxisd(mocap::kPi / 2, Vector3d::UnitY()));
  const auto w = mocap::ForwardKinematics(s, m);
  EXPECT_VEC_NEAR(w.position(0, 0), Vector3d(1, 2, 3), 1e-12);
  EXPECT_VEC_NEAR(w.position(0, 1), Vector3d(1, 12, 3), 1e-12);
  EXPECT_VEC_NEAR(w.position(0, 2), Vector3d(1, 12, -2), 1e-12);
}

}  // namespace
