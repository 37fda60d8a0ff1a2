// Synthetic samples: deterministic per seed, labelled by name, canonical bones, feet on the floor.
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/fk.h"
#include "mocap/synth.h"
#include "mocap/windows.h"
#include "support/test_support.h"

namespace {

namespace J = mocap::mocap21;

bool SameMotion(const mocap::Motion& a, const mocap::Motion& b) {
  if (a.num_frames != b.num_frames || a.num_joints != b.num_joints) return false;
  for (std::size_t i = 0; i < a.rotations.size(); ++i)
    if (a.rotations[i].coeffs() != b.rotations[i].coeffs() ||
        a.translations[i] != b.translations[i])
      return false;
  return true;
}

mocap::SynthOptions Small() {
  mocap::SynthOptions o;
  o.takes = 2;
  o.frames = 60;
  return o;
}

TEST(Synth, DeterministicPerSeedAndTakesDiffer) {
  const auto a = mocap::Synthesize(Small());
  const auto b = mocap::Synthesize(Small());
  ASSERT_EQ(a.size(), 4u * 4u * 2u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_TRUE(SameMotion(a[i].motion, b[i].motion)) << a[i].name;
  }
  mocap::SynthOptions other = Small();
  other.seed = 2;
  const auto c = mocap::Synthesize(other);
  EXPECT_FALSE(SameMotion(a[0].motion, c[0].motion));
  EXPECT_FALSE(SameMotion(a[0].motion, a[1].motion));  // take 1 vs take 2
}

TEST(Synth, DefaultSetIsLabelledAndAboutTwoMinutes) {
  mocap::SynthOptions o;
  const auto clips = mocap::Synthesize(o);
  EXPECT_EQ(clips.size(), 80u);  // 4 contents x 4 styles x 5 takes
  double seconds = 0;
  for (const auto& c : clips) {
    seconds += c.motion.duration();
    const mocap::ClipLabels l = mocap::ParseLabels("samples/generated/" + c.name);
    EXPECT_EQ(l.source, "synth");
    EXPECT_EQ(l.content, c.content);
    EXPECT_EQ(l.style, c.style);
    EXPECT_EQ(std::stoi(l.take), c.take);
  }
  EXPECT_NEAR(seconds, 160.0, 1.0);
  EXPECT_EQ(clips[0].name, "synth_walk_proud_001.bvh");
}

TEST(Synth, BonesAreMocap21AndFeetReachTheFloor) {
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  const auto rest = mocap::RestPositions(sk);
  const double ankle_h = rest[J::LeftFoot].y(), toe_h = rest[J::LeftToes].y();
  for (const auto& c : mocap::Synthesize(Small())) {
    const mocap::WorldPose w = mocap::ForwardKinematics(sk, c.motion);
    double lowest = 1e9;
    for (int f = 0; f < w.num_frames; ++f) {
      for (int j = 1; j < sk.num_joints(); ++j) {
        const double len = (w.position(f, j) - w.position(f, sk.parents[j])).norm();
        ASSERT_NEAR(len, sk.offsets[j].norm(), 1e-9) << c.name << " joint " << j;
      }
      // The lowest sole point of either foot is on the floor in every frame.
      double sole = 1e9;
      for (int a : {J::LeftFoot, J::RightFoot})
        sole = std::min({sole, w.position(f, a).y() - ankle_h, w.position(f, a + 1).y() - toe_h});
      ASSERT_NEAR(sole, 0.0, 1e-9) << c.name << " frame " << f;
      for (int j = 0; j < sk.num_joints(); ++j) lowest = std::min(lowest, w.position(f, j).y());
    }
    EXPECT_NEAR(lowest, toe_h, 0.02) << c.name;  // toes touch down, nothing sinks
  }
}

TEST(Synth, GaitsTravelAndThePlantedFootStays) {
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  mocap::SynthOptions o;
  o.frames = 90;
  for (const std::string content : {"walk", "run", "turn", "wave"}) {
    for (const std::string style : {"proud", "sad", "tired", "angry"}) {
      const mocap::SynthClip c = mocap::SynthesizeClip(content, style, 1, o);
      const mocap::WorldPose w = mocap::ForwardKinematics(sk, c.motion);
      const Eigen::Vector3d d = w.position(89, 0) - w.position(0, 0);
      const double travel = std::hypot(d.x(), d.z());
      // Regression: the root once jerked back 15 cm when the support foot changed at a fast
      // tempo (a few mm of sway remain).
      if (content == "walk" || content == "run") {
        for (int f = 1; f < w.num_frames; ++f)
          ASSERT_GT(w.position(f, 0).z() - w.position(f - 1, 0).z(), -0.02)
              << c.name << " frame " << f;
      }
      if (content == "wave")
        EXPECT_LT(travel, 0.05) << c.name;
      else
        EXPECT_GT(travel, 0.8) << c.name;
      // Foot sliding: a foot joint that is on the floor (within 5 mm of its rest height) in two
      // consecutive frames moves little horizontally.
      double slide = 0;
      int n = 0;
      for (int f = 1; f < w.num_frames; ++f)
        for (int j : {J::LeftFoot, J::LeftToes, J::RightFoot, J::RightToes}) {
          const double h = sk.offsets[j].y() < -0.1 ? 0.08 : 0.03;
          if (w.position(f, j).y() - h < 0.005 && w.position(f - 1, j).y() - h < 0.005) {
            const Eigen::Vector3d m = w.position(f, j) - w.position(f - 1, j);
            slide += std::hypot(m.x(), m.z());
            ++n;
          }
        }
      ASSERT_GT(n, 0) << c.name;
      EXPECT_LT(slide / n, 0.01) << c.name << ": " << slide / n * 100 << " cm per frame";
    }
  }
}

TEST(Synth, StylesDifferInPostureAndTempo) {
  // Head position and forward speed tell the styles apart in a walk: proud walks upright (head
  // above the hips) and fast, sad and tired stoop (head well ahead of the hips) and walk
  // slowly, angry walks fastest.
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  mocap::SynthOptions o;
  std::map<std::string, std::pair<double, double>> v;  // style -> (mean head height, speed)
  for (const std::string style : {"proud", "sad", "tired", "angry"}) {
    const mocap::SynthClip c = mocap::SynthesizeClip("walk", style, 1, o);
    const mocap::WorldPose w = mocap::ForwardKinematics(sk, c.motion);
    double head = 0;  // mean distance of the head ahead of the hips (the walk goes along +Z)
    for (int f = 0; f < w.num_frames; ++f)
      head += (w.position(f, J::Head).z() - w.position(f, J::Hips).z()) / w.num_frames;
    const double speed =
        (w.position(w.num_frames - 1, 0) - w.position(0, 0)).norm() / c.motion.duration();
    v[style] = {head, speed};
  }
  EXPECT_GT(v["sad"].first, v["proud"].first + 0.2);
  EXPECT_GT(v["tired"].first, v["proud"].first + 0.2);
  EXPECT_LT(v["proud"].first, 0.0);
  EXPECT_GT(v["proud"].second, 1.5 * v["sad"].second);
  EXPECT_GT(v["angry"].second, v["proud"].second);
  EXPECT_GT(v["proud"].second, 1.5 * v["tired"].second);
}

TEST(Synth, WritesBvhThatReadsBack) {
  const std::string dir = mocap_test::TempDir("synth-bvh");
  const mocap::SynthClip c = mocap::SynthesizeClip("run", "angry", 3, Small());
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  mocap::WriteBvhFile(mocap::FromSkeletonMotion(sk, c.motion), dir + "/" + c.name);
  mocap::Skeleton sk2;
  mocap::Motion m2;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(dir + "/" + c.name), &sk2, &m2);
  ASSERT_EQ(m2.num_frames, c.motion.num_frames);
  const auto a = mocap::ForwardKinematics(sk, c.motion);
  const auto b = mocap::ForwardKinematics(sk2, m2);
  for (int f = 0; f < m2.num_frames; ++f)
    for (int j = 0; j < sk.num_joints(); ++j) {
      const int k = sk2.Find(sk.names[j]);
      ASSERT_GE(k, 0);
      EXPECT_VEC_NEAR(a.position(f, j), b.position(f, k), 1e-6);
    }
}

TEST(Synth, RejectsBadOptions) {
  mocap::SynthOptions o;
  o.takes = 0;
  EXPECT_THROW(mocap::Synthesize(o), mocap::UsageError);
  o = {};
  o.styles = {"happy"};
  EXPECT_THROW(mocap::Synthesize(o), mocap::UsageError);
  EXPECT_THROW(mocap::SynthesizeClip("swim", "sad", 1), mocap::UsageError);
}

}  // namespace
