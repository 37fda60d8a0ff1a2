// Feature layouts against hand-computed frames, and the round trips of spec section 2.
#include "mocap/features.h"

#include <gtest/gtest.h>

#include <limits>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/fk.h"
#include "support/test_support.h"

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;
namespace p70 = mocap::positions70;

// mocap21 in its rest pose, hips at (x0 + speed * t, 0.95, 2), turned to face +X.
mocap::Motion Walker(int frames, double speed) {
  const auto s = mocap::Mocap21Skeleton();
  auto m = mocap::Motion::Zero(frames, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
    m.translation(f, 0) = Vector3d(1 + speed * f / 30.0, 0.95, 2);
    m.rotation(f, 0) = Quaterniond(Eigen::AngleAxisd(mocap::kPi / 2, Vector3d::UnitY()));
  }
  return m;
}

TEST(Features, LayoutNames) {
  EXPECT_EQ(mocap::ParseLayout("positions70"), mocap::Layout::Positions70);
  EXPECT_EQ(mocap::LayoutName(mocap::Layout::Euler70), "euler70");
  EXPECT_THROW(mocap::ParseLayout("positions73"), mocap::UsageError);
}

TEST(Features, HandBuiltWalkerFrame) {
  const auto s = mocap::Mocap21Skeleton();
  const auto clip = mocap::ExtractFeatureClip(s, Walker(30, 1.0));
  ASSERT_EQ(clip.frames.rows(), 30);
  ASSERT_EQ(clip.frames.cols(), 70);
  const auto& x = clip.frames;
  for (int f : {0, 15, 29}) {
    // In the root frame the body stands in its rest pose facing +Z: the left hand is at
    // x = 0.04 + 0.13 + 0.28 + 0.25, y = 0.95 + 0.10 + 0.15 + 0.17, z = 0.
    EXPECT_NEAR(x(f, 3 * mocap::mocap21::LeftHand), 0.70, 1e-6);
    EXPECT_NEAR(x(f, 3 * mocap::mocap21::LeftHand + 1), 1.37, 1e-6);
    EXPECT_NEAR(x(f, 3 * mocap::mocap21::LeftHand + 2), 0.0, 1e-6);
    EXPECT_NEAR(x(f, 1), 0.95, 1e-6);  // hips height; hips x, z are 0
    EXPECT_NEAR(x(f, 0), 0.0, 1e-6);
    // Moving along world +X = straight ahead at 1 m/s, no turning.
    EXPECT_NEAR(x(f, p70::kRootVelX), 0.0, 1e-5);
    EXPECT_NEAR(x(f, p70::kRootVelZ), 1.0, 1e-5);
    EXPECT_NEAR(x(f, p70::kTurn), 0.0, 1e-6);
    // 1 m/s is faster than the contact threshold: no contacts.
    for (int k = 0; k < 4; ++k) EXPECT_EQ(x(f, p70::kContactsBegin + k), 0.0f);
  }
  EXPECT_NEAR(clip.start.heading, mocap::kPi / 2, 1e-9);
  EXPECT_NEAR(clip.start.x, 1.0, 1e-12);
  // Standing still: ankles 8 cm and toes 3 cm above the floor, all four in contact.
  const auto still = mocap::ExtractFeatures(s, Walker(10, 0.0));
  for (int k = 0; k < 4; ++k) EXPECT_EQ(still(5, p70::kContactsBegin + k), 1.0f);
}

TEST(Features, TurningInPlaceGivesTheTurnRate) {
  const auto s = mocap::Mocap21Skeleton();
  auto m = Walker(60, 0.0);
  for (int f = 0; f < 60; ++f)
    m.rotation(f, 0) = Quaterniond(Eigen::AngleAxisd(1.0 * f / 30.0, Vector3d::UnitY()));
  const auto x = mocap::ExtractFeatures(s, m);
  // Constant rate: the smoothed facing is exact away from the ends.
  for (int f = 10; f < 50; ++f) EXPECT_NEAR(x(f, p70::kTurn), 1.0, 1e-4);
}

TEST(Features, DecodeRejectsWrongShapes) {
  mocap::FeatureOptions o;
  EXPECT_THROW(mocap::DecodeFeatures(Eigen::MatrixXf::Zero(5, 73), 30, o), mocap::Error);
  Eigen::MatrixXf nan = Eigen::MatrixXf::Zero(5, 70);
  nan(2, 3) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(mocap::DecodeFeatures(nan, 30, o), mocap::Error);
  EXPECT_THROW(mocap::ExtractFeatures(mocap::Mvn23Skeleton(), Walker(3, 0)), mocap::Error);
}

const char* kClips[] = {"dataset-2_walk_normal_001.bvh", "dataset-2_run_exhausted_002.bvh",
                        "dataset-2_walk-turn-left_feminine_003.bvh",
                        "dataset-2_raise-up-both-hands_elderly_001.bvh"};

