// The CLI on input no later stage can use (issue 16): every command that reads BVH stops with
// exit 1 and a message that names file, line and column, never prints a raw control byte and
// writes nothing; `info` reports hierarchy-only files, prints JSON as an array that keeps the
// files that failed, and fails when standard output does; `resample` at the file's own rate
// writes the rows as read; the height `info` prints is mocap::FigureHeight.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/io.h"
#include "mocap/ops.h"
#include "support/test_support.h"

namespace {

namespace fs = std::filesystem;

// Root with 6 channels and an End Site 10 above it; `rows` after the header (line 14 on).
std::string Bvh(const std::string& frames, const std::string& frame_time, const std::string& rows,
                const std::string& root = "Hips", const std::string& end_offset = "0 10 0") {
  return "HIERARCHY\nROOT " + root +
         "\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
         "Yrotation\n End Site\n {\n  OFFSET " +
         end_offset + "\n }\n}\nMOTION\nFrames: " + frames + "\nFrame Time: " + frame_time + "\n" +
         rows;
}

const std::string kRows = "1 2 3 0 0 0\n4 5 6 90 0 0\n";

// Only printable ASCII and line ends.
::testing::AssertionResult Printable(const std::string& s) {
  for (const char c : s) {
    const auto b = static_cast<unsigned char>(c);
    if (!(c == '\n' || (b >= 0x20 && b < 0x7F)))
      return ::testing::AssertionFailure() << "raw byte " << static_cast<int>(b) << " in: " << s;
  }
  return ::testing::AssertionSuccess();
}

TEST(CliBadInput, EveryCommandRefusesWithALocationAndWritesNothing) {
  const std::string dir = mocap_test::TempDir("cli-bad-input");
  const std::string m = mocap_test::MocapBinary();
  mocap::WriteFileAtomic(dir + "/good.bvh", Bvh("2", "0.5", kRows));
  std::string out;
  ASSERT_EQ(mocap_test::Run(m + " convert " + dir + "/good.bvh " + dir + "/in.glb -q", &out), 0)
      << out;
  struct Bad {
    std::string name, text, where, what;
  };
  const std::vector<Bad> bad = {
      {"zero.bvh", Bvh("0", "0.5", ""), "zero.bvh:12:9: ", "no frames (Frames: 0)"},
      {"dt0.bvh", Bvh("2", "0", kRows), "dt0.bvh:13:13: ", "frame time"},
      {"dt-0.bvh", Bvh("2", "-0", kRows), "dt-0.bvh:13:13: ", "frame time"},
      {"dt-tiny.bvh", Bvh("2", "1e-320", kRows), "dt-tiny.bvh:13:13: ", "frame time"},
      {"dt-fast.bvh", Bvh("2", "0.00001", kRows), "dt-fast.bvh:13:13: ", "10,000 fps"},
      {"dt-nan.bvh", Bvh("2", "nan", kRows), "dt-nan.bvh:13:13: ", "finite"},
      {"latin1.bvh",
       Bvh("2", "0.5", kRows,
           "H\xFC"
           "fte"),
       "latin1.bvh:2:7: ", "joint name 'H\\xFCfte' is not valid UTF-8"},
      {"offset.bvh", Bvh("2", "0.5", kRows, "Hips", "0 1e308 0"),
       "offset.bvh:8:12: ", "beyond the bound"},
      {"value.bvh", Bvh("2", "0.5", "1 2 3 0 0 0\n4 5 6 9e9 0 0\n"),
       "value.bvh:15:7: ", "motion row 2: value '9e9' is beyond the bound"},
  };
  for (const Bad& b : bad) mocap::WriteFileAtomic(dir + "/" + b.name, b.text);
  std::vector<Bad> all = bad;
  // A .glb is a clip now (mocap/scene.h); a .glb named .bvh is refused as a BVH.
  fs::copy_file(dir + "/in.glb", dir + "/glb.bvh", fs::copy_options::overwrite_existing);
  all.push_back({"glb.bvh", "", "glb.bvh:1:1: ", "not a BVH file (it looks like glTF binary)"});
  const std::vector<std::string> commands = {"convert IN OUT.bvh",
                                             "convert IN OUT.glb",
                                             "positions IN -o OUT.txt",
                                             "render IN -o OUT.png",
                                             "resample IN -o OUT.bvh --fps 30",
                                             "mirror IN -o OUT.bvh",
                                             "info IN"};
  for (const Bad& b : all) {
    for (std::string c : commands) {
      const bool info = c.rfind("info", 0) == 0;
      c.replace(c.find("IN"), 2, dir + "/" + b.name);
      const auto o = c.find("OUT");
      std::string output;
      if (o != std::string::npos) {
        output = dir + "/out-" + b.name + c.substr(o + 3, 4);
        c.replace(o, 3, dir + "/out-" + b.name);
      }
      SCOPED_TRACE(c);
      const int rc = mocap_test::Run(m + " " + c, &out);
      EXPECT_TRUE(Printable(out));
      if (info && b.name == "zero.bvh") {
        // A hierarchy without motion is described, with a warning at the frame count.
        EXPECT_EQ(rc, 0) << out;
        EXPECT_NE(out.find("zero.bvh:12: warning: no frames"), std::string::npos) << out;
        continue;
      }
      EXPECT_EQ(rc, 1) << out;
      const auto at = out.find(b.where);
      EXPECT_NE(at, std::string::npos) << out;
      EXPECT_NE(out.find(b.what, at), std::string::npos) << out;
      if (!output.empty()) {
        EXPECT_FALSE(fs::exists(output)) << output;
      }
    }
  }
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find("out-"), std::string::npos) << e.path();
}

