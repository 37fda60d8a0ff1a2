// Motion operations: mirror, resample, cut, root to origin, floor.
#include "mocap/ops.h"

#include <gtest/gtest.h>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/features.h"
#include "mocap/fk.h"
#include "mocap/retarget.h"
#include "support/test_support.h"

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

std::string BandaiClip(const char* name) {
  const auto dir = mocap_test::BandaiDir();
  return dir.empty() ? "" : dir + "/" + name;
}

void Load(const std::string& path, mocap::Skeleton* s, mocap::Motion* m) {
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(path), s, m);
}

TEST(Ops, MirrorPartnersByName) {
  mocap::Skeleton s;
  s.Add("Hips", -1, Vector3d::Zero());
  s.Add("Shoulder_L", 0, Vector3d(1, 0, 0));
  s.Add("Shoulder_R", 0, Vector3d(-1, 0, 0));
  s.Add("LHipJoint", 0, Vector3d(1, 0, 0));
  s.Add("RHipJoint", 0, Vector3d(-1, 0, 0));
  s.Add("mixamorig2:LeftArm", 0, Vector3d(1, 0, 0));
  s.Add("mixamorig2:RightArm", 0, Vector3d(-1, 0, 0));
  s.Add("lhand", 0, Vector3d(1, 0, 0));
  s.Add("rhand", 0, Vector3d(-1, 0, 0));
  s.Add("lowerback", 0, Vector3d(0, 1, 0));
  const auto p = mocap::MirrorPartners(s);
  const std::vector<int> expected = {0, 2, 1, 4, 3, 6, 5, 8, 7, 9};
  EXPECT_EQ(p, expected);
}

TEST(Ops, MirrorTwiceIsIdentityOnARealClip) {
  const auto path = BandaiClip("dataset-2_walk_normal_001.bvh");
  MOCAP_REQUIRE_DATA(mocap_test::BandaiDir(), "Bandai-Namco clips");
  mocap::Skeleton s, s1, s2;
  mocap::Motion m, m1, m2;
  Load(path, &s, &m);
  mocap::Mirror(s, m, &s1, &m1);
  mocap::Mirror(s1, m1, &s2, &m2);
  for (int j = 0; j < s.num_joints(); ++j) EXPECT_EQ(s2.offsets[j], s.offsets[j]);
  for (std::size_t i = 0; i < m.rotations.size(); ++i) {
    EXPECT_EQ(m2.rotations[i].coeffs(), m.rotations[i].coeffs());
    EXPECT_EQ(m2.translations[i], m.translations[i]);
  }
  // Geometry: the mirrored left hand is where the right hand was, reflected across X = 0.
  const auto w = mocap::ForwardKinematics(s, m);
  const auto w1 = mocap::ForwardKinematics(s1, m1);
  const int l = s.Find("Hand_L"), r = s.Find("Hand_R");
  for (int f = 0; f < m.num_frames; f += 17) {
    const Vector3d p = w.position(f, r);
    EXPECT_VEC_NEAR(w1.position(f, l), Vector3d(-p.x(), p.y(), p.z()), 1e-9);
  }
}

TEST(Ops, ResampleThereAndBackIsClose) {
  MOCAP_REQUIRE_DATA(mocap_test::BandaiDir(), "Bandai-Namco clips");
  mocap::Skeleton s;
  mocap::Motion m;
  Load(BandaiClip("dataset-2_run_normal_001.bvh"), &s, &m);
  const auto c = mocap::Retarget(s, m);
  const auto sk = mocap::Mocap21Skeleton();
  // 30 -> 60 -> 30: the original samples come back (the file's frame time is 0.0333333, so
  // sample times are off by a millionth of a frame).
  const auto up = mocap::Resample(c, 60);
  EXPECT_EQ(up.num_frames, 2 * c.num_frames);
  const auto back = mocap::Resample(up, 30);
  ASSERT_EQ(back.num_frames, c.num_frames);
  for (std::size_t i = 0; i < c.rotations.size(); ++i)
    EXPECT_QUAT_NEAR(back.rotations[i], c.rotations[i], 1e-4);
  // 30 -> 24 -> 30 (no common samples): joints within a few centimetres on a run.
  const auto odd = mocap::Resample(mocap::Resample(c, 24), 30);
  const auto a = mocap::ForwardKinematics(sk, c);
  const auto b = mocap::ForwardKinematics(sk, odd);
  double sum = 0;
  int n = 0;
  for (int f = 0; f + 2 < odd.num_frames; ++f)
    for (int j = 0; j < sk.num_joints(); ++j, ++n)
      sum += (a.position(f, j) - b.position(f, j)).norm();
  EXPECT_LT(sum / n, 0.01);
  // Midpoints are slerps: frame 1 of the 60 fps motion is halfway between frames 0 and 1.
  EXPECT_QUAT_NEAR(up.rotation(1, 5), c.rotation(0, 5).slerp(0.5, c.rotation(1, 5)), 1e-4);
}

