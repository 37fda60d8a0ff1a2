// FBX, glTF and COLLADA input through assimp (ImportScene, ReadMotionFile): a glTF the project
// writes reads back as the BVH it came from (world positions by forward kinematics, both sides),
// real characters' own animations read as the test's own glTF evaluator poses them, and bad
// input is refused with the file named.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/fk.h"
#include "mocap/gltf.h"
#include "mocap/scene.h"
#include "support/gltf_eval.h"
#include "support/test_support.h"

namespace {

using Eigen::Vector3d;

mocap::WorldPose Pose(const mocap::BvhDocument& doc, mocap::Skeleton* s) {
  mocap::Motion m;
  mocap::ToSkeletonMotion(doc, s, &m);
  return mocap::ForwardKinematics(*s, m);
}

// The largest distance, over frames and joints of the same name, between two clips' world
// positions; `scale` multiplies the first's.
double WorstDistance(const mocap::BvhDocument& a, double scale, const mocap::BvhDocument& b) {
  mocap::Skeleton sa, sb;
  const auto pa = Pose(a, &sa), pb = Pose(b, &sb);
  EXPECT_EQ(pa.num_frames, pb.num_frames);
  double worst = 0;
  int matched = 0;
  for (int j = 0; j < sa.num_joints(); ++j) {
    const int k = sb.Find(sa.names[j]);
    if (k < 0) continue;
    ++matched;
    for (int f = 0; f < std::min(pa.num_frames, pb.num_frames); ++f)
      worst = std::max(worst, (scale * pa.position(f, j) - pb.position(f, k)).norm());
  }
  EXPECT_EQ(matched, sa.num_joints()) << "every joint comes back by name";
  return worst;
}

// One clip of each corpus family (the first file of each folder), and a Bandai-Namco clip.
std::vector<std::string> OnePerFamily() {
  std::vector<std::string> files;
  std::map<std::string, std::string> first;
  for (const auto& f : mocap_test::CorpusFiles()) {
    const std::string family = std::filesystem::path(f).parent_path().filename().string();
    if (!first.count(family)) first[family] = f;
  }
  for (const auto& [family, f] : first) files.push_back(f);
  if (!mocap_test::BandaiDir().empty())
    files.push_back(mocap_test::BandaiDir() + "/dataset-2_walk_normal_001.bvh");
  return files;
}

TEST(SceneImport, AGltfTheProjectWritesReadsBackAsItsBvh) {
  // Issue 15's target: the world positions within 0.1 mm, frame rate and frame count kept.
  const auto files = OnePerFamily();
  if (files.empty()) GTEST_SKIP() << "no corpus or Bandai-Namco data; see ../shared/data/README.md";
  const std::string dir = mocap_test::TempDir("scene_roundtrip");
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    mocap::BvhReadOptions ro;
    ro.require_frames = true;
    mocap::BvhDocument bvh;
    try {
      bvh = mocap::ReadBvhFile(f, ro);
    } catch (const mocap::Error&) {
      continue;  // the corpus keeps a few files no exporter could write
    }
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(bvh, &s, &m);
    mocap::GltfOptions go;
    go.units_to_metres = mocap::GuessUnitsToMetres(s);
    for (const std::string ext : {".glb", ".gltf"}) {
      const std::string out = dir + "/" + std::filesystem::path(f).stem().string() + ext;
      mocap::ExportGltfFile(out, s, {{"clip", m}}, go);
      mocap::SceneImportReport report;
      const mocap::BvhDocument back = mocap::ImportScene(out, {}, &report);
      EXPECT_EQ(report.animation, "clip");
      EXPECT_NEAR(back.frame_time, bvh.frame_time, 1e-9 + 1e-3 * bvh.frame_time);
      EXPECT_EQ(back.num_frames, bvh.num_frames);
      EXPECT_LT(WorstDistance(bvh, go.units_to_metres, back), 1e-4) << "metres";
    }
  }
}

