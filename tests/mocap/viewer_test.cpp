// The viewer page (mocap/viewer.h) and `mocap view`: base64 against RFC 4648's vectors, a
// .gltf's external buffer inlined byte for byte, located errors for what is not glTF, three.js's
// modules in the page's import map with their relative imports rewritten (a made-up three.js
// package, so the test knows every byte), and the CLI's exit codes. The page in a real browser
// is tools/view_check.mjs (CTest `mocap_view`).
#include "mocap/viewer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/gltf.h"
#include "mocap/io.h"
#include "support/test_support.h"

namespace {

namespace fs = std::filesystem;

const char* kTwoJoints =
    "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
    "Zrotation Xrotation Yrotation\n JOINT Spine\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation "
    "Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n}\nMOTION\nFrames: 2\n"
    "Frame Time: 0.0333333\n0 90 0 0 0 0 0 0 0\n5 90 0 0 0 0 10 0 0\n";

// The import map's modules, decoded, by specifier.
nlohmann::json ImportMap(const std::string& page) {
  const std::string open = "<script type=\"importmap\">";
  const std::size_t a = page.find(open) + open.size();
  const std::size_t b = page.find("</script>", a);
  nlohmann::json map = nlohmann::json::parse(page.substr(a, b - a))["imports"];
  for (auto& [k, v] : map.items()) {
    const std::string uri = v;
    const std::string head = "data:text/javascript;base64,";
    EXPECT_EQ(uri.rfind(head, 0), 0u) << k;
    v = mocap_test::Unbase64(uri.substr(head.size()));
  }
  return map;
}

TEST(Viewer, Base64MatchesRfc4648) {
  EXPECT_EQ(mocap::Base64(""), "");
  EXPECT_EQ(mocap::Base64("f"), "Zg==");
  EXPECT_EQ(mocap::Base64("fo"), "Zm8=");
  EXPECT_EQ(mocap::Base64("foo"), "Zm9v");
  EXPECT_EQ(mocap::Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(mocap::Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(mocap::Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(mocap::Base64(std::string("\xff\xfe\x00", 3)), "//4A");
}

TEST(Viewer, GltfWithAnExternalBufferIsInlinedByteForByte) {
  const std::string dir = mocap_test::TempDir("viewer-gltf");
  mocap::Skeleton sk;
  mocap::Motion m;
  mocap::ToSkeletonMotion(mocap::ReadBvhString(kTwoJoints, "two.bvh"), &sk, &m);
  mocap::ExportGltfFile(dir + "/two files.gltf", sk, {mocap::GltfClip{"walk", m}});
  const std::string bin = mocap::ReadFileToString(dir + "/two files.bin");
  const mocap::ViewClip clip = mocap::ReadViewClip(dir + "/two files.gltf", "walk");
  EXPECT_EQ(clip.label, "walk");
  const auto doc = nlohmann::json::parse(clip.bytes);
  const std::string uri = doc["buffers"][0]["uri"];
  const std::string head = "data:application/octet-stream;base64,";
  ASSERT_EQ(uri.rfind(head, 0), 0u) << uri.substr(0, 60);
  EXPECT_EQ(mocap_test::Unbase64(uri.substr(head.size())), bin);

  // A GLB passes through as it is.
  mocap::ExportGltfFile(dir + "/two.glb", sk, {mocap::GltfClip{"walk", m}});
  EXPECT_EQ(mocap::ReadViewClip(dir + "/two.glb", "x").bytes,
            mocap::ReadFileToString(dir + "/two.glb"));
}

TEST(Viewer, WhatIsNotGltfIsRefusedWithItsLocation) {
  const std::string dir = mocap_test::TempDir("viewer-bad");
  mocap::WriteFileAtomic(dir + "/bad.gltf", "{\n  \"asset\": {\"version\": \"2.0\"},\n  oops\n}\n");
  try {
    mocap::ReadViewClip(dir + "/bad.gltf", "bad");
    FAIL() << "no error";
  } catch (const mocap::ParseError& e) {
    EXPECT_EQ(e.line(), 3u) << e.what();
    EXPECT_EQ(e.column(), 3u) << e.what();
  }
  mocap::WriteFileAtomic(dir + "/notgltf.gltf", "{\"scenes\": []}");
  EXPECT_THROW(mocap::ReadViewClip(dir + "/notgltf.gltf", "x"), mocap::ParseError);
  mocap::WriteFileAtomic(dir + "/missing-bin.gltf",
                         R"({"asset": {"version": "2.0"}, "buffers": [{"uri": "gone.bin"}]})");
  EXPECT_THROW(mocap::ReadViewClip(dir + "/missing-bin.gltf", "x"), mocap::IoError);
}

TEST(Viewer, PageInlinesThreeWithItsRelativeImportsRewritten) {
  const std::string dir = mocap_test::TempDir("viewer-three");
  const std::string three =
      mocap_test::WriteFakeThreeJs(dir + "/three", "'../utils/BufferGeometryUtils.js'");
  mocap::ViewerOptions o;
  o.three_dir = three;
  o.title = "a <b> & @CLIPS@";
  const std::string page = mocap::ViewerPage({{"one </script>", "GLB-ONE"}, {"two", "GLB-2"}}, o);
  const auto map = ImportMap(page);
  ASSERT_EQ(map.size(), 5u);
  EXPECT_EQ(map["three-core"], "export const Core=1;");
  EXPECT_EQ(map["three"], "import{Core as e}from\"three-core\";export{Core}from\"three-core\";");
  EXPECT_EQ(map["three/addons/loaders/GLTFLoader.js"],
            "import { Core } from 'three';\nimport { U } from "
            "'three/addons/utils/BufferGeometryUtils.js';\nexport class GLTFLoader {}\n");
  EXPECT_TRUE(map.contains("three/addons/controls/OrbitControls.js"));
  EXPECT_TRUE(map.contains("three/addons/utils/BufferGeometryUtils.js"));
  // The title is HTML text; the clips a JSON list that cannot end its script element.
  EXPECT_NE(page.find("<title>a &lt;b&gt; &amp; &#64;CLIPS&#64;</title>"), std::string::npos);
  const auto clips = mocap_test::ViewerPageClips(page);
  ASSERT_EQ(clips.size(), 2u);
  EXPECT_EQ(clips[0].first, "one </script>");
  EXPECT_EQ(clips[0].second, "GLB-ONE");
  EXPECT_EQ(clips[1].second, "GLB-2");
  EXPECT_EQ(mocap::ThreeJsVersion(three), "0.171.0");
}

TEST(Viewer, AThreeOfAnotherLayoutOrNoneIsRefused) {
  const std::string dir = mocap_test::TempDir("viewer-three-other");
  mocap::ViewerOptions o;
  o.three_dir = mocap_test::WriteFakeThreeJs(dir + "/three", "'./Other.js'");
  EXPECT_THROW(mocap::ViewerPage({{"a", "x"}}, o), mocap::IoError);
  EXPECT_THROW(mocap::FindThreeJs(dir + "/nothing-here"), mocap::IoError);
  o.three_dir = dir + "/three";
  EXPECT_THROW(mocap::ViewerPage({}, o), mocap::UsageError);
}

TEST(ViewCli, WritesAPageOrSaysWhyWithItsExitCode) {
  const std::string dir = mocap_test::TempDir("view-cli");
  const std::string three =
      mocap_test::WriteFakeThreeJs(dir + "/three", "'../utils/BufferGeometryUtils.js'");
  mocap::WriteFileAtomic(dir + "/walk.bvh", kTwoJoints);
  const std::string mocap = mocap_test::MocapBinary() + " view ";
  std::string out;
  ASSERT_EQ(
      mocap_test::Run(mocap + dir + "/walk.bvh -o " + dir + "/v.html --three " + three + " --json",
                      &out, false),
      0)
      << out;
  const auto report = nlohmann::json::parse(out);
  EXPECT_EQ(report["clips"][0]["label"], "walk");
  EXPECT_EQ(report["three_version"], "0.171.0");
  const std::string page = mocap::ReadFileToString(dir + "/v.html");
  EXPECT_EQ(report["bytes"], page.size());
  EXPECT_NE(page.find("<title>walk</title>"), std::string::npos);

  // Usage errors (2): a format it does not read, labels that do not match, an output that is
  // not a page. Bad input (1): a file that is not BVH, no three.js. Nothing is written.
  mocap::WriteFileAtomic(dir + "/notes.txt", "x");
  EXPECT_EQ(mocap_test::Run(mocap + dir + "/notes.txt -o " + dir + "/a.html --three " + three), 2);
  EXPECT_EQ(mocap_test::Run(mocap + dir + "/walk.bvh --label a --label b -o " + dir +
                            "/a.html --three " + three),
            2);
  EXPECT_EQ(mocap_test::Run(mocap + dir + "/walk.bvh -o " + dir + "/a.png --three " + three), 2);
  mocap::WriteFileAtomic(dir + "/broken.bvh", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0\n");
  EXPECT_EQ(
      mocap_test::Run(mocap + dir + "/broken.bvh -o " + dir + "/a.html --three " + three, &out), 1);
  EXPECT_NE(out.find("broken.bvh:4:"), std::string::npos) << out;
  EXPECT_EQ(mocap_test::Run(
                mocap + dir + "/walk.bvh -o " + dir + "/a.html --three " + dir + "/none", &out),
            1);
  EXPECT_NE(out.find("not three.js's package folder"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir + "/a.html"));
}

}  // namespace
