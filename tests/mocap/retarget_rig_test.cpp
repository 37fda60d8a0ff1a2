// Retargeting onto any skeleton (CanonicalToRig, `mocap retarget --to`): hand-made rigs whose
// answer is the canonical motion's own forward kinematics, every corpus clip onto its own
// skeleton, and real rigs across families.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <tuple>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/features.h"
#include "mocap/fk.h"
#include "mocap/npy.h"
#include "mocap/ops.h"
#include "mocap/retarget.h"
#include "mocap/rotation.h"
#include "mocap/synth.h"
#include "support/test_support.h"

#include <nlohmann/json.hpp>

namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

// World positions of every frame of a document.
mocap::WorldPose Pose(const mocap::BvhDocument& doc) {
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(doc, &s, &m);
  return mocap::ForwardKinematics(s, m);
}

// A synthetic walk on mocap21 (Retarget's output convention: metres, Y up, floor at 0).
mocap::Motion CanonicalWalk() {
  mocap::SynthOptions o;
  o.frames = 45;
  return mocap::SynthesizeClip("walk", "proud", 1, o).motion;
}

// The mocap21 skeleton as a BVH rig in other units, another up axis and other channel orders:
// every offset is `units` times the canonical one turned by `turn`, the rotation order XYZ, and
// one frame: the rest pose.
mocap::BvhDocument CanonicalRig(double units, const Quaterniond& turn) {
  mocap::Skeleton s = mocap::Mocap21Skeleton();
  for (auto& o : s.offsets) o = units * (turn * o);
  mocap::Motion rest = mocap::Motion::Zero(1, s.num_joints(), 1.0 / 30);
  for (int j = 0; j < s.num_joints(); ++j) rest.translation(0, j) = s.offsets[j];
  mocap::BvhChannelLayout layout;
  layout.rotation_order = mocap::EulerOrder::Parse("XYZ");
  return mocap::FromSkeletonMotion(s, rest, layout);
}

TEST(RigRetarget, OntoTheCanonicalSkeletonItselfTheMotionIsUnchanged) {
  const mocap::Motion walk = CanonicalWalk();
  mocap::RigReport report;
  const mocap::BvhDocument out =
      mocap::CanonicalToRig(walk, CanonicalRig(1.0, Quaterniond::Identity()), {}, &report);
  EXPECT_EQ(report.rig_up, "+Y");
  EXPECT_NEAR(report.root_scale, 1.0, 1e-12);
  EXPECT_EQ(report.root_carrier, "Hips");
  EXPECT_TRUE(report.kept.empty());
  const auto got = Pose(out);
  const auto want = mocap::ForwardKinematics(mocap::Mocap21Skeleton(), walk);
  ASSERT_EQ(got.num_frames, walk.num_frames);
  double worst = 0;
  for (std::size_t i = 0; i < want.positions.size(); ++i)
    worst = std::max(worst, (got.positions[i] - want.positions[i]).norm());
  EXPECT_LT(worst, 1e-6) << "metres";
}

