// mocap::Skeleton: topological joints, lookup, children and validation, on a hand-built case.
#include "mocap/skeleton.h"

#include <gtest/gtest.h>

#include "mocap/error.h"

namespace {

mocap::Skeleton Tiny() {
  mocap::Skeleton s;
  s.Add("Hips", -1, Eigen::Vector3d(0, 1, 0));
  s.Add("LeftLeg", 0, Eigen::Vector3d(0.1, -0.5, 0));
  s.Add("RightLeg", 0, Eigen::Vector3d(-0.1, -0.5, 0));
  s.Add("LeftLeg_end", 1, Eigen::Vector3d(0, -0.4, 0), true);
  return s;
}

TEST(Skeleton, FindChildrenAndValidate) {
  const auto s = Tiny();
  EXPECT_EQ(s.num_joints(), 4);
  EXPECT_EQ(s.Find("RightLeg"), 2);
  EXPECT_EQ(s.Find("rightleg"), -1) << "names are exact";
  EXPECT_EQ(s.Children(0), (std::vector<int>{1, 2}));
  EXPECT_EQ(s.Children(1), (std::vector<int>{3}));
  EXPECT_TRUE(s.Children(3).empty());
  EXPECT_TRUE(s.is_end_site[3]);
  EXPECT_NO_THROW(s.Validate());
  auto bad = s;
  bad.parents[1] = 2;  // a parent after its child
  EXPECT_THROW(bad.Validate(), mocap::Error);
  bad = s;
  bad.offsets.pop_back();
  EXPECT_THROW(bad.Validate(), mocap::Error);
}

}  // namespace