TEST(Features, Positions70RoundTripOnBandaiClips) {
  MOCAP_REQUIRE_DATA(mocap_test::BandaiDir(), "Bandai-Namco clips");
  for (const char* name : kClips) {
    SCOPED_TRACE(name);
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(mocap_test::BandaiDir() + "/" + name), &s, &m);
    mocap::PipelineOptions po;
    const auto r = mocap::RoundTrip(s, m, po);
    EXPECT_LE(r.mean_unpinned_cm, 0.5);
    EXPECT_LE(r.worst_unpinned_cm, 2.0);
    EXPECT_LE(r.mean_cm, 0.5);  // pinning moves feet a little
    EXPECT_LE(r.slide_after_cm, r.slide_before_cm);
    EXPECT_GT(r.contact_frames, 0);
  }
}

TEST(Features, Euler70RoundTripIsFloatPrecision) {
  MOCAP_REQUIRE_DATA(mocap_test::BandaiDir(), "Bandai-Namco clips");
  for (const char* name : kClips) {
    SCOPED_TRACE(name);
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(mocap_test::BandaiDir() + "/" + name), &s, &m);
    mocap::PipelineOptions po;
    po.features.layout = mocap::Layout::Euler70;
    const auto clip = mocap::MotionToFeatures(s, m, po);
    EXPECT_EQ(clip.root_extra.cols(), 2);
    const auto r = mocap::RoundTrip(s, m, po);
    EXPECT_LE(r.mean_cm, 1e-3);
    EXPECT_LE(r.worst_cm, 1e-2);
  }
}

}  // namespace

namespace {

TEST(FeaturesCli, RoundTripRetargetMirrorResample) {
  const auto d = mocap_test::BandaiDir();
  MOCAP_REQUIRE_DATA(d, "Bandai-Namco clips");
  const std::string bin = mocap_test::MocapBinary();
  const std::string dir = mocap_test::TempDir("features-cli");
  const std::string clip = d + "/dataset-2_walk_normal_001.bvh";
  std::string out;
  ASSERT_EQ(mocap_test::Run(bin + " roundtrip --json " + clip, &out, false), 0) << out;
  for (const char* key : {"\"mean_cm\"", "\"worst_cm\"", "\"worst_joint\"", "\"worst_frame\"",
                          "\"slide_before_cm\"", "\"slide_after_cm\""})
    EXPECT_NE(out.find(key), std::string::npos) << key << " in " << out;
  // Retarget, then retarget the result again: mocap21 onto itself changes nothing.
  ASSERT_EQ(mocap_test::Run(bin + " retarget " + clip + " " + dir + "/w21.bvh -q", &out), 0) << out;
  ASSERT_EQ(mocap_test::Run(bin + " retarget --json " + dir + "/w21.bvh " + dir + "/w21b.bvh", &out,
                            false),
            0)
      << out;
  EXPECT_NE(out.find("\"preset\":\"mocap21\""), std::string::npos) << out;
  mocap::Skeleton s1, s2;
  mocap::Motion m1, m2;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(dir + "/w21.bvh"), &s1, &m1);
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(dir + "/w21b.bvh"), &s2, &m2);
  ASSERT_EQ(m1.num_frames, m2.num_frames);
  const auto w1 = mocap::ForwardKinematics(s1, m1);
  const auto w2 = mocap::ForwardKinematics(s2, m2);
  for (std::size_t i = 0; i < w1.positions.size(); i += 7)
    EXPECT_VEC_NEAR(w1.positions[i], w2.positions[i], 1e-5);
  // Mirror twice through files, resample.
  ASSERT_EQ(mocap_test::Run(bin + " mirror " + clip + " -o " + dir + "/m.bvh -q", &out), 0);
  ASSERT_EQ(mocap_test::Run(bin + " mirror " + dir + "/m.bvh -o " + dir + "/mm.bvh -q", &out), 0);
  mocap::Skeleton s0, s3;
  mocap::Motion m0, m3;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(clip), &s0, &m0);
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(dir + "/mm.bvh"), &s3, &m3);
  const auto w0 = mocap::ForwardKinematics(s0, m0);
  const auto w3 = mocap::ForwardKinematics(s3, m3);
  for (std::size_t i = 0; i < w0.positions.size(); i += 11)
    EXPECT_VEC_NEAR(w0.positions[i], w3.positions[i], 1e-6);
  ASSERT_EQ(mocap_test::Run(bin + " resample " + clip + " -o " + dir + "/r.bvh --fps 60 -q", &out),
            0);
  mocap::Skeleton s4;
  mocap::Motion m4;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(dir + "/r.bvh"), &s4, &m4);
  EXPECT_EQ(m4.num_frames, 2 * m0.num_frames);
  EXPECT_EQ(mocap_test::Run(bin + " roundtrip /no/such.bvh", &out), 1);
  EXPECT_EQ(mocap_test::Run(bin + " roundtrip " + clip + " --layout positions73", &out), 2);
}

}  // namespace
