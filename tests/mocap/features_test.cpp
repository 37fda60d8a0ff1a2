// Feature layouts against hand-computed frames, and the round trips of spec section 2.
#include "mocap/features.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/fk.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "mocap/rotation.h"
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

TEST(Features, CustomLayoutHasNoSkeleton) {
  EXPECT_EQ(mocap::ParseLayout("custom"), mocap::Layout::Custom);
  EXPECT_EQ(mocap::LayoutName(mocap::Layout::Custom), "custom");
  EXPECT_FALSE(mocap::HasSkeleton(mocap::Layout::Custom));
  EXPECT_TRUE(mocap::HasSkeleton(mocap::Layout::Euler70));
  EXPECT_EQ(mocap::RootExtraDims(mocap::Layout::Custom), 0);
  EXPECT_THROW(mocap::LayoutTarget(mocap::Layout::Custom), mocap::UsageError);
  mocap::FeatureOptions o;
  o.layout = mocap::Layout::Custom;
  EXPECT_THROW(mocap::ExtractFeatureClip(mocap::Mocap21Skeleton(), Walker(5, 1.0), o),
               mocap::UsageError);
  EXPECT_THROW(mocap::DecodeFeatures(mocap::FeatureMatrix::Zero(5, 70), 30, o), mocap::UsageError);
}

// The file WriteFeatureClip writes holds the motion it returns, and that motion is the
// hand-built walker the features were made from.
TEST(Features, WriteFeatureClipWritesWhatItDecodes) {
  const auto s = mocap::Mocap21Skeleton();
  const auto walker = Walker(30, 1.0);
  const auto clip = mocap::ExtractFeatureClip(s, walker);
  const auto dir = mocap_test::TempDir("features-write");
  mocap::FeatureOptions o;
  o.pin_feet = false;
  const auto motion = mocap::WriteFeatureClip(clip, o, dir + "/walk.bvh");
  mocap::Skeleton rs;
  mocap::Motion rm;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(dir + "/walk.bvh"), &rs, &rm);
  ASSERT_EQ(rm.num_frames, 30);
  const auto truth = mocap::ForwardKinematics(s, walker);
  const auto decoded = mocap::ForwardKinematics(s, motion);
  const auto written = mocap::ForwardKinematics(rs, rm);
  for (int f = 0; f < 30; ++f)
    for (int j = 0; j < s.num_joints(); ++j) {
      EXPECT_LE((written.position(f, j) - decoded.position(f, j)).norm(), 1e-4) << f << " " << j;
      EXPECT_LE((decoded.position(f, j) - truth.position(f, j)).norm(), 1e-3) << f << " " << j;
    }
  mocap::WriteFeatureClip(clip, o, dir + "/walk.GLB");
  const std::string glb = mocap::ReadFileToString(dir + "/walk.GLB");
  ASSERT_GE(glb.size(), 4u);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  EXPECT_NE(glb.find("\"name\":\"walk\""), std::string::npos) << "animation named after the file";
  EXPECT_THROW(mocap::WriteFeatureClip(clip, o, dir + "/walk.fbx"), mocap::UsageError);
  EXPECT_FALSE(std::filesystem::exists(dir + "/walk.fbx"));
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

