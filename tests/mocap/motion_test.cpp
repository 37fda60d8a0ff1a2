// mocap::Motion: frame-major storage and its rate, on a hand-built case.
#include "mocap/motion.h"

#include <gtest/gtest.h>

namespace {

TEST(Motion, FrameMajorStorageAndRate) {
  auto m = mocap::Motion::Zero(3, 4, 1.0 / 30);
  EXPECT_EQ(m.num_frames, 3);
  EXPECT_EQ(m.num_joints, 4);
  EXPECT_DOUBLE_EQ(m.fps(), 30.0);
  EXPECT_DOUBLE_EQ(m.duration(), 0.1);
  EXPECT_EQ(m.Index(0, 0), 0u);
  EXPECT_EQ(m.Index(0, 3), 3u);
  EXPECT_EQ(m.Index(2, 1), 9u);  // frame-major: frame 2 starts at 2 * 4
  m.translation(2, 1) = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(m.translations[9], Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(m.rotation(1, 2).isApprox(Eigen::Quaterniond::Identity()));
  EXPECT_DOUBLE_EQ(mocap::Motion::Zero(1, 1, 0).fps(), 0.0) << "no rate, not infinity";
}

}  // namespace
