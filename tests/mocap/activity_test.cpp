// The kinematic activity reading (mocap/activity.h): hand-built motions whose speed, turn and
// hand paths are known by construction, and real Bandai-Namco clips read against their labels.
#include "mocap/activity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "support/test_support.h"

namespace {

using namespace mocap::mocap21;
constexpr double kPi = 3.14159265358979323846;

// The mocap21 rest pose for n frames at 30 fps, every joint at its rest offset.
mocap::Motion Rest(const mocap::Skeleton& s, int n) {
  auto m = mocap::Motion::Zero(n, s.num_joints(), 1.0 / 30.0);
  for (int f = 0; f < n; ++f)
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
  // Arms down (the T-pose holds them out at shoulder height, which is "up" by 20 cm).
  for (int f = 0; f < n; ++f) {
    m.rotation(f, LeftUpperArm) = Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitZ());
    m.rotation(f, RightUpperArm) = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ());
  }
  return m;
}

TEST(Activity, HandBuiltGaitsAndTurns) {
  const auto s = mocap::Mocap21Skeleton();
  const int n = 90;
  auto still = Rest(s, n);
  EXPECT_EQ(mocap::ReadActivity(s, still).Label(), "still");

  for (double speed : {1.0, 2.5}) {
    auto m = Rest(s, n);
    for (int f = 0; f < n; ++f) m.translation(f, Hips).z() += speed * f / 30.0;
    const auto r = mocap::ReadActivity(s, m);
    EXPECT_NEAR(r.speed, speed, 1e-9);
    EXPECT_NEAR(r.turn_deg, 0.0, 1e-9);
    EXPECT_EQ(r.Label(), speed > 2 ? "run" : "walk");
  }
  // A slower run with a flight phase: the whole body 10 cm up on a fifth of the frames.
  auto hop = Rest(s, n);
  for (int f = 0; f < n; ++f) {
    hop.translation(f, Hips).z() += 1.5 * f / 30.0;
    if (f % 10 < 2) hop.translation(f, Hips).y() += 0.10;
  }
  const auto h = mocap::ReadActivity(s, hop);
  EXPECT_NEAR(h.flight, 0.2, 1e-9);
  EXPECT_EQ(h.Label(), "run");
  // Walking on a quarter circle to the left: the body turns +90 degrees about +Y (its facing,
  // +Z, goes towards its left, +X).
  auto m = Rest(s, n);
  const double radius = 2.0;
  for (int f = 0; f < n; ++f) {
    const double a = kPi / 2 * f / (n - 1);
    m.rotation(f, Hips) = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY());
    m.translation(f, Hips) += Eigen::Vector3d(radius * (1 - std::cos(a)), 0, radius * std::sin(a));
  }
  auto r = mocap::ReadActivity(s, m);
  EXPECT_NEAR(r.turn_deg, 90.0, 1e-6);
  EXPECT_NEAR(r.speed, radius * kPi / 2 / ((n - 1) / 30.0), 0.01);
  EXPECT_EQ(r.Label(), "walk-turn-left");
  for (int f = 0; f < n; ++f) {
    m.rotation(f, Hips) = m.rotation(f, Hips).inverse();
    m.translation(f, Hips).x() = 2 * s.offsets[Hips].x() - m.translation(f, Hips).x();
  }
  r = mocap::ReadActivity(s, m);
  EXPECT_NEAR(r.turn_deg, -90.0, 1e-6);
  EXPECT_EQ(r.Label(), "walk-turn-right");
}