TEST(Features, DecodeTakesTheHipsUnderTheRootFrame) {
  // A model's output holds noise in the Hips' x and z (constant 0 in data, std 1 in the
  // statistics). Decoding must read them as the 0 they are by definition: the written body
  // stays the captured one, instead of a pelvis and legs bent towards the noise.
  MOCAP_REQUIRE_DATA(mocap_test::BandaiDir(), "Bandai-Namco clips");
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(
      mocap::ReadBvhFile(mocap_test::BandaiDir() + "/dataset-2_walk_normal_001.bvh"), &s, &m);
  const mocap::PipelineOptions po;
  const auto input = mocap::ToCanonical(s, m, po);
  const auto sk = mocap::Mocap21Skeleton();
  auto clip = mocap::ExtractFeatureClip(sk, input);
  mocap::FeatureOptions fo;
  fo.pin_feet = false;
  const auto truth = mocap::ForwardKinematics(sk, input);
  for (int f = 0; f < clip.frames.rows(); ++f) {
    clip.frames(f, 0) = 0.12f * static_cast<float>(std::sin(0.3 * f));
    clip.frames(f, 2) = 0.15f;
  }
  const auto noisy = mocap::ForwardKinematics(sk, mocap::DecodeFeatureClip(clip, fo));
  double worst = 0;
  for (int f = 0; f < input.num_frames; ++f)
    for (int j = 0; j < sk.num_joints(); ++j)
      worst = std::max(worst, (truth.position(f, j) - noisy.position(f, j)).norm());
  EXPECT_LT(worst, 0.02) << "metres from the captured clip";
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

// RootFromStance: a foot planted in the world while the body walks and turns; the root velocity
// columns are wrong, and rebuilding them from the planted foot gives back the true ones.
TEST(FeaturesCli, DecodeToStandardOutputKeepsItsJsonReportOnStandardError) {
  const auto bin = mocap_test::MocapBinary();
  if (!std::filesystem::exists(bin)) GTEST_SKIP() << bin << " not built";
  const auto dir = mocap_test::TempDir("decode_stdout");
  const Eigen::MatrixXf x = mocap::ExtractFeatures(mocap::Mocap21Skeleton(), Walker(30, 1.0));
  const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = x;
  mocap::WriteNpy(dir + "/f.npy", mocap::NpyType::Float32, {30, 70}, rows.data());
  std::string out;
  ASSERT_EQ(mocap_test::Run(bin + " decode " + dir + "/f.npy -o - --json 2>" + dir + "/err.json",
                            &out, false),
            0)
      << out;
  EXPECT_EQ(out.rfind("HIERARCHY", 0), 0u) << out.substr(0, 200);
  const auto report = nlohmann::json::parse(mocap::ReadFileToString(dir + "/err.json"));
  EXPECT_EQ(report.at("frames"), 30);
  EXPECT_EQ(report.at("out"), "-");
}

TEST(RootFromStance, APlantedFootGivesBackTheRootVelocity) {
  using namespace mocap;
  const int n = 40;
  const double fps = 30;
  std::vector<float> x(static_cast<std::size_t>(n) * 70, 0.0f);
  // World: root moves at 1.2 m/s along its heading, which turns at 0.5 rad/s; the left toes
  // stay at world (0.1, 0, 0.3); nothing else is in contact.
  double h = 0.2, rx = 0, rz = 0;
  std::vector<double> vx(n), vz(n);
  for (int f = 0; f < n; ++f) {
    float* row = x.data() + static_cast<std::size_t>(f) * 70;
    const double c = std::cos(h), s = std::sin(h);
    const double px = 0.1 - rx, pz = 0.3 - rz;  // foot minus root, world
    const int j = 3 * mocap21::LeftToes;
    row[j] = static_cast<float>(c * px - s * pz);  // R(-h)
    row[j + 2] = static_cast<float>(s * px + c * pz);
    row[positions70::kTurn] = 0.5f;
    row[positions70::kContactsBegin + 1] = 1.0f;  // LeftToes
    // The true root velocity in the root frame: forward at 1.2 m/s.
    vx[f] = 0;
    vz[f] = 1.2;
    row[positions70::kRootVelX] = 0.7f;  // wrong on purpose
    row[positions70::kRootVelZ] = -0.3f;
    rx += std::sin(h) * 1.2 / fps;
    rz += std::cos(h) * 1.2 / fps;
    h += 0.5 / fps;
  }
  RootFromStance(x.data(), n, fps);
  for (int f = 0; f + 1 < n; ++f) {
    const float* row = x.data() + static_cast<std::size_t>(f) * 70;
    EXPECT_NEAR(row[positions70::kRootVelX], vx[f], 1e-4) << f;
    EXPECT_NEAR(row[positions70::kRootVelZ], vz[f], 1e-4) << f;
  }
  // Without contacts nothing changes.
  std::vector<float> y(static_cast<std::size_t>(n) * 70, 0.25f);
  for (int f = 0; f < n; ++f)
    for (int k = 0; k < 4; ++k) y[static_cast<std::size_t>(f) * 70 + 66 + k] = 0.0f;
  auto z = y;
  RootFromStance(z.data(), n, fps);
  EXPECT_EQ(y, z);
}

// FootSkating on hand-made motion: the whole body gliding at 1.5 m/s skates on every contact
// pair, standing still on none, and bobbing 10 cm every other frame has no contact pair at all.
TEST(FootSkating, CountsSlidingContactsOnly) {
  using namespace mocap;
  const Skeleton sk = TargetSkeleton(RetargetTarget::Mocap21);
  auto make = [&](double speed, double bob) {
    Motion m = Motion::Zero(30, sk.num_joints(), 1.0 / 30);
    for (int f = 0; f < m.num_frames; ++f)
      m.translation(f, 0) += Eigen::Vector3d(speed * f / 30.0, (f % 2) * bob, 0);
    return m;
  };
  const auto glide = FootSkating(sk, make(1.5, 0));
  EXPECT_EQ(glide.contact_pairs, 4 * 29);
  EXPECT_EQ(glide.skating_pairs, 4 * 29);
  EXPECT_DOUBLE_EQ(glide.share(), 1.0);
  const auto still = FootSkating(sk, make(0, 0));
  EXPECT_EQ(still.contact_pairs, 4 * 29);
  EXPECT_EQ(still.skating_pairs, 0);
  // 0.6 m/s is under the 0.75 m/s threshold: contact, not skating.
  EXPECT_EQ(FootSkating(sk, make(0.6, 0)).skating_pairs, 0);
  const auto bob = FootSkating(sk, make(1.5, 0.1));
  EXPECT_EQ(bob.contact_pairs, 0);
  EXPECT_DOUBLE_EQ(bob.share(), 0.0);
}

// A model's legs come out shorter or longer than the skeleton's. Here a real walk's features with
// the body above the knees 3 cm lower over the same feet. Decoded with the skeleton's bone
// lengths along the features' directions, the feet sink about 3 cm into the floor, and every
// reader of the written file finds the floor from the feet: it sees the whole body 3 cm higher
// than the features say. With the legs bent to reach the features' feet (reach_feet), the file
// reads back at the features' height.
TEST(Features, DecodedFeetStandWhereTheFeaturesPutThemSoAReaderSeesNoLift) {
  MOCAP_REQUIRE_DATA(mocap_test::BandaiDir(), "Bandai-Namco clips");
  const auto doc = mocap::ReadBvhFile(mocap_test::BandaiDir() + "/dataset-2_walk_normal_001.bvh");
  mocap::PipelineOptions po;
  po.fps = 30;
  auto clip = mocap::DocumentToFeatures(doc, po);
  for (int f = 0; f < clip.num_frames(); ++f)
    for (int j = 0; j < 21; ++j)
      if (j <= 13 || j == 17) clip.frames(f, 3 * j + 1) -= 0.03f;  // above the knees
  mocap::FeatureOptions fo;
  fo.pin_feet = false;  // pinning moves the feet on purpose; the question is the fit's
  // The Hips' height read back from the written BVH, less the features', mean over frames.
  auto lift = [&](bool reach) {
    fo.reach_feet = reach;
    const auto back = mocap::DocumentToFeatures(mocap::FeatureClipToBvh(clip, fo), po);
    const int n = std::min(back.num_frames(), clip.num_frames());
    double sum = 0;
    for (int f = 0; f < n; ++f) sum += back.frames(f, 1) - clip.frames(f, 1);
    return sum / n;
  };
  EXPECT_LT(std::abs(lift(true)), 0.005);
  EXPECT_GT(lift(false), 0.02);
}

// Joint positions do not fix how a forearm, a hand or the head turns about its own bone. Decoded
// with the clip's own canonical motion as the twist reference (what `mocap transfer` does with
// its content clip), a clip's features give that motion's rotations back; with the IK's own
// twist a raised arm comes back turned about itself. Feet unpinned: pinning moves the legs.
TEST(Features, DecodingWithATwistReferenceGivesItsBonesTwistBack) {
  MOCAP_REQUIRE_DATA(mocap_test::BandaiDir(), "Bandai-Namco clips");
  const auto doc = mocap::ReadBvhFile(mocap_test::BandaiDir() +
                                      "/dataset-2_raise-up-left-hand_masculine_043.bvh");
  mocap::PipelineOptions po;
  po.fps = 30;
  // The features and the canonical motion they were taken from, as `mocap transfer` reads them.
  mocap::Motion canonical;
  const auto clip = mocap::DocumentToFeatures(doc, po, nullptr, &canonical);
  ASSERT_EQ(canonical.num_frames, clip.num_frames());
  mocap::FeatureOptions fo;
  fo.pin_feet = false;
  // The worst joint's mean angle to the canonical motion's own local rotation, degrees.
  auto gap = [&](const mocap::Motion& d) {
    double worst = 0;
    for (int j = 0; j < canonical.num_joints; ++j) {
      double sum = 0;
      for (int f = 0; f < canonical.num_frames; ++f)
        sum += mocap::RadToDeg(d.rotation(f, j).angularDistance(canonical.rotation(f, j)));
      worst = std::max(worst, sum / canonical.num_frames);
    }
    return worst;
  };
  const mocap::Motion own = mocap::FeaturesToMotion(clip, fo);
  fo.twist_reference = &canonical;
  const mocap::Motion kept = mocap::FeaturesToMotion(clip, fo);
  EXPECT_GT(gap(own), 10.0);
  EXPECT_LT(gap(kept), 0.5);
  // The positions are the features' either way: the twist moves no joint.
  const auto a = mocap::ForwardKinematics(mocap::Mocap21Skeleton(), own);
  const auto b = mocap::ForwardKinematics(mocap::Mocap21Skeleton(), kept);
  double moved = 0;
  for (std::size_t i = 0; i < a.positions.size(); ++i)
    moved = std::max(moved, (a.positions[i] - b.positions[i]).norm());
  EXPECT_LT(moved, 1e-4);
  // A reference of another length is refused.
  const mocap::Motion shorter = mocap::Motion::Zero(3, canonical.num_joints, canonical.frame_time);
  fo.twist_reference = &shorter;
  EXPECT_THROW(mocap::FeaturesToMotion(clip, fo), mocap::Error);
}
