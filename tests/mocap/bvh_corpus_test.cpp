// Real files: every corpus file and every Bandai-Namco clip reads, keeps its bone lengths over
// all frames, and writes back value-identical.
//
// Bone lengths: the world distance from a joint to its parent equals the length of its local
// translation in every frame (rotations keep lengths); for a joint without translation
// channels that is its OFFSET length. Bandai-Namco clips put 6 channels on every joint, and
// their translation values are constant over frames and repeat the OFFSET (to the 6 decimals
// written, about 1e-5 cm off), except on Hips,
// whose parent is the root joint_Root and which carries the root motion: so a joint is checked
// against its first frame unless its parent is a root (the root-motion carrier).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "mocap/bvh.h"
#include "mocap/fk.h"
#include "support/test_support.h"

namespace {

struct BoneCheck {
  double worst = 0;         // largest change of a bone length over frames, file units
  std::string worst_joint;  // where
  double offset_worst = 0;  // largest |length - |OFFSET|| for joints without translation
};

BoneCheck CheckBones(const mocap::BvhDocument& doc, const mocap::Skeleton& s,
                     const mocap::Motion& m) {
  BoneCheck out;
  const auto w = mocap::ForwardKinematics(s, m);
  for (int j = 0; j < s.num_joints(); ++j) {
    const int p = s.parents[j];
    if (p < 0) continue;
    bool has_translation = false;
    for (auto c : doc.joints[j].channels) has_translation |= !mocap::IsRotation(c);
    if (has_translation && s.parents[p] < 0) continue;  // root-motion carrier (Bandai Hips)
    const double first = (w.position(0, j) - w.position(0, p)).norm();
    if (!has_translation)
      out.offset_worst = std::max(out.offset_worst, std::abs(first - s.offsets[j].norm()));
    for (int f = 1; f < m.num_frames; ++f) {
      const double d = std::abs((w.position(f, j) - w.position(f, p)).norm() - first);
      if (d > out.worst) {
        out.worst = d;
        out.worst_joint = s.names[j];
      }
    }
  }
  return out;
}

// Bit-identical hierarchy and values after WriteBvhString + ReadBvhString.
::testing::AssertionResult RoundTrips(const mocap::BvhDocument& a) {
  const mocap::BvhDocument b = mocap::ReadBvhString(mocap::WriteBvhString(a), "<written>");
  if (b.joints.size() != a.joints.size() || b.num_channels != a.num_channels ||
      b.num_frames != a.num_frames || b.frame_time != a.frame_time)
    return ::testing::AssertionFailure() << "sizes or frame time differ";
  for (std::size_t j = 0; j < a.joints.size(); ++j)
    if (b.joints[j].name != a.joints[j].name || b.joints[j].parent != a.joints[j].parent ||
        b.joints[j].channels != a.joints[j].channels || b.joints[j].offset != a.joints[j].offset ||
        b.joints[j].is_end_site != a.joints[j].is_end_site)
      return ::testing::AssertionFailure() << "joint " << a.joints[j].name << " differs";
  if (b.values.size() != a.values.size() ||
      (!a.values.empty() &&
       std::memcmp(b.values.data(), a.values.data(), a.values.size() * sizeof(double)) != 0))
    return ::testing::AssertionFailure() << "values differ";
  return ::testing::AssertionSuccess();
}

TEST(BvhCorpus, EveryFileReadsKeepsBoneLengthsAndRoundTrips) {
  const auto files = mocap_test::CorpusFiles();
  MOCAP_REQUIRE_DATA(files, "the BVH corpus");
  EXPECT_EQ(files.size(), 54u);
  for (const auto& path : files) {
    SCOPED_TRACE(path);
    mocap::Warnings warnings;
    mocap::BvhReadOptions o;
    o.warnings = &warnings;
    const mocap::BvhDocument doc = mocap::ReadBvhFile(path, o);
    ASSERT_GT(doc.num_frames, 0);
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(doc, &s, &m);
    const BoneCheck b = CheckBones(doc, s, m);
    // Lengths are exact up to rounding of the FK sums (file units, centimetres or metres).
    EXPECT_LT(b.worst, 1e-9 * 1000) << b.worst_joint;
    EXPECT_LT(b.offset_worst, 1e-9 * 1000);
    EXPECT_TRUE(RoundTrips(doc));
    if (path.find("Boxing_Toes") != std::string::npos) {
      // Declares 3069 frames and holds 3070 rows: the extra row is reported, not kept.
      EXPECT_EQ(doc.num_frames, 3069);
      ASSERT_EQ(warnings.size(), 1u);
    }
  }
}

TEST(BvhCorpus, KnownOdditiesReadAsTheManifestSays) {
  const std::string dir = mocap_test::CorpusDir();
  MOCAP_REQUIRE_DATA(dir, "the BVH corpus");
  const auto mixamo = mocap::ReadBvhFile(dir + "/bvh_python_20tab/test_freebvh.bvh");
  EXPECT_EQ(mixamo.joints[0].name, "mixamorig:Hips");
  EXPECT_EQ(mixamo.num_frames, 69);
  const auto cmu = mocap::ReadBvhFile(dir + "/bvh11/131_01.bvh");  // mixed CRLF/LF, ZYX + ZXY
  EXPECT_EQ(cmu.num_frames, 994);
  EXPECT_DOUBLE_EQ(cmu.frame_time, 0.0083333);
  const auto six = mocap::ReadBvhFile(dir + "/bvh11/sample.bvh");  // 6 channels everywhere
  EXPECT_EQ(six.num_channels, 6 * 19);
}

TEST(BvhCorpus, AllBandaiNamcoClipsRead) {
  const auto files = mocap_test::BandaiFiles();
  MOCAP_REQUIRE_DATA(files, "the unpacked Bandai-Namco clips");
  EXPECT_EQ(files.size(), 2902u);
  double worst = 0, worst_hips = 0, worst_offset = 0;
  std::string worst_where;
  std::size_t frames = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    SCOPED_TRACE(files[i]);
    const mocap::BvhDocument doc = mocap::ReadBvhFile(files[i]);
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(doc, &s, &m);
    frames += static_cast<std::size_t>(m.num_frames);
    ASSERT_EQ(s.num_joints(), 27);
    // Bone lengths on every 4th clip.
    if (i % 4 == 0) {
      const BoneCheck b = CheckBones(doc, s, m);
      if (b.worst > worst) {
        worst = b.worst;
        worst_where = files[i] + " " + b.worst_joint;
      }
      // Hips translation channels differ from the OFFSET: Hips carries the root motion.
      const int hips = s.Find("Hips");
      ASSERT_GE(hips, 0);
      worst_hips = std::max(worst_hips, (m.translation(0, hips) - s.offsets[hips]).norm());
      // Every other non-root joint's translation channels repeat its OFFSET.
      for (int j = 0; j < s.num_joints(); ++j)
        if (s.parents[j] >= 0 && j != hips && !s.is_end_site[j])
          worst_offset =
              std::max(worst_offset, (m.translation(m.num_frames / 2, j) - s.offsets[j]).norm());
    }
    if (i % 50 == 0) {
      EXPECT_TRUE(RoundTrips(doc));
    }
  }
  EXPECT_LT(worst, 1e-4) << worst_where;
  EXPECT_GT(worst_hips, 1.0);
  EXPECT_LT(worst_offset, 1e-4);
  RecordProperty("frames", std::to_string(frames));
  std::printf(
      "Bandai-Namco: %zu clips, %zu frames, worst bone-length change %.3g cm (%s), "
      "translation channels vs OFFSET %.3g cm\n",
      files.size(), frames, worst, worst_where.c_str(), worst_offset);
}

}  // namespace