TEST(RigRetarget, CentimetresZUpAndXyzChannelsAreTheRigsOwn) {
  // The same figure in centimetres standing along +Z: the motion comes out 100 times larger and
  // turned onto +Z; only the height of the whole figure may differ (the rig's floor), by the
  // same amount in every joint and frame.
  const Quaterniond to_z = Quaterniond::FromTwoVectors(Vector3d::UnitY(), Vector3d::UnitZ());
  const mocap::Motion walk = CanonicalWalk();
  const mocap::BvhDocument rig = CanonicalRig(100.0, to_z);
  mocap::RigReport report;
  const mocap::BvhDocument out = mocap::CanonicalToRig(walk, rig, {}, &report);
  EXPECT_EQ(report.rig_up, "+Z");
  EXPECT_NEAR(report.root_scale, 100.0, 1e-9);
  for (std::size_t j = 0; j < out.joints.size(); ++j) {
    EXPECT_EQ(out.joints[j].name, rig.joints[j].name);
    EXPECT_EQ(out.joints[j].channels, rig.joints[j].channels);
    EXPECT_EQ(out.joints[j].offset, rig.joints[j].offset);
  }
  const auto got = Pose(out);
  const auto want = mocap::ForwardKinematics(mocap::Mocap21Skeleton(), walk);
  const double lift = got.positions[0].z() - 100.0 * (to_z * want.positions[0]).z();
  double worst = 0;
  for (std::size_t i = 0; i < want.positions.size(); ++i) {
    const Vector3d expected = 100.0 * (to_z * want.positions[i]) + lift * Vector3d::UnitZ();
    worst = std::max(worst, (got.positions[i] - expected).norm());
  }
  EXPECT_LT(worst, 1e-4) << "centimetres";
  EXPECT_LT(std::abs(lift), 1.0) << "the rig's rest pose stands on the floor";
}

TEST(RigRetarget, EveryCorpusClipOntoItsOwnSkeletonComesBack) {
  const auto files = mocap_test::CorpusFiles();
  MOCAP_REQUIRE_DATA(files, "the BVH corpus");
  int checked = 0;
  for (const auto& f : files) {
    const mocap::BvhDocument doc = mocap::ReadBvhFile(f);
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(doc, &s, &m);
    if (m.num_frames == 0) continue;
    mocap::Motion canonical;
    try {
      canonical = mocap::Retarget(s, m);
    } catch (const mocap::Error&) {
      continue;  // not a human skeleton (fairmotion's sinusoid): refused by Retarget's tests
    }
    mocap::RigOptions o;
    o.keep = &m;
    const auto got = Pose(mocap::CanonicalToRig(canonical, doc, o));
    const auto want = mocap::ForwardKinematics(s, m);
    const double height = mocap::FigureHeight(s, m);
    double worst = 0;
    for (std::size_t i = 0; i < want.positions.size(); ++i)
      worst = std::max(worst, (got.positions[i] - want.positions[i]).norm());
    EXPECT_LT(worst, 1e-4 * height) << f;
    ++checked;
  }
  EXPECT_GE(checked, 40);
}

// The angle, degrees, between the source's and the result's world direction of the bone from
// joint a to joint b: the worst over the frames, and (mean, may be null) the mean.
double WorstBoneAngle(const mocap::WorldPose& src, const mocap::Skeleton& ss, const char* sa,
                      const char* sb, const mocap::WorldPose& dst, const mocap::Skeleton& ds,
                      const char* da, const char* db, int frames, double* mean = nullptr) {
  const int ia = ss.Find(sa), ib = ss.Find(sb), ja = ds.Find(da), jb = ds.Find(db);
  EXPECT_TRUE(ia >= 0 && ib >= 0 && ja >= 0 && jb >= 0) << sa << sb << da << db;
  if (ia < 0 || ib < 0 || ja < 0 || jb < 0) return 180;
  double worst = 0, sum = 0;
  for (int f = 0; f < frames; ++f) {
    const Vector3d u = src.position(f, ib) - src.position(f, ia);
    const Vector3d v = dst.position(f, jb) - dst.position(f, ja);
    const double a =
        mocap::RadToDeg(std::acos(std::clamp(u.normalized().dot(v.normalized()), -1.0, 1.0)));
    worst = std::max(worst, a);
    sum += a;
  }
  if (mean) *mean = frames > 0 ? sum / frames : 0.0;
  return worst;
}

