// `mocap convert` to glTF through the CLI: several inputs become one file with one animation
// each, read back with tinygltf; a mismatched hierarchy and a BVH output with several inputs
// are refused with the documented exit codes.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mocap/io.h"
#include "mocap/npy.h"
#include "support/test_support.h"

namespace {

// A two-joint BVH whose root moves along X by `step` per frame over three frames.
std::string TinyBvh(double step) {
  std::string s =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation "
      "Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n}\nMOTION\nFrames: 3\n"
      "Frame Time: 0.0333333\n";
  for (int f = 0; f < 3; ++f)
    s += std::to_string(f * step) + " 90 0 0 0 0 " + std::to_string(10.0 * f) + " 0 0\n";
  return s;
}

TEST(ConvertCli, SeveralInputsBecomeOneGlbWithOneAnimationEach) {
  const std::string dir = mocap_test::TempDir("convert-glb");
  mocap::WriteFileAtomic(dir + "/walk.bvh", TinyBvh(5));
  mocap::WriteFileAtomic(dir + "/run.bvh", TinyBvh(12));
  std::string out;
  const int rc = mocap_test::Run(mocap_test::MocapBinary() + " convert " + dir + "/walk.bvh " +
                                     dir + "/run.bvh " + dir + "/both.glb",
                                 &out);
  ASSERT_EQ(rc, 0) << out;
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, dir + "/both.glb")) << err;
  ASSERT_EQ(model.animations.size(), 2u);
  EXPECT_EQ(model.animations[0].name, "walk");
  EXPECT_EQ(model.animations[1].name, "run");
  // Hips, Spine and the End Site, all in one skin.
  ASSERT_EQ(model.skins.size(), 1u);
  EXPECT_EQ(model.skins[0].joints.size(), 3u);
}