// A file that reads but whose skeleton a command cannot use is located too: at the joint the
// fault is about, or at the ROOT when it is the skeleton as a whole (issue 16: skeleton-level
// faults named the file only).
TEST(CliBadInput, SkeletonFaultsAreLocatedAtTheirJoint) {
  const std::string dir = mocap_test::TempDir("cli-bad-skeleton");
  const std::string m = mocap_test::MocapBinary();
  std::string out;
  // Not a body: no joint map fits; the location is the ROOT's name (line 2, after "ROOT ").
  mocap::WriteFileAtomic(dir + "/chain.bvh", Bvh("2", "0.5", kRows, "base"));
  EXPECT_EQ(mocap_test::Run(m + " retarget " + dir + "/chain.bvh " + dir + "/out.bvh", &out), 1);
  EXPECT_NE(out.find("chain.bvh:2:6: no joint map fits this skeleton"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/out.bvh"));

  // LeftLeg and RightLeg pair by name but hang off joints that do not: mirror is refused at
  // LeftLeg, the first joint of the pair in file order. Its line is found in the written text.
  mocap::Skeleton s;
  const int hips = s.Add("Hips", -1, Eigen::Vector3d::Zero());
  const int up = s.Add("LeftUpLeg", hips, Eigen::Vector3d(1, 0, 0));
  s.Add("LeftLeg", up, Eigen::Vector3d(0, -1, 0));
  const int spine = s.Add("Spine", hips, Eigen::Vector3d(0, 1, 0));
  s.Add("RightLeg", spine, Eigen::Vector3d(-1, 0, 0));
  const mocap::Motion motion = mocap::Motion::Zero(2, s.num_joints(), 1.0 / 30);
  mocap::WriteBvhFile(mocap::FromSkeletonMotion(s, motion), dir + "/odd.bvh");
  const std::string text = mocap::ReadFileToString(dir + "/odd.bvh");
  const auto at = text.find("JOINT LeftLeg");
  ASSERT_NE(at, std::string::npos) << text;
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
  const auto column = at - text.rfind('\n', at) + 6;  // 1-based, after "JOINT "
  EXPECT_EQ(mocap_test::Run(m + " mirror " + dir + "/odd.bvh -o " + dir + "/m.bvh", &out), 1);
  const std::string where =
      "odd.bvh:" + std::to_string(line) + ":" + std::to_string(column) + ": mirror: joints LeftLeg";
  EXPECT_NE(out.find(where), std::string::npos) << where << "\n" << out;
  EXPECT_FALSE(fs::exists(dir + "/m.bvh"));
}

TEST(CliBadInput, InfoJsonIsAnArrayThatKeepsFailedFiles) {
  const std::string dir = mocap_test::TempDir("cli-info-json");
  const std::string m = mocap_test::MocapBinary();
  mocap::WriteFileAtomic(dir + "/good.bvh", Bvh("2", "0.5", kRows));
  mocap::WriteFileAtomic(dir + "/bad.bvh", Bvh("2", "0.5", "1 2 3 0 0 0\nx\n"));
  std::string out;
  // One file: an array of one.
  ASSERT_EQ(mocap_test::Run(m + " info --json " + dir + "/good.bvh", &out, false), 0) << out;
  auto js = nlohmann::json::parse(out);
  ASSERT_TRUE(js.is_array()) << out;
  ASSERT_EQ(js.size(), 1u);
  EXPECT_EQ(js[0]["frames"], 2);
  // Several, one failing: every file in order, the failed one with its located error; exit 1.
  EXPECT_EQ(mocap_test::Run(
                m + " info --json " + dir + "/good.bvh " + dir + "/bad.bvh " + dir + "/good.bvh",
                &out, false),
            1);
  js = nlohmann::json::parse(out);
  ASSERT_TRUE(js.is_array()) << out;
  ASSERT_EQ(js.size(), 3u);
  EXPECT_EQ(js[0]["frames"], 2);
  EXPECT_EQ(js[1]["file"], dir + "/bad.bvh");
  EXPECT_NE(js[1]["error"].get<std::string>().find("bad.bvh:15:1: motion row 2"), std::string::npos)
      << out;
  EXPECT_FALSE(js[1].contains("frames"));
  EXPECT_EQ(js[2]["frames"], 2);
}

TEST(CliBadInput, InfoFailsWhenStandardOutputFails) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::string dir = mocap_test::TempDir("cli-info-full");
  const std::string m = mocap_test::MocapBinary();
  mocap::WriteFileAtomic(dir + "/good.bvh", Bvh("2", "0.5", kRows));
  for (const std::string flags : {"", "--json "}) {
    std::string err;  // standard error only; standard output goes to the full device
    EXPECT_EQ(
        mocap_test::Run(m + " info " + flags + dir + "/good.bvh 2>&1 >/dev/full", &err, false), 1)
        << err;
    EXPECT_NE(err.find("cannot write standard output"), std::string::npos) << err;
  }
}

TEST(CliBadInput, InfoHeightIsTheFigureHeight) {
  // Frame 1 lies the body down (the End Site 10 along -X); frames 2 and 3 stand (10 up): the
  // median Y extent is 10, where the first frame's would be 0.
  const std::string dir = mocap_test::TempDir("cli-info-height");
  const std::string text =
      Bvh("3", "0.5", "0 50 0 90 0 0\n0 50 0 0 0 0\n0 50 0 0 0 0\n", "Hips", "0 10 0");
  mocap::WriteFileAtomic(dir + "/h.bvh", text);
  std::string out;
  ASSERT_EQ(
      mocap_test::Run(mocap_test::MocapBinary() + " info --json " + dir + "/h.bvh", &out, false), 0)
      << out;
  const auto js = nlohmann::json::parse(out);
  EXPECT_DOUBLE_EQ(js[0]["height"].get<double>(), 10.0);
  mocap::Skeleton s;
  mocap::Motion mo;
  mocap::ToSkeletonMotion(mocap::ReadBvhString(text), &s, &mo);
  EXPECT_DOUBLE_EQ(js[0]["height"].get<double>(), mocap::FigureHeight(s, mo));
}

// Two joints with rotations off any grid, values with at most 4 decimals, 30 fps written
// rounded: re-deriving Euler angles from quaternions gives 86.45840000000001 for 86.4584.
const char* kNoisy =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
    "Zrotation Xrotation Yrotation\n JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation "
    "Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n}\nMOTION\nFrames: 4\n"
    "Frame Time: 0.0333333\n"
    "1.5 86.4584 -2.25 12.3456 -33.3333 86.4584 45.5 -10.1 0.7\n"
    "1.6 86.4585 -2.2 13.3456 -34.3333 87.4584 44.5 -11.1 0.8\n"
    "1.7 86.4586 -2.15 14.3456 -35.3333 88.4584 43.5 -12.1 0.9\n"
    "1.8 86.4587 -2.1 15.3456 -36.3333 89.4584 42.5 -13.1 1.0\n";

TEST(CliResample, TheFilesOwnRateWritesTheRowsAsRead) {
  const std::string dir = mocap_test::TempDir("cli-resample-same");
  const std::string m = mocap_test::MocapBinary();
  mocap::WriteFileAtomic(dir + "/in.bvh", kNoisy);
  const mocap::BvhDocument in = mocap::ReadBvhString(kNoisy);
  std::string out;
  ASSERT_EQ(
      mocap_test::Run(m + " resample " + dir + "/in.bvh -o " + dir + "/same.bvh --fps 30 -q", &out),
      0)
      << out;
  const std::string same = mocap::ReadFileToString(dir + "/same.bvh");
  EXPECT_NE(same.find("Frame Time: 0.0333333\n1.5 86.4584 -2.25 12.3456 -33.3333 86.4584 45.5 "
                      "-10.1 0.7\n"),
            std::string::npos)
      << same;
  const mocap::BvhDocument d = mocap::ReadBvhString(same);
  EXPECT_EQ(d.values, in.values);
  EXPECT_EQ(d.frame_time, in.frame_time);
  // Half the rate: every other row, at the input's precision (no float noise), although the
  // Euler angles went through quaternions.
  ASSERT_EQ(
      mocap_test::Run(m + " resample " + dir + "/in.bvh -o " + dir + "/half.bvh --fps 15 -q", &out),
      0)
      << out;
  const std::string half = mocap::ReadFileToString(dir + "/half.bvh");
  EXPECT_EQ(half.find("0000000"), std::string::npos) << half;
  EXPECT_EQ(half.find("9999999"), std::string::npos) << half;
  const mocap::BvhDocument h = mocap::ReadBvhString(half);
  ASSERT_EQ(h.num_frames, 2);
  for (int f = 0; f < 2; ++f)
    for (int c = 0; c < h.num_channels; ++c) EXPECT_EQ(h.value(f, c), in.value(2 * f, c)) << c;
  // Mirror: the same precision, and mirroring twice gives the rows back.
  ASSERT_EQ(mocap_test::Run(m + " mirror " + dir + "/in.bvh -o " + dir + "/m1.bvh -q && " + m +
                                " mirror " + dir + "/m1.bvh -o " + dir + "/m2.bvh -q",
                            &out),
            0)
      << out;
  EXPECT_EQ(mocap::ReadFileToString(dir + "/m1.bvh").find("0000000"), std::string::npos);
  EXPECT_EQ(mocap::ReadBvhFile(dir + "/m2.bvh").values, in.values);
}

}  // namespace