TEST(RigRetarget, BandaiOntoCmuAndBackFollowsTheBonesAndComesBack) {
  const auto bandai = mocap_test::BandaiDir();
  const auto corpus = mocap_test::CorpusDir();
  MOCAP_REQUIRE_DATA(bandai, "Bandai-Namco clips");
  MOCAP_REQUIRE_DATA(corpus, "the BVH corpus");
  const auto bdoc = mocap::ReadBvhFile(bandai + "/dataset-2_walk_active_001.bvh");
  const auto cdoc = mocap::ReadBvhFile(corpus + "/assimp/01_01.bvh");
  mocap::Skeleton bs, cs;
  mocap::Motion bm, cm;
  mocap::ToSkeletonMotion(bdoc, &bs, &bm);
  mocap::ToSkeletonMotion(cdoc, &cs, &cm);

  // The mapping itself, without the feet levelled (PlantedFeetKeepTheSourcesClearance... levels
  // them): the way back must undo it exactly.
  mocap::RigReport r;
  mocap::RigOptions exact;
  exact.level_feet = false;
  const auto on_cmu = mocap::CanonicalToRig(mocap::Retarget(bs, bm), cdoc, exact, &r);
  EXPECT_EQ(r.preset, "cmu");
  EXPECT_EQ(r.contact_frames, 0);
  EXPECT_EQ(on_cmu.frame_time, bdoc.frame_time);
  EXPECT_EQ(on_cmu.joints.size(), cdoc.joints.size());
  // CMU's joints that mocap21 has none for keep the rest pose: the hip joints, the lower back,
  // the second neck, the fingers and thumbs.
  for (const char* j : {"LHipJoint", "LowerBack", "Neck1", "LeftFingerBase", "LThumb"})
    EXPECT_NE(std::find(r.kept.begin(), r.kept.end(), j), r.kept.end()) << j;
  mocap::Skeleton os;
  mocap::Motion om;
  mocap::ToSkeletonMotion(on_cmu, &os, &om);
  const auto src = mocap::ForwardKinematics(bs, bm);
  const auto got = mocap::ForwardKinematics(os, om);
  // Limb bones point where the source's do, every frame.
  struct Bone {
    const char *sa, *sb, *da, *db;
  };
  const Bone bones[] = {{"UpperLeg_L", "LowerLeg_L", "LeftUpLeg", "LeftLeg"},
                        {"LowerLeg_R", "Foot_R", "RightLeg", "RightFoot"},
                        {"UpperArm_L", "LowerArm_L", "LeftArm", "LeftForeArm"},
                        {"LowerArm_R", "Hand_R", "RightForeArm", "RightHand"}};
  // Levelled, the body moves up or down and a planted leg may bend or straighten to put its foot
  // down (CMU 01_01's legs differ in length): the arms point as before, the legs within the
  // issue's bars, 2 degrees on average and 5 at worst (the leveller caps a leg's turn at 4).
  mocap::Skeleton ls;
  mocap::Motion lm;
  mocap::ToSkeletonMotion(mocap::CanonicalToRig(mocap::Retarget(bs, bm), cdoc), &ls, &lm);
  const auto levelled = mocap::ForwardKinematics(ls, lm);
  double legs_worst = 0;
  for (const auto& b : bones) {
    EXPECT_LT(WorstBoneAngle(src, bs, b.sa, b.sb, got, os, b.da, b.db, bm.num_frames), 0.01)
        << b.sa << " -> " << b.sb;
    double mean = 0;
    const double worst =
        WorstBoneAngle(src, bs, b.sa, b.sb, levelled, ls, b.da, b.db, bm.num_frames, &mean);
    const bool leg = std::string(b.sa).find("Leg") != std::string::npos;
    EXPECT_LT(worst, leg ? 4.0 + 1e-6 : 0.01) << b.sa << " -> " << b.sb << ", levelled";
    EXPECT_LT(mean, leg ? 2.0 : 0.01) << b.sa << " -> " << b.sb << ", levelled";
    if (leg) legs_worst = std::max(legs_worst, worst);
    std::cout << b.sa << " -> " << b.sb << ", levelled: " << mean << " degrees off on average, "
              << worst << " at worst\n";
  }
  // And some leg did bend: the leveller's IK is what this checks.
  EXPECT_GT(legs_worst, 0.05);
  // The CMU figure walks as far as the Bandai one, in its own units, by leg length.
  const int bh = bs.Find("Hips"), ch = os.Find("Hips");
  const int last = bm.num_frames - 1;
  const double walked_b = (src.position(last, bh) - src.position(0, bh)).norm();
  const double walked_c = (got.position(last, ch) - got.position(0, ch)).norm();
  mocap::RetargetReport to_canonical;
  mocap::Retarget(bs, bm, {}, &to_canonical);
  EXPECT_NEAR(walked_c / walked_b, r.root_scale * to_canonical.root_scale, 1e-9);

  // Back onto the Bandai skeleton: the clip again, to a hundred-thousandth of its height.
  mocap::RigOptions back;
  back.keep = &bm;
  const auto again = Pose(mocap::CanonicalToRig(mocap::Retarget(os, om), bdoc, back));
  const double height = mocap::FigureHeight(bs, bm);
  double worst = 0;
  for (std::size_t i = 0; i < src.positions.size(); ++i)
    worst = std::max(worst, (again.positions[i] - src.positions[i]).norm());
  EXPECT_LT(worst, 1e-5 * height);
}

