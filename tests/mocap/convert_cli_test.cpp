// `mocap convert` to glTF through the CLI: several inputs become one file with one animation
// each, read back with tinygltf; a mismatched hierarchy and a BVH output with several inputs
// are refused with the documented exit codes.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <filesystem>
#include <string>

#include "mocap/io.h"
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
