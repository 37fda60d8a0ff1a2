// Retargeting each corpus skeleton family onto mocap21 (and mvn23).
#include "mocap/retarget.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/fk.h"
#include "mocap/ops.h"
#include "support/test_support.h"

namespace {

using Eigen::Vector3d;

struct Family {
  const char* file;    // under the corpus, or "bandai:" + clip
  const char* preset;  // expected detection
  // Source joints of two bones whose directions must agree (parent, child) per pair.
  const char* upper_leg;
  const char* lower_leg;
  const char* upper_arm;
  const char* lower_arm;
};

const Family kFamilies[] = {
    {"bandai:dataset-2_walk_normal_001.bvh", "bandai-namco", "UpperLeg_L", "LowerLeg_L",
     "UpperArm_R", "LowerArm_R"},
    {"assimp/01_01.bvh", "cmu", "LeftUpLeg", "LeftLeg", "RightArm", "RightForeArm"},
    {"deep_motion_editing/data__xia_test__angry_13_000.bvh", "xia", "LeftUpLeg", "LeftLeg",
     "RightArm", "RightForeArm"},
    {"bvh_python_20tab/test_freebvh.bvh", "mixamo", "mixamorig:LeftUpLeg", "mixamorig:LeftLeg",
     "mixamorig:RightArm", "mixamorig:RightForeArm"},
    {"zzzark_semi_mst/content__walk.bvh", "zzzark", "LeftUpLeg", "LeftLeg", "RightArm",
     "RightForeArm"},
    {"ammr/BVH_Xsens__S02_Trial01.bvh", "xsens-mvn", "LeftHip", "LeftKnee", "RightShoulder",
     "RightElbow"},
    {"bvh11/131_01.bvh", "cmu-3dsmax", "LeftHip", "LeftKnee", "RightShoulder", "RightElbow"},
};

std::string PathOf(const Family& fam) {
  const std::string f = fam.file;
  if (f.rfind("bandai:", 0) == 0) {
    const auto d = mocap_test::BandaiDir();
    return d.empty() ? "" : d + "/" + f.substr(7);
  }
  const auto d = mocap_test::CorpusDir();
  return d.empty() ? "" : d + "/" + f;
}

double AngleDeg(const Vector3d& a, const Vector3d& b) {
  return mocap::RadToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

TEST(Retarget, EachCorpusFamilyOntoMocap21) {
  MOCAP_REQUIRE_DATA(mocap_test::CorpusDir(), "BVH corpus");
  const auto canon = mocap::Mocap21Skeleton();
  for (const auto& fam : kFamilies) {
    SCOPED_TRACE(fam.file);
    const auto path = PathOf(fam);
    if (path.empty()) continue;
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(path), &s, &m);
    if (m.num_frames > 300) m = mocap::Cut(m, 0, 300);
    mocap::RetargetReport r;
    const auto out = mocap::Retarget(s, m, {}, &r);
    EXPECT_EQ(r.preset, fam.preset);
    ASSERT_EQ(out.num_frames, m.num_frames);
    ASSERT_EQ(out.num_joints, mocap::mocap21::kCount);
    const auto ws = mocap::ForwardKinematics(s, m);
    const auto wt = mocap::ForwardKinematics(canon, out);
    using namespace mocap::mocap21;
    const int ul = s.Find(fam.upper_leg), ll = s.Find(fam.lower_leg), ua = s.Find(fam.upper_arm),
              la = s.Find(fam.lower_arm);
    ASSERT_TRUE(ul >= 0 && ll >= 0 && ua >= 0 && la >= 0);
    double worst = 0;
    for (int f = 0; f < out.num_frames; ++f) {
      // Joint directions agree (every source here is Y up).
      worst = std::max(worst, AngleDeg(wt.position(f, LeftLowerLeg) - wt.position(f, LeftUpperLeg),
                                       ws.position(f, ll) - ws.position(f, ul)));
      worst =
          std::max(worst, AngleDeg(wt.position(f, RightLowerArm) - wt.position(f, RightUpperArm),
                                   ws.position(f, la) - ws.position(f, ua)));
      // Bone lengths are canonical.
      for (int j = 1; j < kCount; ++j)
        ASSERT_NEAR((wt.position(f, j) - wt.position(f, canon.parents[j])).norm(),
                    canon.offsets[j].norm(), 1e-9);
    }
    EXPECT_LT(worst, 0.01);
    EXPECT_LT(r.mean_deg, 6.0);
    // Feet on the floor: the lowest toe over most frames sits at its rest height (3 cm).
    std::vector<double> low;
    for (int f = 0; f < out.num_frames; ++f)
      low.push_back(std::min(wt.position(f, LeftToes).y(), wt.position(f, RightToes).y()));
    std::sort(low.begin(), low.end());
    EXPECT_NEAR(low[low.size() / 10], 0.03, 0.03);
    // Standing height: the head 1.2 to 1.7 m up in the median frame.
    std::vector<double> head;
    for (int f = 0; f < out.num_frames; ++f) head.push_back(wt.position(f, Head).y());
    std::sort(head.begin(), head.end());
    EXPECT_GT(head[head.size() / 2], 1.2);
    EXPECT_LT(head[head.size() / 2], 1.7);
  }
}

TEST(Retarget, UnitsAndRestPoseOfAScaledTPose) {
  // mocap21 itself in centimetres, every frame the rest pose: comes back as the rest pose.
  auto s = mocap::Mocap21Skeleton();
  for (auto& o : s.offsets) o *= 100;
  auto m = mocap::Motion::Zero(5, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < 5; ++f)
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
  mocap::RetargetReport r;
  const auto out = mocap::Retarget(s, m, {}, &r);
  EXPECT_EQ(r.preset, "mocap21");
  EXPECT_EQ(r.source_units, "cm");
  EXPECT_EQ(r.alignment, "rest");
  EXPECT_NEAR(r.root_scale, 0.01, 1e-12);
  for (int f = 0; f < 5; ++f) {
    EXPECT_VEC_NEAR(out.translation(f, 0), Vector3d(0, 0.95, 0), 1e-9);
    for (int j = 0; j < s.num_joints(); ++j)
      EXPECT_QUAT_NEAR(out.rotation(f, j), Eigen::Quaterniond::Identity(), 1e-9);
  }
}

TEST(Retarget, UserMapAndErrors) {
  auto s = mocap::Mocap21Skeleton();
  for (auto& n : s.names) n = "x_" + n;
  auto m = mocap::Motion::Zero(2, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < 2; ++f)
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
  try {
    mocap::Retarget(s, m);
    ADD_FAILURE() << "no error for unknown names";
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("unmapped"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("LeftToes"), std::string::npos);
  }
  std::string json = "{\"target\": \"mocap21\", \"joints\": {";
  for (int j = 0; j < s.num_joints(); ++j)
    json += std::string(j ? "," : "") + "\"" + std::string(mocap::mocap21::kNames[j]) + "\": \"" +
            s.names[j] + "\"";
  json += "}}";
  mocap::RetargetOptions o;
  o.map = mocap::ParseJointMap(json);
  const auto out = mocap::Retarget(s, m, o);
  EXPECT_VEC_NEAR(out.translation(1, 0), Vector3d(0, 0.95, 0), 1e-9);
  EXPECT_THROW(mocap::ParseJointMap("{\"joints\": {\"Pelvis\": \"x\"}}"), mocap::ParseError);
  EXPECT_THROW(mocap::ParseJointMap("{\"joints\": "), mocap::ParseError);
  // Mixamo under another namespace.
  auto mix = mocap::Mocap21Skeleton();
  const char* names[] = {
      "Hips",      "Spine",       "Spine2",      "Neck",          "Head",        "LeftShoulder",
      "LeftArm",   "LeftForeArm", "LeftHand",    "RightShoulder", "RightArm",    "RightForeArm",
      "RightHand", "LeftUpLeg",   "LeftLeg",     "LeftFoot",      "LeftToeBase", "RightUpLeg",
      "RightLeg",  "RightFoot",   "RightToeBase"};
  for (int j = 0; j < mix.num_joints(); ++j) mix.names[j] = std::string("mixamorig7:") + names[j];
  const auto map = mocap::DetectJointMap(mix);
  EXPECT_EQ(map.preset, "mixamo");
  EXPECT_EQ(map.source[0], "mixamorig7:Hips");
}

TEST(Retarget, BandaiOntoMvn23SharesTheSpine) {
  const auto d = mocap_test::BandaiDir();
  MOCAP_REQUIRE_DATA(d, "Bandai-Namco clips");
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(d + "/dataset-2_walk_normal_001.bvh"), &s, &m);
  mocap::RetargetOptions o;
  o.target = mocap::RetargetTarget::Mvn23;
  mocap::RetargetReport r;
  const auto out = mocap::Retarget(s, m, o, &r);
  const auto t = mocap::Mvn23Skeleton();
  const auto w = mocap::ForwardKinematics(t, out);
  const auto ws = mocap::ForwardKinematics(s, m);
  for (int f = 0; f < out.num_frames; f += 10) {
    // Chest -> Chest2 -> Chest3 -> Chest4 lie on the source's Spine -> Chest segment.
    const Vector3d a = w.position(f, 1), b = w.position(f, 4);
    for (int k : {2, 3}) EXPECT_LT(AngleDeg(w.position(f, k) - a, b - a), 0.01);
    EXPECT_LT(AngleDeg(b - a, ws.position(f, s.Find("Chest")) - ws.position(f, s.Find("Spine"))),
              0.01);
    // Each in-between joint takes a share of the twist: local rotations equal.
    EXPECT_QUAT_NEAR(out.rotation(f, 2), out.rotation(f, 3), 0.02);
  }
}

}  // namespace