// A figure's floor: the 5th percentile over frames of its lowest foot joint (the four given).
double FeetFloor(const mocap::WorldPose& p, const int feet[4]) {
  std::vector<double> lowest;
  for (int f = 0; f < p.num_frames; ++f) {
    double y = p.position(f, feet[0]).y();
    for (int k = 1; k < 4; ++k) y = std::min(y, p.position(f, feet[k]).y());
    lowest.push_back(y);
  }
  std::sort(lowest.begin(), lowest.end());
  return lowest[static_cast<std::size_t>(0.05 * static_cast<double>(lowest.size() - 1))];
}

// Each foot's clearance, per frame: the lower of its ankle and toe above `floor`, in metres
// (`per_metre` figure units to the metre).
struct Clearance {
  std::vector<double> left, right;
};
Clearance SoleClearance(const mocap::WorldPose& p, const int feet[4], double floor,
                        double per_metre) {
  Clearance c;
  for (int f = 0; f < p.num_frames; ++f) {
    c.left.push_back((std::min(p.position(f, feet[0]).y(), p.position(f, feet[1]).y()) - floor) /
                     per_metre);
    c.right.push_back((std::min(p.position(f, feet[2]).y(), p.position(f, feet[3]).y()) - floor) /
                      per_metre);
  }
  return c;
}