TEST(ConvertCli, RefusesMismatchedHierarchiesAndBvhWithSeveralInputs) {
  const std::string dir = mocap_test::TempDir("convert-bad");
  mocap::WriteFileAtomic(dir + "/a.bvh", TinyBvh(5));
  std::string other = TinyBvh(5);
  other.replace(other.find("Spine"), 5, "Chest");
  mocap::WriteFileAtomic(dir + "/b.bvh", other);
  std::string out;
  EXPECT_EQ(mocap_test::Run(mocap_test::MocapBinary() + " convert " + dir + "/a.bvh " + dir +
                                "/b.bvh " + dir + "/x.glb",
                            &out),
            1)
      << out;
  EXPECT_NE(out.find("hierarchy differs"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.glb"));
  EXPECT_EQ(mocap_test::Run(mocap_test::MocapBinary() + " convert " + dir + "/a.bvh " + dir +
                                "/a.bvh " + dir + "/x.bvh",
                            &out),
            2)
      << out;
}

// Output formats by extension, in any case; a name that is none of them is a usage error
// (exit 2) that lists what the command writes, and nothing is written.
TEST(ConvertCli, OutputFormatIsTheExtensionInAnyCase) {
  const std::string dir = mocap_test::TempDir("convert-formats");
  const std::string m = mocap_test::MocapBinary();
  mocap::WriteFileAtomic(dir + "/walk.bvh", TinyBvh(5));
  std::string out;
  for (const char* name : {"a.GLB", "b.Glb", "c.glb"}) {
    ASSERT_EQ(
        mocap_test::Run(m + " convert " + dir + "/walk.bvh " + dir + "/" + name + " -q", &out), 0)
        << out;
    EXPECT_EQ(mocap::ReadFileToString(dir + "/" + name).substr(0, 4), "glTF") << name;
  }
  ASSERT_EQ(mocap_test::Run(m + " convert " + dir + "/walk.bvh " + dir + "/d.GLTF -q", &out), 0)
      << out;
  EXPECT_EQ(mocap::ReadFileToString(dir + "/d.GLTF").substr(0, 1), "{");
  EXPECT_TRUE(std::filesystem::exists(dir + "/d.bin"));
  ASSERT_EQ(mocap_test::Run(m + " convert " + dir + "/walk.bvh " + dir + "/e.BVH", &out), 0) << out;
  EXPECT_EQ(mocap::ReadFileToString(dir + "/e.BVH").substr(0, 9), "HIERARCHY");
}

TEST(ConvertCli, UnknownOutputFormatsAreUsageErrorsThatListTheFormats) {
  const std::string dir = mocap_test::TempDir("formats-unknown");
  const std::string m = mocap_test::MocapBinary();
  const std::string in = dir + "/walk.bvh";
  mocap::WriteFileAtomic(in, TinyBvh(5));
  const std::pair<std::string, std::string> cases[] = {
      {"convert " + in + " " + dir + "/out.fbx", "it writes .bvh, .glb, .gltf"},
      {"convert " + in + " " + dir + "/out", "(no extension); it writes .bvh, .glb, .gltf"},
      {"convert " + in + " " + in + " " + dir + "/out.dae", "it writes .bvh, .glb, .gltf"},
      {"positions " + in + " -o " + dir + "/out.csv", "it writes .txt, .json, .npy"},
      {"positions " + in + " --json -o " + dir + "/out.txt", "--json writes JSON"},
      {"render " + in + " -o " + dir + "/out.jpg", "it writes .png"},
      {"resample " + in + " -o " + dir + "/out.glb --fps 15", "it writes .bvh"},
      {"mirror " + in + " -o " + dir + "/out.fbx", "it writes .bvh"},
  };
  for (const auto& [command, what] : cases) {
    SCOPED_TRACE(command);
    std::string out;
    EXPECT_EQ(mocap_test::Run(m + " " + command, &out), 2) << out;
    EXPECT_NE(out.find(what), std::string::npos) << out;
  }
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().rfind("out", 0), std::string::npos) << e.path();
}

TEST(PositionsCli, NpyHoldsFramesByJointsByXyz) {
  const std::string dir = mocap_test::TempDir("positions-npy");
  const std::string m = mocap_test::MocapBinary();
  mocap::WriteFileAtomic(dir + "/walk.bvh", TinyBvh(5));
  std::string out;
  ASSERT_EQ(mocap_test::Run(m + " positions " + dir + "/walk.bvh -o " + dir + "/p.NPY", &out), 0)
      << out;
  const mocap::NpyArray a = mocap::ReadNpy(dir + "/p.NPY");
  ASSERT_EQ(a.type, mocap::NpyType::Float64);
  ASSERT_EQ(a.shape, (std::vector<std::int64_t>{3, 3, 3}));
  // By hand: Hips at (5f, 90, 0); Spine 10 above; its End Site 10 further along the Spine,
  // which turns 10f degrees about Z.
  const double* p = a.f64();
  for (int f = 0; f < 3; ++f) {
    const double t = 10.0 * f * 3.14159265358979323846 / 180;
    const double expect[3][3] = {{5.0 * f, 90, 0},
                                 {5.0 * f, 100, 0},
                                 {5.0 * f - 10 * std::sin(t), 100 + 10 * std::cos(t), 0}};
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[(f * 3 + j) * 3 + k], expect[j][k], 1e-12);
  }
  // .json by its name too, and --json to standard output.
  ASSERT_EQ(mocap_test::Run(m + " positions " + dir + "/walk.bvh -o " + dir + "/p.Json", &out), 0)
      << out;
  EXPECT_EQ(mocap::ReadFileToString(dir + "/p.Json").substr(0, 10), "{\"frames\":");
}

}  // namespace

namespace {

TEST(DecodeCli, AWindowDecodesToAGlbOnTheCanonicalSkeleton) {
  const std::string dir = mocap_test::TempDir("decode-glb");
  const std::string m = mocap_test::MocapBinary();
  std::string out;
  ASSERT_EQ(mocap_test::Run(m + " synth -o " + dir + "/s --takes 5 --contents walk --styles sad -q",
                            &out),
            0)
      << out;
  ASSERT_EQ(mocap_test::Run(
                m + " windows " + dir + "/s -o " + dir + "/w --window 30 --stride 10 -q", &out),
            0)
      << out;
  ASSERT_EQ(mocap_test::Run(
                m + " decode " + dir + "/w --split train --index 0 -o " + dir + "/w0.glb -q", &out),
            0)
      << out;
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, dir + "/w0.glb")) << err;
  ASSERT_EQ(model.animations.size(), 1u);
  ASSERT_EQ(model.skins.size(), 1u);
  EXPECT_EQ(model.skins[0].joints.size(), 21u);  // mocap21
}

}  // namespace