TEST(Activity, HandBuiltRaiseAndWave) {
  const auto s = mocap::Mocap21Skeleton();
  const int n = 120;
  // The right arm straight up (rest: along -X; a quarter turn about -Z points it up), held.
  auto raise = Rest(s, n);
  for (int f = 0; f < n; ++f)
    raise.rotation(f, RightUpperArm) = Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitZ());
  auto r = mocap::ReadActivity(s, raise);
  EXPECT_TRUE(r.hand_up[1]);
  EXPECT_FALSE(r.hand_up[0]);
  EXPECT_NEAR(r.hand_top[1], -(s.offsets[RightLowerArm] + s.offsets[RightHand]).x(), 1e-9)
      << "a straight arm up puts the hand an arm's length above the shoulder joint";
  EXPECT_EQ(r.swings[1], 0);
  EXPECT_EQ(r.Label(), "raise-right");
  // The same with the forearm swinging 30 degrees either way in the frontal plane, 2 Hz: the
  // hand moves sideways by forearm * sin(30) = half a forearm each way, 4 s = 8 cycles,
  // 2 reversals a cycle, less the first half swing.
  auto wave = raise;
  for (int f = 0; f < n; ++f)
    wave.rotation(f, RightLowerArm) =
        Eigen::AngleAxisd(kPi / 6 * std::sin(2 * kPi * 2.0 * f / 30.0), Eigen::Vector3d::UnitZ());
  r = mocap::ReadActivity(s, wave);
  EXPECT_GE(r.swings[1], 14);
  EXPECT_LE(r.swings[1], 16);
  EXPECT_EQ(r.Label(), "wave-right");
  // Both arms up (the left mirrored), no swing.
  auto both = raise;
  for (int f = 0; f < n; ++f)
    both.rotation(f, LeftUpperArm) = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(mocap::ReadActivity(s, both).Label(), "raise-both");
}

TEST(Activity, RefusesOtherSkeletons) {
  mocap::Skeleton s;
  s.Add("root", -1, Eigen::Vector3d::Zero());
  const auto m = mocap::Motion::Zero(3, 1, 1.0 / 30.0);
  EXPECT_THROW(mocap::ReadActivity(s, m), mocap::Error);
  const auto c = mocap::Mocap21Skeleton();
  EXPECT_THROW(mocap::ReadActivity(c, mocap::Motion::Zero(0, c.num_joints(), 1.0 / 30.0)),
               mocap::Error);
}

// Bandai labels in the reading's words.
std::string Expected(const std::string& content) {
  static const std::map<std::string, std::string> m = {{"walk", "walk"},
                                                       {"run", "run"},
                                                       {"walk-turn-left", "walk-turn-left"},
                                                       {"walk-turn-right", "walk-turn-right"},
                                                       {"raise-up-both-hands", "raise-both"},
                                                       {"raise-up-left-hand", "raise-left"},
                                                       {"raise-up-right-hand", "raise-right"},
                                                       {"wave-both-hands", "wave-both"},
                                                       {"wave-left-hand", "wave-left"},
                                                       {"wave-right-hand", "wave-right"}};
  const auto it = m.find(content);
  return it == m.end() ? "" : it->second;
}

TEST(Activity, ReadsTheActivityOfRealClipsAsLabelled) {
  // Every 12th Bandai clip (about 240, every activity and style; MOCAP_ACTIVITY_EVERY=1 reads
  // all 2,902). The reading knows nothing of the labels; it must agree with them on 95% of the
  // clips and on 85% of every activity.
  const auto files = mocap_test::BandaiFiles();
  MOCAP_REQUIRE_DATA(files.empty() ? std::string() : files[0], "Bandai-Namco clips");
  int every = 12;
  if (const char* e = std::getenv("MOCAP_ACTIVITY_EVERY")) every = std::max(1, std::atoi(e));
  std::map<std::string, std::map<std::string, int>> confusion;  // label -> reading -> clips
  int agree = 0, total = 0;
  for (std::size_t i = 0; i < files.size(); i += static_cast<std::size_t>(every)) {
    const std::string name = files[i].substr(files[i].find_last_of('/') + 1);
    // dataset-2_<content>_<style>_<take>.bvh
    const auto a = name.find('_'), b = name.find('_', a + 1);
    const std::string want = Expected(name.substr(a + 1, b - a - 1));
    ASSERT_FALSE(want.empty()) << name;
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(files[i]), &s, &m);
    const auto canon = mocap::ToCanonical(s, m, mocap::PipelineOptions{});
    const std::string got = mocap::ReadActivity(mocap::Mocap21Skeleton(), canon).Label();
    confusion[want][got]++;
    agree += got == want;
    ++total;
  }
  std::string table;
  for (const auto& [want, row] : confusion) {
    int n = 0, ok = 0;
    table += want + ":";
    for (const auto& [got, k] : row) {
      n += k;
      ok += got == want ? k : 0;
      table += " " + got + " " + std::to_string(k);
    }
    table += "\n";
    EXPECT_GE(ok, 0.85 * n) << want;
  }
  EXPECT_GE(agree, 0.95 * total) << table;
  std::cout << agree << " of " << total << " clips read as labelled\n" << table;
}

}  // namespace