// A motion whose rotations are not on any grid, so any re-interpolation would show.
mocap::Motion Wobbly(int frames, double frame_time) {
  auto m = mocap::Motion::Zero(frames, 3, frame_time);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < 3; ++j) {
      m.rotation(f, j) =
          Quaterniond(Eigen::AngleAxisd(0.3 * f + 0.7 * j + 0.123, Vector3d(1, 2, 3).normalized()));
      m.translation(f, j) = Vector3d(0.1 * f + j, 86.4584, -0.5);
    }
  return m;
}

TEST(Ops, ResampleAtTheMotionsOwnRateIsTheIdentity) {
  // 30 fps written exactly, and 120 fps written rounded (0.008333 s, as Bandai-Namco writes it).
  for (const auto& [frame_time, fps] : {std::pair<double, double>(1.0 / 30, 30),
                                        {0.0333333, 30},
                                        {0.008333, 120},
                                        {0.0083333, 120}}) {
    SCOPED_TRACE(frame_time);
    const auto m = Wobbly(7, frame_time);
    EXPECT_TRUE(mocap::SameFrameRate(frame_time, fps));
    const auto r = mocap::Resample(m, fps);
    ASSERT_EQ(r.num_frames, m.num_frames);
    EXPECT_EQ(r.frame_time, frame_time);  // as it was, not 1 / fps
    for (std::size_t i = 0; i < m.rotations.size(); ++i) {
      EXPECT_EQ(r.rotations[i].coeffs(), m.rotations[i].coeffs()) << i;
      EXPECT_EQ(r.translations[i], m.translations[i]) << i;
    }
  }
  // Rates that are not the motion's own still resample.
  EXPECT_FALSE(mocap::SameFrameRate(0.0333, 30));  // 30.03 fps
  EXPECT_FALSE(mocap::SameFrameRate(0.04, 24));
  EXPECT_EQ(mocap::Resample(Wobbly(8, 1.0 / 30), 15).num_frames, 4);
}

TEST(Ops, RetimePlaysTheMotionFasterAtItsOwnFrameTime) {
  // Wobbly: joint j turns by 0.3 f + 0.7 j + 0.123 about one axis, and moves 0.1 per frame.
  const auto m = Wobbly(9, 1.0 / 30);
  const auto half = mocap::Retime(m, 0.5);
  ASSERT_EQ(half.num_frames, 4);  // floor(9 * 0.5)
  EXPECT_EQ(half.frame_time, m.frame_time);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < m.num_joints; ++j) {
      EXPECT_NEAR(half.translation(i, j).x(), 0.1 * (2 * i) + j, 1e-12);
      EXPECT_TRUE(half.rotation(i, j).isApprox(m.rotation(2 * i, j), 1e-12));
    }
  // Two thirds: frame i is the source at 1.5 i, halfway between frames for odd i; about one
  // axis, slerp turns by the mean angle.
  const auto two_thirds = mocap::Retime(m, 2.0 / 3.0);
  ASSERT_EQ(two_thirds.num_frames, 6);
  const Vector3d axis = Vector3d(1, 2, 3).normalized();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < m.num_joints; ++j) {
      const double f = 1.5 * i;
      EXPECT_NEAR(two_thirds.translation(i, j).x(), 0.1 * f + j, 1e-9);
      const Quaterniond want(Eigen::AngleAxisd(0.3 * f + 0.7 * j + 0.123, axis));
      EXPECT_NEAR(std::abs(two_thirds.rotation(i, j).dot(want)), 1.0, 1e-9) << i << " " << j;
    }
  EXPECT_EQ(mocap::Retime(m, 1.0).rotations, m.rotations);
  EXPECT_THROW(mocap::Retime(m, 0.0), mocap::UsageError);
  EXPECT_THROW(mocap::Retime(m, NAN), mocap::UsageError);
  // A document through its own layout: the same frames as the motion retimed.
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  mocap::Motion walk = mocap::Motion::Zero(12, sk.num_joints(), 1.0 / 30);
  for (int f = 0; f < 12; ++f)
    for (int j = 0; j < sk.num_joints(); ++j) {
      walk.rotation(f, j) = Quaterniond(Eigen::AngleAxisd(0.05 * f + 0.1 * j, axis));
      walk.translation(f, j) = j == 0 ? Vector3d(0.02 * f, 0.9, 0.01 * f) : sk.offsets[j];
    }
  const mocap::BvhDocument doc = mocap::FromSkeletonMotion(sk, walk);
  const mocap::BvhDocument fast = mocap::RetimeDocument(doc, 0.5);
  EXPECT_EQ(fast.num_frames, 6);
  EXPECT_NEAR(fast.frame_time, doc.frame_time, 1e-12);
  mocap::Skeleton s2;
  mocap::Motion m2;
  mocap::ToSkeletonMotion(fast, &s2, &m2);
  for (int f = 0; f < 6; ++f) {
    EXPECT_NEAR(m2.translation(f, 0).x(), 0.02 * 2 * f, 1e-6) << f;
    EXPECT_NEAR(std::abs(m2.rotation(f, 3).dot(walk.rotation(2 * f, 3))), 1.0, 1e-9) << f;
  }
}

