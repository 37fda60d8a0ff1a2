// BVH writing: exact round trips, the precision option, atomic files, and writing a Motion
// with chosen channel orders (continuous Euler angles).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>

#include "mocap/bvh.h"
#include "mocap/fk.h"
#include "support/test_support.h"

namespace {

using Eigen::Vector3d;

const char* kFile =
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 1 2 3\n  CHANNELS 6 Xposition Yposition Zposition "
    "Zrotation Xrotation Yrotation\n  JOINT Left Leg\n  {\n    OFFSET 0.1 -10 0\n"
    "    CHANNELS 3 Yrotation Xrotation Zrotation\n    End Site\n    {\n      OFFSET 0 -5 0\n"
    "    }\n  }\n  JOINT mixamorig:Spine\n  {\n    OFFSET 0 10 0\n    CHANNELS 1 Zposition\n  }\n"
    "}\nROOT Prop\n{\n  OFFSET 0 0 0\n  CHANNELS 0\n}\nMOTION\nFrames: 2\nFrame Time: .0083333\n"
    "0.1 0.2 0.30000000000000004 -0.000000 1e-05 8.3333E-03 179.99999999999997 -90 33.3333 7\n"
    "1 2 3 4 5 6 7 8 9 10\n";

TEST(BvhWrite, RoundTripIsValueIdentical) {
  const mocap::BvhDocument a = mocap::ReadBvhString(kFile);
  const std::string text = mocap::WriteBvhString(a);
  const mocap::BvhDocument b = mocap::ReadBvhString(text);
  ASSERT_EQ(b.joints.size(), a.joints.size());
  for (std::size_t j = 0; j < a.joints.size(); ++j) {
    EXPECT_EQ(b.joints[j].name, a.joints[j].name);
    EXPECT_EQ(b.joints[j].parent, a.joints[j].parent);
    EXPECT_EQ(b.joints[j].channels, a.joints[j].channels);
    EXPECT_EQ(b.joints[j].offset, a.joints[j].offset);
    EXPECT_EQ(b.joints[j].is_end_site, a.joints[j].is_end_site);
  }
  EXPECT_EQ(b.frame_time, a.frame_time);
  ASSERT_EQ(b.values.size(), a.values.size());
  EXPECT_EQ(std::memcmp(b.values.data(), a.values.data(), a.values.size() * sizeof(double)), 0);
  EXPECT_TRUE(std::signbit(b.value(0, 3)));  // -0 stays -0
  // Shortest form: no padding digits.
  EXPECT_NE(text.find("0.30000000000000004"), std::string::npos);
  EXPECT_NE(text.find("Frame Time: 0.0083333\n"), std::string::npos);
  EXPECT_NE(text.find("JOINT Left Leg\n"), std::string::npos);
  EXPECT_EQ(mocap::WriteBvhString(b), text);  // stable
}

TEST(BvhWrite, PrecisionOptionRounds) {
  const mocap::BvhDocument a = mocap::ReadBvhString(kFile);
  mocap::BvhWriteOptions o;
  o.precision = 4;
  const std::string text = mocap::WriteBvhString(a, o);
  EXPECT_LT(text.size(), mocap::WriteBvhString(a).size());
  const mocap::BvhDocument b = mocap::ReadBvhString(text);
  EXPECT_EQ(b.value(0, 8), 33.33);
  EXPECT_EQ(b.value(0, 6), 180.0);
  for (std::size_t i = 0; i < a.values.size(); ++i)
    EXPECT_NEAR(b.values[i], a.values[i], 1e-4 * std::max(1.0, std::abs(a.values[i])));
  o.precision = 18;
  EXPECT_THROW(mocap::WriteBvhString(a, o), mocap::UsageError);
}

TEST(BvhWrite, FileIsWrittenAtomically) {
  const std::string dir = mocap_test::TempDir("bvh_write");
  const mocap::BvhDocument a = mocap::ReadBvhString(kFile);
  mocap::WriteBvhFile(a, dir + "/out.bvh");
  mocap::WriteBvhFile(a, dir + "/out.bvh");  // over an existing file
  int n = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++n;
  }
  EXPECT_EQ(n, 1);  // no temporary left behind
  EXPECT_EQ(mocap::ReadBvhFile(dir + "/out.bvh").values, a.values);
  EXPECT_THROW(mocap::WriteBvhFile(a, dir + "/no/such/dir/out.bvh"), mocap::IoError);
}

