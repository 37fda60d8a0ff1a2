// Inverse kinematics: positions back to rotations, two-bone reach, foot pinning.
#include "mocap/ik.h"

#include <gtest/gtest.h>

#include <random>

#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/fk.h"
#include "mocap/rotation.h"
#include "support/test_support.h"

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

mocap::Motion RandomPoses(const mocap::Skeleton& s, int frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  auto m = mocap::Motion::Zero(frames, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < s.num_joints(); ++j) {
      m.rotation(f, j) =
          mocap::EulerToQuat(Vector3d(u(rng), u(rng), u(rng)), mocap::EulerOrder::Parse("ZXY"));
      m.translation(f, j) = s.offsets[j];
    }
  for (int f = 0; f < frames; ++f) m.translation(f, 0) = Vector3d(u(rng), 0.9, u(rng));
  return m;
}

TEST(Ik, FitReproducesPositionsOfRandomPoses) {
  const auto s = mocap::Mocap21Skeleton();
  const auto m = RandomPoses(s, 20, 7);
  const auto w = mocap::ForwardKinematics(s, m);
  const auto fitted = mocap::FitMotionToPositions(s, w.positions, m.num_frames, m.frame_time);
  const auto w2 = mocap::ForwardKinematics(s, fitted);
  for (std::size_t i = 0; i < w.positions.size(); ++i)
    EXPECT_VEC_NEAR(w2.positions[i], w.positions[i], 1e-9);
  // Joints with several children are fully determined: their world rotations come back.
  for (int f = 0; f < m.num_frames; ++f)
    for (int j : {0, 2})
      EXPECT_QUAT_NEAR(w2.rotations[m.Index(f, j)], w.rotations[m.Index(f, j)], 1e-7);
}

TEST(Ik, FitKeepsSkeletonBoneLengthsWhateverTheInput) {
  const auto s = mocap::Mocap21Skeleton();
  auto w = mocap::ForwardKinematics(s, RandomPoses(s, 1, 3));
  // Stretch the input: lengths must stay the skeleton's, directions follow the input.
  for (auto& p : w.positions) p *= 1.7;
  const auto fitted = mocap::FitMotionToPositions(s, w.positions, 1, 1.0 / 30);
  const auto w2 = mocap::ForwardKinematics(s, fitted);
  for (int j = 1; j < s.num_joints(); ++j) {
    const int p = s.parents[j];
    EXPECT_NEAR((w2.positions[j] - w2.positions[p]).norm(), s.offsets[j].norm(), 1e-9);
    if (s.parents[j] != 0 && s.parents[j] != 2) {  // single-child parents: direction exact
      EXPECT_NEAR((w2.positions[j] - w2.positions[p])
                      .normalized()
                      .dot((w.positions[j] - w.positions[p]).normalized()),
                  1.0, 1e-9);
    }
  }
}

TEST(Ik, TwoBoneReachesAReachableGoal) {
  const Vector3d a(0, 1, 0), b(0, 0.5, 0.05), c(0, 0, 0);
  const Vector3d goal(0.1, 0.1, 0.1);
  Quaterniond da, db;
  mocap::SolveTwoBone(a, b, c, goal, &da, &db);
  // Apply: b rotates with a's delta, c with b's total world delta about b.
  const Vector3d b1 = a + da * (b - a);
  const Vector3d c1 = b1 + db * (c - b);
  EXPECT_VEC_NEAR(c1, goal, 1e-9);
  EXPECT_NEAR((b1 - a).norm(), (b - a).norm(), 1e-12);
  EXPECT_NEAR((c1 - b1).norm(), (c - b).norm(), 1e-12);
}

// A model's legs are not the skeleton's length. Positions with the upper body 3 cm lower over
// the same feet: the fit alone keeps bone lengths along the given directions, so its ankles land
// about 3 cm below the given ones. ReachFeet bends the knees until ankles and toes are where the
// positions put them, hips and bone lengths untouched.
TEST(Ik, ReachFeetPutsShortLegsFeetWhereThePositionsAre) {
  using namespace mocap::mocap21;
  const auto s = mocap::Mocap21Skeleton();
  const int n = 3;
  auto m = mocap::Motion::Zero(n, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < n; ++f) {
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
    m.translation(f, 0).x() += 0.1 * f;
    for (int k : {LeftUpperLeg, RightUpperLeg})
      m.rotation(f, k) = Quaterniond(Eigen::AngleAxisd(-0.2 - 0.1 * f, Vector3d::UnitX()));
    for (int k : {LeftLowerLeg, RightLowerLeg})
      m.rotation(f, k) = Quaterniond(Eigen::AngleAxisd(0.4, Vector3d::UnitX()));
  }
  auto given = mocap::ForwardKinematics(s, m).positions;
  for (int f = 0; f < n; ++f)
    for (int j = 0; j < s.num_joints(); ++j)
      if (j < LeftLowerLeg || j == RightUpperLeg) given[m.Index(f, j)].y() -= 0.03;
  auto fitted = mocap::FitMotionToPositions(s, given, n, m.frame_time);
  const auto before = mocap::ForwardKinematics(s, fitted);
  for (int f = 0; f < n; ++f)
    EXPECT_LT(before.position(f, LeftFoot).y(), given[m.Index(f, LeftFoot)].y() - 0.02);
  mocap::ReachFeet(s, &fitted, given);
  const auto after = mocap::ForwardKinematics(s, fitted);
  for (int f = 0; f < n; ++f) {
    for (int j : {LeftFoot, LeftToes, RightFoot, RightToes})
      EXPECT_VEC_NEAR(after.position(f, j), given[m.Index(f, j)], 1e-6);
    EXPECT_VEC_NEAR(after.position(f, Hips), given[m.Index(f, Hips)], 1e-12);
    EXPECT_VEC_NEAR(after.position(f, LeftHand), before.position(f, LeftHand), 1e-12);
    for (int j = 1; j < s.num_joints(); ++j)
      EXPECT_NEAR((after.position(f, j) - after.position(f, s.parents[j])).norm(),
                  s.offsets[j].norm(), 1e-9);
  }
  EXPECT_THROW(mocap::ReachFeet(s, &fitted, {}), mocap::Error);
}