TEST(RigRetarget, PlantedFeetKeepTheSourcesClearanceOnOtherRigs) {
  // Issue 15: feet on contact frames stay on the ground. The truth is the source itself: on each
  // frame where the source's ankle or toe is planted (below 13 or 7 cm and slower than 0.35 m/s,
  // the feature pipeline's thresholds), the rig's lower foot joint stands as high above the rig
  // clip's own floor, in metres by leg length, as the source's does above its floor.
  const auto bandai = mocap_test::BandaiDir();
  const auto corpus = mocap_test::CorpusDir();
  MOCAP_REQUIRE_DATA(bandai, "Bandai-Namco clips");
  MOCAP_REQUIRE_DATA(corpus, "the BVH corpus");
  const auto bdoc = mocap::ReadBvhFile(bandai + "/dataset-2_walk_active_001.bvh");
  mocap::Skeleton bs;
  mocap::Motion bm;
  mocap::ToSkeletonMotion(bdoc, &bs, &bm);
  const mocap::Motion canonical = mocap::Retarget(bs, bm);
  const auto cw = mocap::ForwardKinematics(mocap::Mocap21Skeleton(), canonical);
  const int cfeet[4] = {mocap::mocap21::LeftFoot, mocap::mocap21::LeftToes,
                        mocap::mocap21::RightFoot, mocap::mocap21::RightToes};
  const Clearance src = SoleClearance(cw, cfeet, FeetFloor(cw, cfeet), 1.0);
  std::vector<char> planted_l(cw.num_frames), planted_r(cw.num_frames);
  for (int f = 0; f < cw.num_frames; ++f) {
    const int f0 = std::max(0, f - 1), f1 = std::min(cw.num_frames - 1, f + 1);
    const auto planted = [&](int j, double h) {
      const double v =
          (cw.position(f1, j) - cw.position(f0, j)).norm() / ((f1 - f0) * canonical.frame_time);
      return cw.position(f, j).y() < h && v < 0.35;
    };
    planted_l[f] =
        planted(mocap::mocap21::LeftFoot, 0.13) || planted(mocap::mocap21::LeftToes, 0.07);
    planted_r[f] =
        planted(mocap::mocap21::RightFoot, 0.13) || planted(mocap::mocap21::RightToes, 0.07);
  }
  struct Rig {
    const char* file;
    const char* feet[4];
  };
  const Rig rigs[] = {
      {"/assimp/01_01.bvh", {"LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"}},
      {"/bvh_python_20tab/test_freebvh.bvh",
       {"mixamorig:LeftFoot", "mixamorig:LeftToeBase", "mixamorig:RightFoot",
        "mixamorig:RightToeBase"}}};
  for (const auto& rig : rigs) {
    SCOPED_TRACE(rig.file);
    const auto rdoc = mocap::ReadBvhFile(corpus + rig.file);
    // The floor is the rig's own clip's: its frames place the root (CanonicalToRig).
    const auto own = Pose(rdoc);
    double mean_as_mapped = 0, worst_as_mapped = 0;
    for (const bool level : {false, true}) {
      mocap::RigOptions o;
      o.level_feet = level;
      mocap::RigReport r;
      const auto on = mocap::CanonicalToRig(canonical, rdoc, o, &r);
      ASSERT_EQ(r.rig_up, "+Y");
      mocap::Skeleton os;
      mocap::Motion om;
      mocap::ToSkeletonMotion(on, &os, &om);
      int feet[4];
      for (int k = 0; k < 4; ++k) ASSERT_GE(feet[k] = os.Find(rig.feet[k]), 0) << rig.feet[k];
      const Clearance got =
          SoleClearance(mocap::ForwardKinematics(os, om), feet, FeetFloor(own, feet), r.root_scale);
      double sum = 0, worst = 0;
      int n = 0;
      for (int f = 0; f < cw.num_frames; ++f)
        for (const auto& [planted, a, b] : {std::tuple{planted_l[f], got.left[f], src.left[f]},
                                            std::tuple{planted_r[f], got.right[f], src.right[f]}})
          if (planted) {
            sum += std::abs(a - b);
            worst = std::max(worst, std::abs(a - b));
            ++n;
          }
      ASSERT_GT(n, 50);
      std::cout << rig.file << (level ? ", levelled" : ", as mapped") << ": " << n
                << " planted foot frames, clearance off the source's by " << 100 * sum / n
                << " cm on average, " << 100 * worst << " cm at worst\n";
      if (!level) {
        mean_as_mapped = sum / n;
        worst_as_mapped = worst;
        EXPECT_EQ(r.contact_frames, 0);
        continue;
      }
      // Levelled, the planted feet are nearer the source's clearance on average, and within
      // issue 15's 1 cm on every planted frame. CMU's two legs differ in length, so one shift of
      // the body leaves them up to 1.9 cm off either side of each change of stance; each leg's
      // own IK takes that out (before 2026-12-24, evening: 1.77 cm at worst).
      EXPECT_LT(sum / n, 0.005);
      EXPECT_LT(sum / n, 0.5 * mean_as_mapped);
      EXPECT_LT(worst, 0.01);
      // The report counts the same frames and says how far they were off.
      EXPECT_EQ(r.contact_frames, n);
      EXPECT_NEAR(r.feet_off_before, worst_as_mapped, 1e-6);
      EXPECT_NEAR(r.feet_off_after, worst, 1e-6);
      EXPECT_NEAR(r.feet_mean_before, mean_as_mapped, 1e-6);
      EXPECT_NEAR(r.feet_mean_after, sum / n, 1e-6);
    }
  }
}