TEST(Ops, RetimePositions70MovesAsFastAndScalesTheRootsSpeeds) {
  constexpr int F = 10, D = mocap::kFeatureDims;
  std::vector<float> clip(F * D);
  for (int f = 0; f < F; ++f)
    for (int k = 0; k < D; ++k) {
      float v = static_cast<float>(k + f);                                // joints: one a frame
      if (k == mocap::positions70::kRootVelX) v = 1.0f;                   // 1 m/s
      if (k == mocap::positions70::kRootVelZ) v = static_cast<float>(f);  // speeding up
      if (k == mocap::positions70::kTurn) v = 0.5f;                       // rad/s
      if (k >= mocap::positions70::kContactsBegin) v = f < 5 ? 1.0f : 0.0f;
      clip[f * D + k] = v;
    }
  int n = 0;
  const auto out = mocap::RetimePositions70(clip, F, 0.4, &n);
  ASSERT_EQ(n, 4);  // floor(10 * 0.4)
  ASSERT_EQ(out.size(), static_cast<std::size_t>(n) * D);
  for (int i = 0; i < n; ++i) {
    const double t = 2.5 * i;  // the source frame
    for (int k = 0; k < 63; ++k) EXPECT_NEAR(out[i * D + k], k + t, 1e-5) << i << " " << k;
    // The same path in 0.4 of the time: 2.5 times as fast.
    EXPECT_NEAR(out[i * D + mocap::positions70::kRootVelX], 2.5, 1e-5);
    EXPECT_NEAR(out[i * D + mocap::positions70::kRootVelZ], t * 2.5, 1e-5);
    EXPECT_NEAR(out[i * D + mocap::positions70::kTurn], 1.25, 1e-5);
  }
  // Contacts from the nearer frame: 2.5 -> frame 3 (in contact), 5 and 7.5 -> not.
  EXPECT_EQ(out[1 * D + mocap::positions70::kContactsBegin], 1.0f);
  EXPECT_EQ(out[2 * D + mocap::positions70::kContactsBegin], 0.0f);
  EXPECT_EQ(out[3 * D + mocap::positions70::kContactsBegin + 3], 0.0f);
  EXPECT_EQ(mocap::RetimePositions70(clip, F, 1.0, &n), clip);
  EXPECT_EQ(n, F);
  EXPECT_THROW(mocap::RetimePositions70(clip, F, -1.0, &n), mocap::UsageError);
  EXPECT_THROW(mocap::RetimePositions70(clip, F + 1, 0.5, &n), mocap::UsageError);
}

TEST(Ops, BvhValueDecimalsAndRounding) {
  mocap::BvhDocument d;
  d.num_channels = 3;
  d.num_frames = 2;
  d.values = {86.4584, -0.5, 12, 1e-05, 3.25, -7};
  EXPECT_EQ(mocap::BvhValueDecimals(d), 5);  // 1e-05
  d.values[3] = 0.1;
  EXPECT_EQ(mocap::BvhValueDecimals(d), 4);  // 86.4584
  d.values[0] = 1.0 / 3;
  EXPECT_EQ(mocap::BvhValueDecimals(d), -1);  // full precision: nothing to round to
  // Float noise of a recomputed angle goes; the written text is the input's.
  d.values = {86.45840000000001, -0.49999999999999994, 12.000000000000002, 0, 3.25, -7.0001};
  mocap::RoundBvhValues(&d, 4);
  EXPECT_EQ(d.values, (std::vector<double>{86.4584, -0.5, 12, 0, 3.25, -7.0001}));
  const std::string text = mocap::WriteBvhString([&] {
    mocap::BvhDocument w;
    w.joints.resize(1);
    w.joints[0].name = "a";
    w.joints[0].channels = {mocap::Channel::Xrotation, mocap::Channel::Yrotation,
                            mocap::Channel::Zrotation};
    w.num_channels = 3;
    w.num_frames = 2;
    w.frame_time = 0.1;
    w.values = d.values;
    return w;
  }());
  EXPECT_NE(text.find("\n86.4584 -0.5 12\n0 3.25 -7.0001\n"), std::string::npos) << text;
}