TEST(SceneImport, RealCharactersAnimationsReadAsTheirNodesPoseThem) {
  // Third-party files (Blender, COLLADA2GLTF and FBX2glTF exports; RobotExpressive names mesh
  // nodes like its joints, "Torso" twice): every skin joint's world
  // position at each key of each animation, as assimp reads it into the document, against the
  // test's own glTF evaluator (node tree, keys, the Z_UP and +90-degree roots included).
  const std::string chars = mocap_test::SharedDataDir() + "/characters";
  if (mocap_test::SharedDataDir().empty() || !std::filesystem::exists(chars + "/Mannequiny.glb"))
    GTEST_SKIP() << "../shared/data/characters not found";
  for (const std::string name :
       {"Mannequiny", "CesiumMan", "RiggedFigure", "RobotExpressive", "Fox"}) {
    SCOPED_TRACE(name);
    const std::string path = chars + "/" + name + ".glb";
    const mocap_test::Glb g = mocap_test::LoadGlb(path);
    const int anims = static_cast<int>(g.doc["animations"].size());
    for (int a = 0; a < std::min(anims, 3); ++a) {
      mocap::SceneImportOptions so;
      so.animation = std::to_string(a);
      mocap::SceneImportReport report;
      const mocap::BvhDocument doc = mocap::ImportScene(path, so, &report);
      // The keys of the animation's first sampler, at the document's frames (which start at the
      // first key).
      const auto times =
          mocap_test::Floats(g, g.doc["animations"][a]["samplers"][0]["input"].get<int>());
      mocap::Skeleton s;
      const auto pose = Pose(doc, &s);
      double worst = 0;
      int checked = 0;
      for (std::size_t k = 0; k < times.size(); ++k) {
        const int f = static_cast<int>(std::lround((times[k] - times[0]) / doc.frame_time));
        if (std::abs(f * doc.frame_time - (times[k] - times[0])) > 1e-4 || f >= pose.num_frames)
          continue;  // a key between the document's frames
        const auto world = mocap_test::NodeWorld(g, a, static_cast<int>(k));
        for (int j = 0; j < s.num_joints(); ++j) {
          const int node = mocap_test::NodeNamed(g, s.names[j]);
          if (node < 0) continue;
          worst = std::max(worst, (world[node].translation() - pose.position(f, j)).norm());
          ++checked;
        }
      }
      EXPECT_GT(checked, 0);
      // Fox is in centimetre-like units, the others in metres: 1e-5 of a metre is float32 keys.
      EXPECT_LT(worst, name == std::string("Fox") ? 1e-3 : 1e-5) << "world units";
      std::cout << name << " animation " << a << " (" << report.animation << "): " << checked
                << " joint positions, worst " << worst << " world units\n";
    }
  }
}

TEST(SceneImport, BadFilesAreRefusedWithTheFileNamed) {
  const std::string dir = mocap_test::TempDir("scene_bad");
  EXPECT_THROW(mocap::ImportScene(dir + "/missing.fbx"), mocap::IoError);
  const std::string junk = dir + "/junk.fbx";
  std::ofstream(junk) << "this is no FBX file at all\n";
  try {
    mocap::ImportScene(junk);
    ADD_FAILURE() << "junk was read";
  } catch (const mocap::Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(junk + ": ", 0), 0u) << e.what();
  }
  // An animation the file does not have: the ones it has are listed.
  mocap::Skeleton s;
  s.Add("Hips", -1, Vector3d(0, 1, 0));
  s.Add("Head", 0, Vector3d(0, 0.5, 0));
  mocap::Motion m = mocap::Motion::Zero(3, 2, 1.0 / 30);
  for (int f = 0; f < 3; ++f)
    m.translation(f, 0) = Vector3d(0.1 * f, 1, 0), m.translation(f, 1) = s.offsets[1];
  const std::string glb = dir + "/two.glb";
  mocap::ExportGltfFile(glb, s, {{"walk", m}});
  mocap::SceneImportOptions so;
  so.animation = "run";
  try {
    mocap::ImportScene(glb, so);
    ADD_FAILURE() << "a missing animation was read";
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("0 \"walk\""), std::string::npos) << e.what();
  }
  // ReadMotionFile: a .bvh stays a BVH (and a glTF named .bvh is refused as BVH does).
  std::filesystem::copy_file(glb, dir + "/glb_in_disguise.bvh",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_THROW(mocap::ReadMotionFile(dir + "/glb_in_disguise.bvh"), mocap::ParseError);
  EXPECT_EQ(mocap::ReadMotionFile(glb).num_frames, 3);
}

TEST(SceneImport, CommandsTakeAGlbClip) {
  const auto bandai = mocap_test::BandaiDir();
  MOCAP_REQUIRE_DATA(bandai, "Bandai-Namco clips");
  const std::string dir = mocap_test::TempDir("scene_cli");
  const std::string bin = mocap_test::MocapBinary();
  const std::string bvh = bandai + "/dataset-2_walk_normal_001.bvh";
  std::string out;
  ASSERT_EQ(mocap_test::Run(bin + " convert " + bvh + " -o " + dir + "/walk.glb -q", &out), 0)
      << out;
  // Retargeted from the .glb and from the .bvh: the same canonical motion (the glb is in
  // metres, float32; the canonical skeleton's positions agree to 0.1 mm).
  ASSERT_EQ(mocap_test::Run(bin + " retarget " + dir + "/walk.glb " + dir + "/a.bvh -q", &out), 0)
      << out;
  ASSERT_EQ(mocap_test::Run(bin + " retarget " + bvh + " " + dir + "/b.bvh -q", &out), 0) << out;
  EXPECT_LT(
      WorstDistance(mocap::ReadBvhFile(dir + "/a.bvh"), 1.0, mocap::ReadBvhFile(dir + "/b.bvh")),
      1e-4);
  ASSERT_EQ(mocap_test::Run(bin + " info " + dir + "/walk.glb", &out), 0) << out;
  EXPECT_NE(out.find("joints"), std::string::npos) << out;
}