TEST(BvhWrite, InvalidDocumentsAreRefused) {
  mocap::BvhDocument d = mocap::ReadBvhString(kFile);
  d.values.pop_back();
  EXPECT_THROW(mocap::WriteBvhString(d), mocap::UsageError);
  EXPECT_THROW(mocap::WriteBvhString(mocap::BvhDocument{}), mocap::UsageError);
}

// A two-joint skeleton whose root spins about Y through 720 degrees while the child swings.
void Spinning(mocap::Skeleton* s, mocap::Motion* m) {
  s->Add("root", -1, Vector3d(0, 90, 0));
  s->Add("arm", 0, Vector3d(20, 0, 0));
  s->Add("arm_end", 1, Vector3d(30, 0, 0), true);
  const int F = 200;
  *m = mocap::Motion::Zero(F, 3, 1.0 / 60);
  for (int f = 0; f < F; ++f) {
    const double t = f / double(F - 1);
    m->rotation(f, 0) = Eigen::AngleAxisd(4 * mocap::kPi * t, Vector3d::UnitY()) *
                        Eigen::AngleAxisd(0.3, Vector3d::UnitX());
    m->rotation(f, 1) = Eigen::AngleAxisd(1.5 * std::sin(6 * t), Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(0.2, Vector3d::UnitY());
    m->translation(f, 0) = Vector3d(100 * t, 90, 0);
    m->translation(f, 1) = s->offsets[1];
    m->translation(f, 2) = s->offsets[2];
  }
}

TEST(BvhWrite, FromSkeletonMotionEveryOrderIsContinuousAndExact) {
  mocap::Skeleton s;
  mocap::Motion m;
  Spinning(&s, &m);
  const auto world = mocap::ForwardKinematics(s, m);
  for (const char* order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    SCOPED_TRACE(order);
    mocap::BvhChannelLayout layout;
    layout.rotation_order = mocap::EulerOrder::Parse(order);
    const mocap::BvhDocument doc = mocap::FromSkeletonMotion(s, m, layout);
    EXPECT_EQ(doc.num_channels, 6 + 3);
    EXPECT_EQ(doc.joints[0].channels[3],
              static_cast<mocap::Channel>(static_cast<int>(mocap::Channel::Xrotation) +
                                          (order[0] - 'X')));
    EXPECT_TRUE(doc.joints[2].is_end_site);
    // No jumps between frames (the motion turns at most ~4 degrees a frame).
    for (int f = 1; f < doc.num_frames; ++f)
      for (int c = 3; c < doc.num_channels; ++c)
        ASSERT_LT(std::abs(doc.value(f, c) - doc.value(f - 1, c)), 20.0) << "frame " << f;
    // Through text and back: the same world positions.
    mocap::Skeleton s2;
    mocap::Motion m2;
    mocap::ToSkeletonMotion(mocap::ReadBvhString(mocap::WriteBvhString(doc)), &s2, &m2);
    const auto world2 = mocap::ForwardKinematics(s2, m2);
    ASSERT_EQ(world2.positions.size(), world.positions.size());
    for (std::size_t i = 0; i < world.positions.size(); ++i)
      ASSERT_LT((world2.positions[i] - world.positions[i]).norm(), 1e-9);
  }
}

TEST(BvhWrite, FromSkeletonMotionLayouts) {
  mocap::Skeleton s;
  mocap::Motion m;
  Spinning(&s, &m);
  mocap::BvhChannelLayout layout;
  layout.all_translation = true;
  EXPECT_EQ(mocap::FromSkeletonMotion(s, m, layout).num_channels, 12);
  layout.all_translation = false;
  layout.root_translation = false;
  const auto d = mocap::FromSkeletonMotion(s, m, layout);
  EXPECT_EQ(d.num_channels, 6);
  EXPECT_EQ(d.joints[1].first_channel, 3);
  m.num_joints = 2;
  EXPECT_THROW(mocap::FromSkeletonMotion(s, m), mocap::UsageError);
}

TEST(BvhWrite, NonDepthFirstSkeletonWritesRowsInWrittenOrder) {
  // Breadth-first joint order: a, b (child of a), c (child of a), d (child of b). Written
  // depth-first (a b d c); values must follow their joints.
  mocap::BvhDocument doc;
  auto add = [&](const char* name, int parent) {
    mocap::BvhJoint j;
    j.name = name;
    j.parent = parent;
    j.channels = {mocap::Channel::Xrotation};
    j.first_channel = doc.num_channels++;
    doc.joints.push_back(j);
  };
  add("a", -1);
  add("b", 0);
  add("c", 0);
  add("d", 1);
  doc.num_frames = 1;
  doc.frame_time = 0.5;
  doc.values = {1, 2, 3, 4};
  const mocap::BvhDocument back = mocap::ReadBvhString(mocap::WriteBvhString(doc));
  ASSERT_EQ(back.joints.size(), 4u);
  EXPECT_EQ(back.joints[2].name, "d");
  EXPECT_EQ(back.values, (std::vector<double>{1, 2, 4, 3}));
}

TEST(BvhWrite, MotionOnDocumentKeepsEachJointsOwnChannels) {
  // Mixed rotation orders, translation channels on a child joint, a joint with two rotation
  // channels, and angles past 180: read, to the model, and back onto the same document gives the
  // same values (the model holds quaternions, so this checks each joint's own order).
  const std::string text =
      "HIERARCHY\nROOT r\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Yrotation "
      "Xrotation Zrotation\n  JOINT a\n  {\n    OFFSET 0 10 0\n    CHANNELS 6 Zrotation "
      "Xposition Xrotation Yposition Zposition Yrotation\n    JOINT b\n    {\n      OFFSET 0 5 "
      "0\n      CHANNELS 2 Zrotation Xrotation\n      End Site\n      {\n        OFFSET 1 0 0\n"
      "      }\n    }\n  }\n}\nMOTION\nFrames: 3\nFrame Time: 0.1\n"
      "1 2 3 10 20 30 5 0.5 -40 11 0.25 170 30 -60\n"
      "1.5 2 3 12 25 35 -5 0.5 -45 11 0.25 179 35 -65\n"
      "2 2 3 14 30 40 -15 0.5 -50 11 0.25 -172 40 -70\n";
  const mocap::BvhDocument doc = mocap::ReadBvhString(text);
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(doc, &s, &m);
  const mocap::BvhDocument back = mocap::MotionOnDocument(doc, m);
  ASSERT_EQ(back.num_channels, doc.num_channels);
  ASSERT_EQ(back.num_frames, 3);
  EXPECT_DOUBLE_EQ(back.frame_time, 0.1);
  for (std::size_t j = 0; j < doc.joints.size(); ++j)
    EXPECT_EQ(back.joints[j].channels, doc.joints[j].channels) << j;
  for (int f = 0; f < 3; ++f)
    for (int c = 0; c < doc.num_channels; ++c) {
      const double want = doc.value(f, c), got = back.value(f, c);
      // -172 follows 179 continuously as 188: the same angle.
      const double d = got - want - 360 * std::round((got - want) / 360);
      EXPECT_NEAR(d, 0, 1e-9) << "frame " << f << " channel " << c;
    }
  EXPECT_NEAR(back.value(2, 11), 188, 1e-9);  // a's Yrotation, continuous after 179
  const auto a = mocap::ForwardKinematics(s, m);
  mocap::Skeleton s2;
  mocap::Motion m2;
  mocap::ToSkeletonMotion(back, &s2, &m2);
  const auto b = mocap::ForwardKinematics(s2, m2);
  for (std::size_t i = 0; i < a.positions.size(); ++i)
    EXPECT_LT((a.positions[i] - b.positions[i]).norm(), 1e-9);
  mocap::Motion wrong = mocap::Motion::Zero(1, 2, 0.1);
  EXPECT_THROW(mocap::MotionOnDocument(doc, wrong), mocap::UsageError);
}

}  // namespace