TEST(Ik, PinFeetStopsASlidingStance) {
  // Standing still but the whole body drifts 0.5 mm a frame along +X: the feet slide.
  const auto s = mocap::Mocap21Skeleton();
  const int n = 20;
  auto m = mocap::Motion::Zero(n, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < n; ++f) {
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
    m.translation(f, 0).x() += 0.0005 * f;
    // Bend the knees a little so that two-bone IK has room.
    for (int k : {13, 17})
      m.rotation(f, k) = Quaterniond(Eigen::AngleAxisd(-0.3, Vector3d::UnitX()));
    for (int k : {14, 18})
      m.rotation(f, k) = Quaterniond(Eigen::AngleAxisd(0.6, Vector3d::UnitX()));
  }
  Eigen::MatrixXf contacts = Eigen::MatrixXf::Ones(n, 4);
  mocap::FootPinReport r;
  mocap::PinFeet(s, &m, contacts, {}, &r);
  EXPECT_NEAR(r.slide_before_cm, 0.05, 1e-9);
  EXPECT_LT(r.slide_after_cm, 0.01);
  const auto w = mocap::ForwardKinematics(s, m);
  for (int j = 1; j < s.num_joints(); ++j)
    EXPECT_NEAR((w.position(5, j) - w.position(5, s.parents[j])).norm(), s.offsets[j].norm(), 1e-9);
}

// A stance that drifts along +X by `drift` metres a frame, knees bent a little so that two-bone IK
// has room.
mocap::Motion DriftingStance(const mocap::Skeleton& s, int n, double drift) {
  auto m = mocap::Motion::Zero(n, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < n; ++f) {
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
    m.translation(f, 0).x() += drift * f;
    for (int k : {13, 17})
      m.rotation(f, k) = Quaterniond(Eigen::AngleAxisd(-0.3, Vector3d::UnitX()));
    for (int k : {14, 18})
      m.rotation(f, k) = Quaterniond(Eigen::AngleAxisd(0.6, Vector3d::UnitX()));
  }
  return m;
}

// With a reference (the clip a residual transfer started from), a pin keeps the reference's own
// drift and takes out only what was added: the reference pinned against itself does not move,
// and a motion that slides 0.5 mm a frame more than its reference's 0.3 mm comes back to 0.3 mm.
TEST(Ik, PinFeetWithAReferenceKeepsTheReferencesOwnDrift) {
  const auto s = mocap::Mocap21Skeleton();
  const int n = 20;
  const auto reference = DriftingStance(s, n, 0.0003);
  const auto ref_pos = mocap::ForwardKinematics(s, reference).positions;
  const Eigen::MatrixXf contacts = Eigen::MatrixXf::Ones(n, 4);
  mocap::FootPinOptions po;
  po.reference = &ref_pos;
  auto same = reference;
  mocap::FootPinReport r;
  mocap::PinFeet(s, &same, contacts, po, &r);
  EXPECT_NEAR(r.slide_before_cm, 0.03, 1e-9);
  EXPECT_NEAR(r.slide_after_cm, 0.03, 1e-9);
  for (std::size_t i = 0; i < same.rotations.size(); ++i)
    EXPECT_LT(same.rotations[i].angularDistance(reference.rotations[i]), 1e-9) << i;
  // Without it, the same motion is held still.
  auto held = reference;
  mocap::PinFeet(s, &held, contacts, {}, &r);
  EXPECT_LT(r.slide_after_cm, 0.005);

  auto more = DriftingStance(s, n, 0.0008);
  mocap::PinFeet(s, &more, contacts, po, &r);
  EXPECT_NEAR(r.slide_before_cm, 0.08, 1e-9);
  EXPECT_NEAR(r.slide_after_cm, 0.03, 0.002);
  const auto w = mocap::ForwardKinematics(s, more);
  for (int f = 1; f < n; ++f)
    for (int j : {mocap::mocap21::LeftFoot, mocap::mocap21::RightFoot})
      EXPECT_NEAR(w.position(f, j).x() - w.position(f - 1, j).x(), 0.0003, 2e-5) << f;
  const std::vector<Vector3d> short_ref(ref_pos.begin(), ref_pos.end() - 1);
  po.reference = &short_ref;
  EXPECT_THROW(mocap::PinFeet(s, &more, contacts, po), mocap::Error);
}

}  // namespace