namespace {

TEST(Retarget, ZUpSourceComesOutStanding) {
  // mocap21 posed lying in a Z-up world (the whole body turned +90 degrees about X).
  const auto s = mocap::Mocap21Skeleton();
  auto m = mocap::Motion::Zero(3, s.num_joints(), 1.0 / 30);
  for (int f = 0; f < 3; ++f) {
    for (int j = 0; j < s.num_joints(); ++j) m.translation(f, j) = s.offsets[j];
    m.translation(f, 0) = Vector3d(0.1 * f, 0, 0.95);
    m.rotation(f, 0) = Eigen::Quaterniond(Eigen::AngleAxisd(mocap::kPi / 2, Vector3d::UnitX()));
  }
  mocap::RetargetReport r;
  const auto out = mocap::Retarget(s, m, {}, &r);
  EXPECT_EQ(r.source_up, "+Z");
  const auto w = mocap::ForwardKinematics(s, out);
  using namespace mocap::mocap21;
  for (int f = 0; f < 3; ++f) {
    EXPECT_NEAR(w.position(f, Hips).y(), 0.95, 1e-9);
    EXPECT_NEAR(w.position(f, Head).y(), 1.50, 1e-9);
    EXPECT_NEAR(w.position(f, LeftToes).y(), 0.03, 1e-9);
    EXPECT_NEAR(w.position(f, Hips).x(), 0.1 * f, 1e-9);
  }
  EXPECT_LT(r.worst_deg, 1e-6);
}

}  // namespace