TEST(RigRetarget, ARigWithoutTranslationChannelsAboveTheHipsIsRefused) {
  mocap::BvhDocument rig = CanonicalRig(1.0, Quaterniond::Identity());
  // Drop the root's position channels.
  auto& root = rig.joints[0];
  root.channels.erase(root.channels.begin(), root.channels.begin() + 3);
  for (std::size_t j = 1; j < rig.joints.size(); ++j) rig.joints[j].first_channel -= 3;
  rig.num_channels -= 3;
  rig.values.assign(static_cast<std::size_t>(rig.num_frames) * rig.num_channels, 0.0);
  try {
    mocap::CanonicalToRig(CanonicalWalk(), rig);
    FAIL() << "no throw";
  } catch (const mocap::SkeletonError& e) {
    EXPECT_EQ(e.joint(), 0);
    EXPECT_NE(std::string(e.what()).find("no translation channels"), std::string::npos);
  }
}

TEST(RigRetarget, CliWritesOnTheRigAndRefusesARigNoMapFits) {
  const auto bandai = mocap_test::BandaiDir();
  const auto corpus = mocap_test::CorpusDir();
  MOCAP_REQUIRE_DATA(bandai, "Bandai-Namco clips");
  MOCAP_REQUIRE_DATA(corpus, "the BVH corpus");
  namespace fs = std::filesystem;
  const std::string dir = mocap_test::TempDir("retarget-to");
  const std::string m = mocap_test::MocapBinary();
  const std::string in = bandai + "/dataset-2_walk_active_001.bvh";
  const std::string rig = corpus + "/bvh_python_20tab/test_freebvh.bvh";  // Mixamo
  std::string out;
  ASSERT_EQ(
      mocap_test::Run(m + " retarget " + in + " " + dir + "/on_mixamo.bvh --to " + rig + " --json",
                      &out, false),
      0)
      << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("rig").at("preset"), "mixamo");
  EXPECT_EQ(j.at("rig").at("own_skeleton"), false);
  // The feet levelled on another rig, as CanonicalToRig reports them (202 planted foot frames of
  // this walk: PlantedFeetKeepTheSourcesClearanceOnOtherRigs).
  const auto& feet = j.at("rig").at("feet_levelled");
  EXPECT_EQ(feet.at("contact_frames"), 202);
  EXPECT_LT(feet.at("mean_after_m").get<double>(), feet.at("mean_before_m").get<double>());
  const auto written = mocap::ReadBvhFile(dir + "/on_mixamo.bvh");
  const auto mixamo = mocap::ReadBvhFile(rig);
  ASSERT_EQ(written.joints.size(), mixamo.joints.size());
  for (std::size_t k = 0; k < written.joints.size(); ++k) {
    EXPECT_EQ(written.joints[k].name, mixamo.joints[k].name);
    EXPECT_EQ(written.joints[k].channels, mixamo.joints[k].channels);
  }
  EXPECT_EQ(written.num_frames, mocap::ReadBvhFile(in).num_frames);

  // Onto its own skeleton: the clip's values again, to the rig file's six decimals, but for whole
  // turns: where the source's angle wraps from -176.6 to 180.0 degrees, ours goes on to -180.0.
  ASSERT_EQ(mocap_test::Run(m + " retarget " + in + " " + dir + "/own.bvh --to " + in + " -q"), 0);
  const auto source = mocap::ReadBvhFile(in), own = mocap::ReadBvhFile(dir + "/own.bvh");
  ASSERT_EQ(own.values.size(), source.values.size());
  double worst = 0;
  int turned = 0;
  for (std::size_t k = 0; k < own.values.size(); ++k) {
    const double d = own.values[k] - source.values[k];
    const double turns = std::round(d / 360);
    turned += turns != 0;
    worst = std::max(worst, std::abs(d - 360 * turns));
  }
  EXPECT_LE(worst, 1.5e-6);
  EXPECT_LT(turned, static_cast<int>(own.values.size() / 100));

  // A rig that is not a body: located in the rig's file, nothing written.
  EXPECT_EQ(mocap_test::Run(m + " retarget " + in + " " + dir + "/bad.bvh --to " + corpus +
                                "/fairmotion/sinusoidal.bvh",
                            &out),
            1);
  EXPECT_NE(out.find("sinusoidal.bvh:2:6: no joint map fits this skeleton"), std::string::npos)
      << out;
  EXPECT_FALSE(fs::exists(dir + "/bad.bvh"));
  EXPECT_EQ(mocap_test::Run(m + " retarget " + in + " " + dir + "/bad.bvh --to-map x.json", &out),
            2);
  EXPECT_NE(out.find("--to-map needs --to"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/bad.bvh"));
}

// `mocap decode --rig`: features decoded onto another BVH's skeleton. The limb bones of the CMU
// figure point where the mocap21 decode's do, every frame; .glb goes out in the rig's units.
TEST(RigRetarget, DecodeWritesOnTheRigItIsGiven) {
  const auto bandai = mocap_test::BandaiDir();
  const auto corpus = mocap_test::CorpusDir();
  MOCAP_REQUIRE_DATA(bandai, "Bandai-Namco clips");
  MOCAP_REQUIRE_DATA(corpus, "the BVH corpus");
  const std::string dir = mocap_test::TempDir("decode-rig");
  const std::string m = mocap_test::MocapBinary();
  mocap::PipelineOptions po;
  po.fps = 30;
  const auto clip = mocap::BvhToFeatures(bandai + "/dataset-2_walk_active_001.bvh", po);
  const std::vector<float> rows(clip.frames.data(), clip.frames.data() + clip.frames.size());
  mocap::WriteNpy(dir + "/walk.npy", mocap::NpyType::Float32,
                  {static_cast<std::int64_t>(clip.frames.rows()), 70}, rows.data());
  const std::string rig = corpus + "/assimp/01_01.bvh";
  const std::string base =
      m + " decode " + dir + "/walk.npy --layout positions70 --fps 30 --no-pin";
  std::string out;
  ASSERT_EQ(mocap_test::Run(base + " -o " + dir + "/canonical.bvh -q"), 0);
  ASSERT_EQ(mocap_test::Run(base + " -o " + dir + "/cmu.bvh --rig " + rig + " --json", &out, false),
            0)
      << out;
  EXPECT_EQ(nlohmann::json::parse(out).at("rig"), rig);
  mocap::Skeleton cs, us;
  mocap::Motion cm, um;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(dir + "/canonical.bvh"), &cs, &cm);
  const auto written = mocap::ReadBvhFile(dir + "/cmu.bvh");
  mocap::ToSkeletonMotion(written, &us, &um);
  EXPECT_EQ(written.joints.size(), mocap::ReadBvhFile(rig).joints.size());
  ASSERT_EQ(um.num_frames, cm.num_frames);
  const auto cp = mocap::ForwardKinematics(cs, cm), up = mocap::ForwardKinematics(us, um);
  // The arm points where the decode's does; a leg may bend by up to 4 degrees to put its foot
  // down (CMU 01_01's legs differ in length: the leveller's leg IK, CanonicalToRig).
  double mean = 0;
  EXPECT_LT(WorstBoneAngle(cp, cs, "LeftUpperLeg", "LeftLowerLeg", up, us, "LeftUpLeg", "LeftLeg",
                           cm.num_frames, &mean),
            4.0 + 1e-6);
  EXPECT_LT(mean, 2.0);
  EXPECT_LT(WorstBoneAngle(cp, cs, "RightLowerArm", "RightHand", up, us, "RightForeArm",
                           "RightHand", cm.num_frames),
            0.01);
  ASSERT_EQ(mocap_test::Run(base + " -o " + dir + "/cmu.glb --rig " + rig + " -q"), 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/cmu.glb"));
}

}  // namespace

