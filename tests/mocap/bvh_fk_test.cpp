// Forward kinematics through the BVH reader against hand-computed positions, for every Euler
// order: channel semantics (rotations compose in the listed order, translation channels
// replace the OFFSET) checked end to end.
#include <gtest/gtest.h>

#include <string>

#include "mocap/bvh.h"
#include "mocap/fk.h"
#include "support/test_support.h"

namespace {

using Eigen::Vector3d;

// Root translated to (10, 20, 30) with three rotation channels in `order`, angles a0 a1 a2 in
// the listed order, and an End Site at OFFSET (1, 2, 3).
Vector3d EndSiteWorld(const std::string& order, double a0, double a1, double a2) {
  std::string ch;
  for (char c : order) ch += std::string(" ") + c + "rotation";
  const std::string t =
      "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition "
      "Zposition" +
      ch +
      "\n End Site\n {\n  OFFSET 1 2 3\n }\n}\nMOTION\n"
      "Frames: 1\nFrame Time: 0.1\n10 20 30 " +
      std::to_string(a0) + " " + std::to_string(a1) + " " + std::to_string(a2) + "\n";
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(mocap::ReadBvhString(t), &s, &m);
  return mocap::ForwardKinematics(s, m).position(0, 1);
}

struct Case {
  const char* order;
  Vector3d all90;  // angles 90 90 90
  Vector3d mixed;  // angles 90 0 -90
};

// By hand: v' = R1 (R2 (R3 v)) with v = (1, 2, 3), using
//   Rx(90): (x,y,z) -> (x,-z,y)   Ry(90): (x,y,z) -> (z,y,-x)   Rz(90): (x,y,z) -> (-y,x,z)
//   Rx(-90): (x,y,z) -> (x,z,-y)  Ry(-90): (x,y,z) -> (-z,y,x)  Rz(-90): (x,y,z) -> (y,-x,z)
// e.g. ZXY at 90 90 90: Ry v = (3,2,-1), Rx -> (3,1,2), Rz -> (-1,3,2).
const Case kCases[] = {
    {"XYZ", {3, -2, 1}, {2, -3, -1}}, {"XZY", {-2, 1, 3}, {-3, -1, 2}},
    {"YXZ", {1, -3, 2}, {3, -1, -2}}, {"YZX", {2, 1, -3}, {-2, 3, -1}},
    {"ZXY", {-1, 3, 2}, {-2, -3, 1}}, {"ZYX", {3, 2, -1}, {-3, 1, -2}},
};

TEST(BvhFk, EveryEulerOrderComposesInListedOrder) {
  const Vector3d root(10, 20, 30);
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.order);
    EXPECT_VEC_NEAR(EndSiteWorld(c.order, 90, 90, 90), root + c.all90, 1e-9);
    EXPECT_VEC_NEAR(EndSiteWorld(c.order, 90, 0, -90), root + c.mixed, 1e-9);
  }
}

TEST(BvhFk, TranslationChannelsReplaceOffsetOnAnyJoint) {
  // Child b has OFFSET (100, 100, 100) but Yposition 7 only: its local translation is
  // (100, 7, 100). Root a turns 90 degrees about Z, so b lands at R*(100, 7, 100) + a.
  const std::string t =
      "HIERARCHY\nROOT a\n{\nOFFSET 1 1 1\nCHANNELS 1 Zrotation\n"
      "JOINT b\n{\nOFFSET 100 100 100\nCHANNELS 2 Xrotation Yposition\n"
      "End Site\n{\nOFFSET 0 0 4\n}\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n90 0 7\n0 90 8\n";
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(mocap::ReadBvhString(t), &s, &m);
  EXPECT_VEC_NEAR(m.translation(0, 1), Vector3d(100, 7, 100), 0);
  EXPECT_VEC_NEAR(m.translation(0, 0), Vector3d(1, 1, 1), 0);  // no channels: OFFSET
  const auto w = mocap::ForwardKinematics(s, m);
  // Frame 1: Rz(90) (100,7,100) = (-7,100,100); plus root (1,1,1).
  EXPECT_VEC_NEAR(w.position(0, 1), Vector3d(-6, 101, 101), 1e-9);
  // End Site: b's X rotation is 0, so (0,0,4) -> Rz(90) (0,0,4) = (0,0,4).
  EXPECT_VEC_NEAR(w.position(0, 2), Vector3d(-6, 101, 105), 1e-9);
  // Frame 2: root unrotated, b at (101, 9, 101); b turns Rx(90): (0,0,4) -> (0,-4,0).
  EXPECT_VEC_NEAR(w.position(1, 1), Vector3d(101, 9, 101), 1e-9);
  EXPECT_VEC_NEAR(w.position(1, 2), Vector3d(101, 5, 101), 1e-9);
  EXPECT_EQ(s.is_end_site[2], true);
  EXPECT_EQ(s.names[2], "b_end");
}

TEST(BvhFk, OneAndTwoRotationChannels) {
  // Only Yrotation 90 then Xrotation 90 (two channels): R = Ry(90) Rx(90);
  // v = (1,2,3): Rx -> (1,-3,2), Ry -> (2,-3,-1).
  const std::string t =
      "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 2 Yrotation Xrotation\nEnd Site\n{\n"
      "OFFSET 1 2 3\n}\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n90 90\n";
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(mocap::ReadBvhString(t), &s, &m);
  EXPECT_VEC_NEAR(mocap::ForwardKinematics(s, m).position(0, 1), Vector3d(2, -3, -1), 1e-9);
}

}  // namespace