TEST(Ops, FigureHeightIsTheMedianExtentOverFrames) {
  // A root and a head 100 above it; frame 1 crouches (50), frame 3 lies down (head 1 above the
  // root, a reach of 10 along Z): per-frame Y extents 50, 100, 1, 100, 100 -> median 100.
  mocap::Skeleton s;
  s.Add("Hips", -1, Vector3d::Zero());
  s.Add("Head", 0, Vector3d(0, 100, 0));
  s.Add("Head_end", 1, Vector3d(0, 0, 0), true);
  auto m = mocap::Motion::Zero(5, 3, 1.0 / 30);
  const double heads[] = {50, 100, 1, 100, 100};
  for (int f = 0; f < 5; ++f) {
    m.translation(f, 0) = Vector3d(f, 7, 0);  // where the figure stands does not matter
    m.translation(f, 1) = Vector3d(0, heads[f], f == 2 ? 10 : 0);
    m.translation(f, 2) = Vector3d::Zero();
  }
  EXPECT_EQ(mocap::FigureHeight(s, m), 100.0);
  EXPECT_EQ(mocap::FigureHeight(mocap::ForwardKinematics(s, m)), 100.0);
  // Along another axis: Z extents 0, 0, 10, 0, 0.
  EXPECT_EQ(mocap::FigureHeight(s, m, Vector3d::UnitZ()), 0.0);
  // Extents 50, 100, 1 -> 50; an even count takes the upper of the middle two: 100, 1 -> 100.
  EXPECT_EQ(mocap::FigureHeight(s, mocap::Cut(m, 0, 3)), 50.0);
  EXPECT_EQ(mocap::FigureHeight(s, mocap::Cut(m, 1, 2)), 100.0);
  EXPECT_EQ(mocap::FigureHeight(s, mocap::Motion::Zero(0, 3, 1.0)), 0.0);
}

// `mocap info` and the retarget report give one height for a clip (issue 16: 133.2 against
// 162.8 on a Bandai-Namco clip). Enabled once Retarget reports FigureHeight(source world
// pose, detected up axis) as RetargetReport::source_height (retarget.cpp).
TEST(Ops, RetargetReportsTheFigureHeight) {
  MOCAP_REQUIRE_DATA(mocap_test::BandaiDir(), "Bandai-Namco clips");
  mocap::Skeleton s;
  mocap::Motion m;
  Load(BandaiClip("dataset-2_walk_normal_001.bvh"), &s, &m);
  mocap::RetargetReport r;
  mocap::Retarget(s, m, {}, &r);
  EXPECT_DOUBLE_EQ(r.source_height, mocap::FigureHeight(s, m));
}

TEST(Ops, CutRootToOriginAndFloorByHand) {
  const auto s = mocap::Mocap21Skeleton();
  auto m = mocap::Motion::Zero(10, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < 10; ++f) {
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
    m.translation(f, 0) = Vector3d(3 + f, 1.0, -2);  // 5 cm above the rest height
    m.rotation(f, 0) = Quaterniond(Eigen::AngleAxisd(mocap::kPi / 2, Vector3d::UnitY()));
  }
  const auto cut = mocap::Cut(m, 2, 5);
  ASSERT_EQ(cut.num_frames, 5);
  EXPECT_EQ(cut.translation(0, 0), m.translation(2, 0));
  EXPECT_THROW(mocap::Cut(m, 8, 5), mocap::UsageError);
  const auto o = mocap::RootToOrigin(s, m, 0);
  EXPECT_VEC_NEAR(o.translation(0, 0), Vector3d(0, 1.0, 0), 1e-12);
  EXPECT_QUAT_NEAR(o.rotation(0, 0), Quaterniond::Identity(), 1e-12);
  // Facing +X moved along +X: after turning to +Z, frame 1 is 1 m ahead along +Z.
  EXPECT_VEC_NEAR(o.translation(1, 0), Vector3d(0, 1.0, 1), 1e-12);
  // Lowest joints are the toes, 3 cm above the sole in the rest pose: 8 cm here.
  EXPECT_NEAR(mocap::FloorHeight(s, m), 0.08, 1e-12);
}

}  // namespace