namespace {

namespace fs = std::filesystem;

// The CLI kit (apps/mocap/cli_kit.h): one frame syntax, -o/--out (and --output), --json with
// only JSON on standard output, messages on standard error, usage errors exit 2, a lost
// standard output exits 1; the same in every command that takes them.
TEST(CliKit, OneFrameSyntaxOutputOptionAndReportEverywhere) {
  const std::string dir = mocap_test::TempDir("cli-kit");
  const std::string m = mocap_test::MocapBinary();
  std::string out;
  ASSERT_EQ(mocap_test::Run(m + " synth -o " + dir +
                                "/s --takes 1 --length 60 --contents walk "
                                "--styles sad --json",
                            &out, false),
            0);
  EXPECT_EQ(nlohmann::json::parse(out)["clips"].size(), 1u) << out;
  const std::string clip = dir + "/s/synth_walk_sad_001.bvh";
  auto frames_of = [&](const std::string& file) {
    std::string info;
    EXPECT_EQ(mocap_test::Run(m + " info " + file + " --json", &info, false), 0) << info;
    return nlohmann::json::parse(info)[0]["frames"].get<int>();
  };
  // Frames 11 to 40, 1-based and inclusive, in convert and resample alike.
  ASSERT_EQ(mocap_test::Run(m + " convert " + clip + " -o " + dir + "/c.bvh --frames 11:40", &out),
            0)
      << out;
  EXPECT_EQ(frames_of(dir + "/c.bvh"), 30);
  ASSERT_EQ(mocap_test::Run(m + " resample " + clip + " --out " + dir +
                                "/r.bvh --fps 30 --frames "
                                "11:40 -q",
                            &out),
            0)
      << out;
  EXPECT_EQ(frames_of(dir + "/r.bvh"), 30);
  EXPECT_EQ(mocap::ReadFileToString(dir + "/r.bvh"), mocap::ReadFileToString(dir + "/c.bvh"))
      << "the same frames, copied as read";
  // Lists and ranges: frames 1, 3, 4 and 58 to 60.
  ASSERT_EQ(mocap_test::Run(
                m + " positions " + clip + " --frames 1,3:4,58: --output " + dir + "/p.json", &out),
            0)
      << out;
  EXPECT_EQ(nlohmann::json::parse(mocap::ReadFileToString(dir + "/p.json"))["frames"],
            (std::vector<int>{1, 3, 4, 58, 59, 60}));
  for (const std::string bad : {"0:3", "5:4", "a", "1,,2", "59:61"}) {
    SCOPED_TRACE(bad);
    EXPECT_EQ(
        mocap_test::Run(m + " convert " + clip + " -o " + dir + "/x.bvh --frames " + bad, &out), 2)
        << out;
    EXPECT_EQ(mocap_test::Run(m + " positions " + clip + " --frames " + bad, &out), 2) << out;
    EXPECT_EQ(mocap_test::Run(
                  m + " resample " + clip + " -o " + dir + "/x.bvh --fps 30 --frames " + bad, &out),
              2)
        << out;
  }
  EXPECT_FALSE(fs::exists(dir + "/x.bvh"));
  // --json: one JSON object on standard output naming the output, the message (if any) on
  // standard error only.
  const std::vector<std::string> commands = {
      "convert " + clip + " -o " + dir + "/j.glb", "mirror " + clip + " -o " + dir + "/j.bvh",
      "resample " + clip + " -o " + dir + "/j2.bvh --fps 15",
      "render " + clip + " -o " + dir + "/j.png",
      "synth -o " + dir + "/j --takes 1 --contents run --styles proud"};
  for (const auto& c : commands) {
    SCOPED_TRACE(c);
    ASSERT_EQ(mocap_test::Run(m + " " + c + " --json", &out, false), 0) << out;
    const auto j = nlohmann::json::parse(out);
    EXPECT_TRUE(j.contains("out")) << out;
    ASSERT_EQ(mocap_test::Run(m + " " + c, &out, false), 0);
    EXPECT_EQ(out, "") << "messages go to standard error";
    EXPECT_EQ(mocap_test::Run(m + " " + c + " --json > /dev/full", &out), 1) << out;
  }
}

}  // namespace