namespace {

// A clip's own positions70 features, decoded and written on its own skeleton with the clip as
// the content (what `mocap transfer` writes at strength 0): every joint's local rotation against
// the clip's own, the mean and the worst over frames, in degrees, for the joint whose mean is
// worst.
struct RotationGap {
  std::string joint;
  double mean_deg = 0, worst_deg = 0;
};
// twist: as `mocap transfer` and Run.transfer decode a result, with the content clip's canonical
// motion as the twist reference; false: the IK's own twist.
RotationGap OwnFeaturesOntoOwnRig(const std::string& path, const std::string& out_dir,
                                  bool twist = true) {
  const auto doc = mocap::ReadBvhFile(path);
  mocap::PipelineOptions po;
  po.fps = 30;
  mocap::Motion canonical;
  const auto clip = mocap::DocumentToFeatures(doc, po, nullptr, &canonical);
  mocap::FeatureOptions fo;
  fo.pin_feet = false;  // pinning moves the legs on purpose; the question is the writer's
  if (twist) fo.twist_reference = &canonical;
  const std::string out = out_dir + "/" + std::filesystem::path(path).stem().string() + ".bvh";
  mocap::WriteFeatureClipOnRig(clip, fo, out, doc, &doc);
  mocap::Skeleton s, ws;
  mocap::Motion m, wm;
  mocap::ToSkeletonMotion(doc, &s, &m);
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(out), &ws, &wm);
  EXPECT_EQ(wm.num_frames, m.num_frames);
  RotationGap g;
  for (int j = 0; j < s.num_joints(); ++j) {
    if (s.is_end_site[j]) continue;
    double sum = 0, worst = 0;
    for (int f = 0; f < std::min(m.num_frames, wm.num_frames); ++f) {
      const double a = mocap::RadToDeg(m.rotation(f, j).angularDistance(wm.rotation(f, j)));
      sum += a;
      worst = std::max(worst, a);
    }
    const double mean = sum / std::max(1, m.num_frames);
    if (mean > g.mean_deg) g = {s.names[j], mean, worst};
  }
  return g;
}

}  // namespace

