// The canonical skeletons against what canonical.h promises: the tables' names and parents,
// a T-pose facing +Z with the left side at +X, exact left/right symmetry, feet lowest.
#include "mocap/canonical.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mocap/fk.h"
#include "mocap/motion.h"

namespace {

namespace J = mocap::mocap21;

// World positions of the rest pose (identity rotations; a joint's translation is its offset).
std::vector<Eigen::Vector3d> Rest(const mocap::Skeleton& s) {
  auto m = mocap::Motion::Zero(1, s.num_joints(), 1.0 / 30);
  for (int j = 0; j < s.num_joints(); ++j) m.translation(0, j) = s.offsets[j];
  const auto pose = mocap::ForwardKinematics(s, m);
  std::vector<Eigen::Vector3d> p;
  for (int j = 0; j < s.num_joints(); ++j) p.push_back(pose.position(0, j));
  return p;
}

TEST(Canonical, Mocap21IsTheTableInATPose) {
  const auto s = mocap::Mocap21Skeleton();
  ASSERT_EQ(s.num_joints(), J::kCount);
  for (int j = 0; j < J::kCount; ++j) {
    EXPECT_EQ(s.names[j], J::kNames[j]);
    EXPECT_EQ(s.parents[j], J::kParents[j]);
    EXPECT_FALSE(s.is_end_site[j]);
  }
  EXPECT_NO_THROW(s.Validate());
  const auto p = Rest(s);
  // Left is +X, and the arms reach out along X at one height (a T-pose).
  EXPECT_GT(p[J::LeftHand].x(), 0.5);
  EXPECT_LT(p[J::RightHand].x(), -0.5);
  EXPECT_NEAR(p[J::LeftHand].y(), p[J::LeftUpperArm].y(), 1e-9);
  EXPECT_NEAR(p[J::LeftHand].z(), p[J::LeftUpperArm].z(), 1e-9);
  // Mirror partners are mirror images across X = 0.
  for (int j = 0; j < J::kCount; ++j) {
    SCOPED_TRACE(s.names[j]);
    const auto& q = p[J::kMirror[j]];
    EXPECT_NEAR(p[j].x(), -q.x(), 1e-12);
    EXPECT_NEAR(p[j].y(), q.y(), 1e-12);
    EXPECT_NEAR(p[j].z(), q.z(), 1e-12);
  }
  // Standing: the toes are the lowest joints, the head the highest, the toes ahead (+Z) of the
  // ankles, and the figure is of adult size (head base 1.4 to 1.75 m above the toes).
  for (int j = 0; j < J::kCount; ++j) {
    EXPECT_GE(p[j].y(), p[J::LeftToes].y() - 1e-9) << s.names[j];
    EXPECT_LE(p[j].y(), p[J::Head].y() + 1e-9) << s.names[j];
  }
  EXPECT_GT(p[J::LeftToes].z(), p[J::LeftFoot].z());
  const double h = p[J::Head].y() - p[J::LeftToes].y();
  EXPECT_GT(h, 1.4);
  EXPECT_LT(h, 1.75);
}

TEST(Canonical, Mvn23IsTheTableAndSymmetric) {
  const auto s = mocap::Mvn23Skeleton();
  ASSERT_EQ(s.num_joints(), mocap::mvn23::kCount);
  for (int j = 0; j < mocap::mvn23::kCount; ++j) {
    EXPECT_EQ(s.names[j], mocap::mvn23::kNames[j]);
    EXPECT_EQ(s.parents[j], mocap::mvn23::kParents[j]);
  }
  const auto p = Rest(s);
  const int lw = s.Find("LeftWrist"), rw = s.Find("RightWrist");
  ASSERT_GE(lw, 0);
  ASSERT_GE(rw, 0);
  EXPECT_GT(p[lw].x(), 0.4);
  EXPECT_NEAR(p[lw].x(), -p[rw].x(), 1e-12);
  EXPECT_NEAR(p[lw].y(), p[rw].y(), 1e-12);
}

}  // namespace