TEST(SceneImport, AnAnimationOfAFileOfSeveralIsChosenAfterAHash) {
  // Mannequiny holds 10 animations. FILE#INDEX and FILE#NAME read the one asked for, as
  // SceneImportOptions::animation does (which the test above checks against the test's own glTF
  // evaluator); every command takes such a path, and `info` says which animation it read.
  const std::string chars = mocap_test::SharedDataDir() + "/characters";
  if (mocap_test::SharedDataDir().empty() || !std::filesystem::exists(chars + "/Mannequiny.glb"))
    GTEST_SKIP() << "../shared/data/characters not found";
  const std::string file = chars + "/Mannequiny.glb";
  mocap::SceneImportOptions so;
  so.animation = "5";
  mocap::SceneImportReport by_option;
  const auto want = mocap::ImportScene(file, so, &by_option);
  ASSERT_EQ(by_option.animations.size(), 10u);
  const std::string name = by_option.animation;
  EXPECT_NE(name, by_option.animations[0]);
  for (const std::string& path : {file + "#5", file + "#" + name}) {
    SCOPED_TRACE(path);
    mocap::SceneImportReport r;
    const auto got = mocap::ReadMotionFile(path, {}, &r);
    EXPECT_EQ(r.animation, name);
    EXPECT_EQ(got.num_frames, want.num_frames);
    EXPECT_EQ(got.values, want.values);
  }
  // Without a hash: the first animation, as before.
  mocap::SceneImportReport first;
  mocap::ReadMotionFile(file, {}, &first);
  EXPECT_EQ(first.animation, by_option.animations[0]);
  // Two different animations asked for at once are refused.
  EXPECT_THROW(mocap::ImportScene(file + "#5",
                                  [] {
                                    mocap::SceneImportOptions o;
                                    o.animation = "2";
                                    return o;
                                  }()),
               mocap::UsageError);

  const std::string bin = mocap_test::MocapBinary();
  std::string out;
  ASSERT_EQ(mocap_test::Run(bin + " info --json '" + file + "#" + name + "'", &out, false), 0)
      << out;
  const auto j = nlohmann::json::parse(out).at(0);
  EXPECT_EQ(j.at("animation"), name);
  EXPECT_EQ(j.at("animations").size(), 10u);
  EXPECT_EQ(j.at("frames"), want.num_frames);
  ASSERT_EQ(mocap_test::Run(bin + " info '" + file + "'", &out), 0) << out;
  EXPECT_NE(out.find("index 0 of the 10 in this glTF file; another: FILE#NAME or FILE#INDEX"),
            std::string::npos)
      << out;
  // `windows` takes two animations of one file as two clips.
  const std::string dir = mocap_test::TempDir("scene_hash");
  std::filesystem::remove_all(dir + "/w");
  ASSERT_EQ(mocap_test::Run(bin + " windows '" + file + "#5' '" + file + "#0' -o " + dir +
                                "/w --window 8 --stride 4 --split 50/50/0 -q",
                            &out),
            0)
      << out;
  std::ifstream manifest(dir + "/w/manifest.json");
  const auto clips = nlohmann::json::parse(manifest).at("clips");
  ASSERT_EQ(clips.size(), 2u);
  std::map<std::string, int> frames;
  for (const auto& c : clips) frames[c.at("file").get<std::string>()] = c.at("frames");
  EXPECT_EQ(frames[file + "#5"], want.num_frames);
  EXPECT_EQ(frames[file + "#0"], mocap::ImportScene(file).num_frames);
  // An animation the file lacks: a failed file, and the message lists those it has.
  EXPECT_EQ(mocap_test::Run(bin + " info '" + file + "#nosuch'", &out), 1) << out;
  EXPECT_NE(out.find("no animation 'nosuch'"), std::string::npos) << out;
  EXPECT_NE(out.find("5 \"" + name + "\""), std::string::npos) << out;
}

}  // namespace