// Positions say nothing of how a forearm or a hand turns about its own bone, so a decoded
// result's IK picks a twist of its own. Written on the content's rig with the content kept, each
// bone takes the content clip's twist: the clip's own features come back as the clip, joint by
// joint (before, a raised arm came back turned 26 degrees about itself on average).
TEST(RigRetarget, OwnFeaturesOnTheOwnRigGiveTheClipsRotationsBack) {
  const auto bandai = mocap_test::BandaiDir();
  MOCAP_REQUIRE_DATA(bandai, "Bandai-Namco clips");
  const std::string dir = mocap_test::TempDir("own-twist");
  for (const char* name :
       {"dataset-2_raise-up-left-hand_masculine_043.bvh",
        "dataset-2_wave-both-hands_elderly_010.bvh", "dataset-2_walk_normal_001.bvh"}) {
    const auto g = OwnFeaturesOntoOwnRig(bandai + "/" + name, dir);
    // float32 features: the positions, so the bones, agree to about 1e-7 of the figure.
    EXPECT_LT(g.mean_deg, 0.01) << name << ": " << g.joint;
    EXPECT_LT(g.worst_deg, 0.1) << name << ": " << g.joint;
  }
  // The IK's own twist, for the raise: the arm points where it should but turns about itself.
  const auto before =
      OwnFeaturesOntoOwnRig(bandai + "/dataset-2_raise-up-left-hand_masculine_043.bvh", dir, false);
  EXPECT_GT(before.mean_deg, 10.0) << before.joint;
}
