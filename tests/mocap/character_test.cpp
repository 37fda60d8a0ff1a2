// Animating a user's skinned glTF character (GltfCharacter, `mocap convert --onto`). The
// written files are read back here by a small glTF evaluator of the test's own (the chunks, the
// accessors, the animation's keys, the node tree), never by the code under test, and judged
// against the canonical motion's forward kinematics, the input file's own bytes, and the real
// characters of ../shared/data/characters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/character.h"
#include "mocap/error.h"
#include "mocap/fk.h"
#include "mocap/gltf.h"
#include "mocap/io.h"
#include "mocap/retarget.h"
#include "mocap/synth.h"
#include "support/gltf_eval.h"
#include "support/test_support.h"

namespace {

using Eigen::Affine3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using json = nlohmann::json;
using mocap_test::Floats;
using mocap_test::Glb;
using mocap_test::LoadGlb;
using mocap_test::NodeNamed;
using mocap_test::NodeWorld;
using mocap_test::ParseGlb;

// ---- motions and characters ----

mocap::Motion CanonicalWalk(int frames = 45) {
  mocap::SynthOptions o;
  o.frames = frames;
  return mocap::SynthesizeClip("walk", "proud", 1, o).motion;
}

// A character the project makes itself: `skeleton` in its rest pose as a skinned .glb (the
// tapered-box body), with one animation of its own.
std::string MakeCharacter(const std::string& path, const mocap::Skeleton& skeleton,
                          const Quaterniond& orientation = Quaterniond::Identity()) {
  mocap::Motion rest = mocap::Motion::Zero(2, skeleton.num_joints(), 1.0 / 30);
  for (int f = 0; f < 2; ++f)
    for (int j = 0; j < skeleton.num_joints(); ++j) rest.translation(f, j) = skeleton.offsets[j];
  mocap::GltfOptions o;
  o.orientation = orientation;
  mocap::ExportGltfFile(path, skeleton, {{"its own", rest}}, o);
  return path;
}

// The joint map that names every mocap21 joint by its own name.
mocap::JointMap Mocap21Map() { return mocap::PresetJointMap("mocap21", mocap::Mocap21Skeleton()); }

double AngleDeg(const Vector3d& a, const Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / 3.14159265358979323846;
}

TEST(Character, TheCanonicalFigureAsACharacterPlaysTheMotionBack) {
  // A glTF of mocap21 itself: every joint's world position at every key is the canonical
  // motion's own forward kinematics (metres, float32 keys).
  const std::string dir = mocap_test::TempDir("character_canonical");
  const std::string in = MakeCharacter(dir + "/figure.glb", mocap::Mocap21Skeleton());
  const mocap::GltfCharacter character = mocap::GltfCharacter::Read(in);
  EXPECT_EQ(character.map().preset, "mocap21");
  const mocap::Motion walk = CanonicalWalk();
  std::vector<mocap::CharacterReport> reports;
  character.AnimateToFile({{"walk", walk}}, dir + "/out.glb", &reports);
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(reports[0].animation, "walk");
  EXPECT_EQ(reports[0].animation_index, 1);
  EXPECT_EQ(reports[0].root_carrier, "Hips");
  EXPECT_TRUE(reports[0].kept.empty());

  const Glb g = LoadGlb(dir + "/out.glb");
  ASSERT_EQ(g.doc["animations"].size(), 2u);
  EXPECT_EQ(g.doc["animations"][1]["name"], "walk");
  const std::vector<float> times =
      Floats(g, g.doc["animations"][1]["samplers"][0]["input"].get<int>());
  ASSERT_EQ(static_cast<int>(times.size()), walk.num_frames);
  EXPECT_NEAR(times.back(), (walk.num_frames - 1) * walk.frame_time, 1e-6);
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  const mocap::WorldPose want = mocap::ForwardKinematics(sk, walk);
  double worst = 0;
  for (int f = 0; f < walk.num_frames; ++f) {
    const auto world = NodeWorld(g, 1, f);
    for (int j = 0; j < sk.num_joints(); ++j) {
      const int node = NodeNamed(g, sk.names[j]);
      ASSERT_GE(node, 0) << sk.names[j];
      worst = std::max(worst, (world[node].translation() - want.position(f, j)).norm());
    }
  }
  EXPECT_LT(worst, 1e-4 * 1.7) << "metres: 1e-4 of the figure's height";
}

TEST(Character, EverythingButTheNewAnimationKeepsItsBytes) {
  // The input's JSON entries and binary bytes are all in the output, unchanged and in place;
  // only buffer 0's length and the appended views, accessors and animation are new.
  const std::string dir = mocap_test::TempDir("character_bytes");
  std::vector<std::pair<std::string, std::string>> cases = {
      {MakeCharacter(dir + "/figure.glb", mocap::Mocap21Skeleton()), ""}};
  const std::string chars =
      mocap_test::SharedDataDir().empty() ? "" : mocap_test::SharedDataDir() + "/characters";
  if (!chars.empty() && std::filesystem::exists(chars + "/Mannequiny.glb")) {
    cases.push_back({chars + "/Mannequiny.glb", ""});
    cases.push_back({chars + "/CesiumMan.glb", "cesium-man.json"});
    cases.push_back({chars + "/RiggedFigure.glb", "rigged-figure.json"});
    cases.push_back({chars + "/RobotExpressive.glb", "robot-expressive.json"});
  }
  for (const auto& [path, map] : cases) {
    SCOPED_TRACE(path);
    mocap::CharacterOptions co;
    if (!map.empty())
      co.map = mocap::LoadJointMap(mocap_test::SourceDir() + "/samples/maps/" + map);
    const mocap::GltfCharacter character = mocap::GltfCharacter::Read(path, co);
    const std::string out = dir + "/out.glb";
    character.AnimateToFile({{"walk", CanonicalWalk(20)}, {"walk", CanonicalWalk(10)}}, out);
    const Glb a = LoadGlb(path), b = LoadGlb(out);
    ASSERT_GE(b.bin.size(), a.bin.size());
    EXPECT_EQ(b.bin.substr(0, a.bin.size()), a.bin) << "the input's binary chunk is a prefix";
    for (auto it = a.doc.begin(); it != a.doc.end(); ++it) {
      const std::string key = it.key();
      if (key == "accessors" || key == "bufferViews" || key == "animations") {
        ASSERT_GE(b.doc[key].size(), it.value().size()) << key;
        for (std::size_t i = 0; i < it.value().size(); ++i)
          EXPECT_EQ(b.doc[key][i], it.value()[i]) << key << "[" << i << "]";
      } else if (key == "buffers") {
        json x = it.value(), y = b.doc[key];
        x[0].erase("byteLength");
        y[0].erase("byteLength");
        EXPECT_EQ(x, y);
      } else {
        EXPECT_EQ(b.doc[key], it.value()) << key;
      }
    }
    const std::size_t n_anims = a.doc.value("animations", json::array()).size();
    ASSERT_EQ(b.doc["animations"].size(), n_anims + 2);
    EXPECT_EQ(b.doc["animations"][n_anims]["name"], "walk");
    EXPECT_EQ(b.doc["animations"][n_anims + 1]["name"], "walk 2") << "names are made unique";
    EXPECT_EQ(b.doc["buffers"][0]["byteLength"].get<std::size_t>(), b.bin.size());
  }
}

// Bone directions of the character (world, at each key) against the canonical motion's, for
// the limb bones the map names at both ends. Returns {mean, worst} in degrees.
std::pair<double, double> LimbDirectionError(const Glb& g, int anim, const mocap::JointMap& map,
                                             const mocap::Motion& canonical) {
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  const mocap::WorldPose want = mocap::ForwardKinematics(sk, canonical);
  const std::vector<std::pair<int, int>> bones = {{6, 7},   {7, 8},   {10, 11}, {11, 12},
                                                  {13, 14}, {14, 15}, {17, 18}, {18, 19}};
  double sum = 0, worst = 0;
  int n = 0;
  for (int f = 0; f < canonical.num_frames; ++f) {
    const auto world = NodeWorld(g, anim, f);
    for (const auto& [a, b] : bones) {
      const int na = NodeNamed(g, map.source[a]), nb = NodeNamed(g, map.source[b]);
      if (na < 0 || nb < 0) continue;
      const double e = AngleDeg(world[nb].translation() - world[na].translation(),
                                want.position(f, b) - want.position(f, a));
      sum += e;
      worst = std::max(worst, e);
      ++n;
    }
  }
  EXPECT_GT(n, 0);
  return {n ? sum / n : 0.0, worst};
}

TEST(Character, RealCharactersFollowTheMotionsLimbs) {
  // Four real humanoids (19 to 45 joints; detected or mapped): every limb bone points where the
  // canonical bone points (issue target: 2 degrees mean, 5 worst), and the body travels.
  const std::string data = mocap_test::SharedDataDir();
  MOCAP_REQUIRE_DATA(data, "shared data");
  const std::string chars = data + "/characters";
  if (!std::filesystem::exists(chars + "/Mannequiny.glb"))
    GTEST_SKIP() << chars << " not found; see ../shared/data/characters/README.md";
  const std::string dir = mocap_test::TempDir("character_real");
  // A real walk when the Bandai-Namco clips are here, else the synthetic one.
  mocap::Motion walk = CanonicalWalk(45);
  if (!mocap_test::BandaiDir().empty()) {
    mocap::Skeleton s;
    mocap::Motion m;
    mocap::ToSkeletonMotion(
        mocap::ReadBvhFile(mocap_test::BandaiDir() + "/dataset-2_walk_normal_001.bvh"), &s, &m);
    walk = mocap::Retarget(s, m);
  }
  for (const auto& [name, map] : std::vector<std::pair<std::string, std::string>>{
           {"Mannequiny", ""},
           {"CesiumMan", "cesium-man.json"},
           {"RiggedFigure", "rigged-figure.json"},
           {"RobotExpressive", "robot-expressive.json"}}) {
    SCOPED_TRACE(name);
    mocap::CharacterOptions co;
    if (!map.empty())
      co.map = mocap::LoadJointMap(mocap_test::SourceDir() + "/samples/maps/" + map);
    const mocap::GltfCharacter character =
        mocap::GltfCharacter::Read(chars + "/" + name + ".glb", co);
    std::vector<mocap::CharacterReport> rep;
    const std::string out = dir + "/" + name + ".glb";
    character.AnimateToFile({{"walk", walk}}, out, &rep);
    const Glb g = LoadGlb(out);
    const int anim = rep[0].animation_index;
    const auto [mean, worst] = LimbDirectionError(g, anim, character.map(), walk);
    // Measured: 4e-6 degrees mean, 2e-5 worst (float32 keys); the issue asks 2 and 5.
    EXPECT_LT(mean, 0.01) << "degrees";
    EXPECT_LT(worst, 0.05) << "degrees";
    // Feet on the canonical motion's contact frames (its foot or toe joint within 3 cm of its
    // floor and moving under 1 cm a frame): the lower of the character's ankle and toe above
    // its own rest height, which is where the character's mesh stands on the ground.
    {
      const mocap::WorldPose cw = mocap::ForwardKinematics(mocap::Mocap21Skeleton(), walk);
      const auto rest = NodeWorld(g, -1, 0);
      double foot_worst = 0, foot_sum = 0;
      int contacts = 0;
      for (int f = 1; f < walk.num_frames; ++f) {
        const auto w = NodeWorld(g, anim, f);
        for (const auto& [foot, toe] : {std::pair{15, 16}, std::pair{19, 20}}) {
          bool contact = false;
          for (int c : {foot, toe}) {
            const Vector3d d = cw.position(f, c) - cw.position(f - 1, c);
            contact |= cw.position(f, c).y() < 0.03 && Vector3d(d.x(), 0, d.z()).norm() < 0.01;
          }
          if (!contact) continue;
          double lift = std::numeric_limits<double>::infinity();
          for (int c : {foot, toe}) {
            const int node = NodeNamed(g, character.map().source[c]);
            if (node >= 0)
              lift = std::min(lift, (w[node].translation().y() - rest[node].translation().y()) /
                                        rep[0].root_scale);
          }
          foot_worst = std::max(foot_worst, std::abs(lift));
          foot_sum += std::abs(lift);
          ++contacts;
        }
      }
      // Measured: 0.16 to 0.61 cm mean, 0.53 to 1.49 worst (before the body was raised or
      // lowered: 0.5 to 8.7 mean, 0.8 to 10 worst; the issue asks 1 cm).
      EXPECT_GT(contacts, 0);
      EXPECT_LT(foot_sum / std::max(contacts, 1), 0.008) << "metres, mean";
      EXPECT_LT(foot_worst, 0.02) << "metres, worst";
      std::cout << name << ": on " << contacts << " contact frames the foot is "
                << 100 * foot_sum / std::max(contacts, 1) << " cm (mean), " << 100 * foot_worst
                << " cm (worst) from its rest height, canonical centimetres\n";
    }
    // The hips travel forward with the walk, scaled by the character's legs.
    const int hips = NodeNamed(g, character.map().source[0]);
    const Vector3d p0 = NodeWorld(g, anim, 0)[hips].translation();
    const Vector3d p1 = NodeWorld(g, anim, walk.num_frames - 1)[hips].translation();
    const mocap::WorldPose cw = mocap::ForwardKinematics(mocap::Mocap21Skeleton(), walk);
    const double travel = (cw.position(walk.num_frames - 1, 0) - cw.position(0, 0)).norm();
    EXPECT_NEAR((p1 - p0).norm(), travel * rep[0].root_scale, 0.02 * travel * rep[0].root_scale);
    std::cout << name << ": limb bones mean " << mean << " deg, worst " << worst << "; root scale "
              << rep[0].root_scale << ", " << rep[0].driven.size() << " joints driven, "
              << rep[0].kept.size() << " at rest, " << rep[0].reparented.size()
              << " follow another joint\n";
  }
}

TEST(Character, RobotFeetHangingFromTheRootFollowTheShins) {
  // RobotExpressive's feet are children of its root bone, not of its shins: they must move
  // with the legs (held at their rest offset from the shin's end), not stand still.
  const std::string chars = mocap_test::SharedDataDir() + "/characters";
  if (mocap_test::SharedDataDir().empty() ||
      !std::filesystem::exists(chars + "/RobotExpressive.glb"))
    GTEST_SKIP() << "../shared/data/characters not found";
  mocap::CharacterOptions co;
  co.map = mocap::LoadJointMap(mocap_test::SourceDir() + "/samples/maps/robot-expressive.json");
  const mocap::GltfCharacter character =
      mocap::GltfCharacter::Read(chars + "/RobotExpressive.glb", co);
  std::vector<mocap::CharacterReport> rep;
  const Glb g = ParseGlb(character.Animate({{"walk", CanonicalWalk(30)}}, &rep));
  ASSERT_EQ(rep[0].reparented.size(), 2u);
  EXPECT_NE(rep[0].reparented[0].find("Foot.L follows LowerLeg.L"), std::string::npos)
      << rep[0].reparented[0];
  const int anim = rep[0].animation_index, foot = NodeNamed(g, "Foot.L"),
            shin = NodeNamed(g, "LowerLeg.L");
  const auto rest = NodeWorld(g, -1, 0);
  const Vector3d rest_off =
      rest[shin].rotation().transpose() * (rest[foot].translation() - rest[shin].translation());
  double worst = 0, moved = 0;
  for (int f = 0; f < 30; ++f) {
    const auto w = NodeWorld(g, anim, f);
    const Vector3d off =
        w[shin].rotation().transpose() * (w[foot].translation() - w[shin].translation());
    worst = std::max(worst, (off - rest_off).norm());
    moved = std::max(moved, (w[foot].translation() - rest[foot].translation()).norm());
  }
  EXPECT_LT(worst, 1e-4 * rep[0].height) << "the foot keeps its place below the shin";
  EXPECT_GT(moved, 0.1 * rep[0].height) << "the foot walks";
}

TEST(Character, AFigureLyingDownIsRefusedUnlessAMapSaysSo) {
  const std::string dir = mocap_test::TempDir("character_lying");
  // mocap21 turned onto its back: its names fit, its body runs along Z, not up.
  const std::string in =
      MakeCharacter(dir + "/lying.glb", mocap::Mocap21Skeleton(),
                    Quaterniond(Eigen::AngleAxisd(-1.5707963267948966, Vector3d::UnitX())));
  try {
    mocap::GltfCharacter::Read(in);
    FAIL() << "a lying figure was accepted";
  } catch (const mocap::SkeletonError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(in), std::string::npos) << m;
    EXPECT_NE(m.find("not a standing humanoid"), std::string::npos) << m;
    EXPECT_NE(m.find("90 degrees"), std::string::npos) << m;
  }
  mocap::CharacterOptions co;
  co.map = Mocap21Map();
  EXPECT_NO_THROW(mocap::GltfCharacter::Read(in, co));
}

TEST(Character, TheFoxIsRefusedWithItsFileNamed) {
  const std::string fox = mocap_test::SharedDataDir() + "/characters/Fox.glb";
  if (mocap_test::SharedDataDir().empty() || !std::filesystem::exists(fox))
    GTEST_SKIP() << "../shared/data/characters not found";
  try {
    mocap::GltfCharacter::Read(fox);
    FAIL() << "the fox was taken for a humanoid";
  } catch (const mocap::SkeletonError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(fox + ": ", 0), 0u) << m;
    EXPECT_NE(m.find("--onto-map"), std::string::npos) << m;
  }
}

TEST(Character, BadFilesAreRefusedWithWhereAndWhy) {
  const std::string dir = mocap_test::TempDir("character_bad");
  const auto refused = [&](const std::string& name, const std::string& bytes,
                           const std::string& says) {
    const std::string path = dir + "/" + name;
    std::ofstream(path, std::ios::binary) << bytes;
    try {
      mocap::GltfCharacter::Read(path);
      ADD_FAILURE() << name << " was read";
    } catch (const mocap::Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(path, 0), 0u) << m;
      EXPECT_NE(m.find(says), std::string::npos) << name << ": " << m;
    }
  };
  refused("a.glb", "HIERARCHY\nROOT Hips\n", "neither binary glTF");
  refused("b.glb", "{\"asset\":{\"version\":\"2.0\"}}", "no skin");
  const std::string good =
      mocap::ReadFileToString(MakeCharacter(dir + "/figure.glb", mocap::Mocap21Skeleton()));
  refused("c.glb", good.substr(0, good.size() / 2), "truncated");
  // A JSON chunk that is not JSON: a parse error at its line and column.
  std::string broken = good;
  broken[20] = '[';
  broken[21] = '}';
  refused("d.glb", broken, ":1:2:");
  // A file with no skin.
  json doc = ParseGlb(good).doc;
  doc.erase("skins");
  for (auto& node : doc["nodes"]) node.erase("skin");
  std::string text = doc.dump();
  while (text.size() % 4) text += ' ';
  std::string noskin = "glTF";
  const auto put = [](std::string* s, std::uint32_t v) {
    s->append(reinterpret_cast<char*>(&v), 4);
  };
  put(&noskin, 2);
  put(&noskin, static_cast<std::uint32_t>(20 + text.size()));
  put(&noskin, static_cast<std::uint32_t>(text.size()));
  noskin += "JSON";
  noskin += text;
  refused("e.glb", noskin, "no skin");
}

// Standard base64 of `bytes` (RFC 4648), written here for the data URIs of the test files.
std::string Base64(const std::string& bytes) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 2]);
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? abc[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? abc[v & 63] : '=';
  }
  return out;
}

// A .gltf character (JSON, its buffer in a file beside it or in a data URI, its images in files)
// is read as the .glb it was unpacked from: the same character, and the same bytes written.
TEST(Character, GltfJsonCharactersAreReadAsTheirGlb) {
  const std::string dir = mocap_test::TempDir("character_gltf");
  std::vector<std::pair<std::string, std::string>> cases = {
      {MakeCharacter(dir + "/figure.glb", mocap::Mocap21Skeleton()), ""}};
  const std::string chars =
      mocap_test::SharedDataDir().empty() ? "" : mocap_test::SharedDataDir() + "/characters";
  if (!chars.empty() && std::filesystem::exists(chars + "/CesiumMan.glb"))
    cases.push_back({chars + "/CesiumMan.glb", "cesium-man.json"});
  else
    std::cout << "[ NOTE ] ../shared/data/characters not found: the textured case is skipped\n";
  for (const auto& [path, map] : cases) {
    SCOPED_TRACE(path);
    mocap::CharacterOptions co;
    if (!map.empty())
      co.map = mocap::LoadJointMap(mocap_test::SourceDir() + "/samples/maps/" + map);
    const std::vector<mocap::GltfClip> clips = {{"walk", CanonicalWalk(20)}};
    const std::string want = mocap::GltfCharacter::Read(path, co).Animate(clips);
    // Unpacked by hand: the JSON, and buffer 0's bytes in a file whose name needs escaping.
    const Glb glb = LoadGlb(path);
    // The JSON in its own key order, as a user's unpacking tool would keep it.
    const std::string bytes = mocap::ReadFileToString(path);
    const auto ordered =
        nlohmann::ordered_json::parse(bytes.substr(20, mocap_test::U32(bytes, 12)));
    const std::size_t length = glb.doc["buffers"][0]["byteLength"].get<std::size_t>();
    ASSERT_EQ(glb.doc["buffers"].size(), 1u);
    std::ofstream(dir + "/the buffer.bin", std::ios::binary) << glb.bin.substr(0, length);
    auto file = ordered;
    file["buffers"][0]["uri"] = "the%20buffer.bin";
    std::ofstream(dir + "/figure.gltf") << file.dump(2);
    const mocap::GltfCharacter from_file = mocap::GltfCharacter::Read(dir + "/figure.gltf", co);
    EXPECT_EQ(from_file.skeleton().num_joints(),
              mocap::GltfCharacter::Read(path, co).skeleton().num_joints());
    // (Compared as a flag: the bytes of a character are too many to print.)
    EXPECT_TRUE(from_file.Animate(clips) == want) << "a buffer in a file beside it";
    auto inline_doc = ordered;
    inline_doc["buffers"][0]["uri"] =
        "data:application/octet-stream;base64," + Base64(glb.bin.substr(0, length));
    std::ofstream(dir + "/inline.gltf") << inline_doc.dump();
    EXPECT_TRUE(mocap::GltfCharacter::Read(dir + "/inline.gltf", co).Animate(clips) == want)
        << "a buffer in a data URI";
    // Images in files: each comes into the .glb's buffer under a view of its own, with its type.
    if (!glb.doc.contains("images")) continue;
    auto images = ordered;
    images["buffers"][0]["uri"] = "the%20buffer.bin";
    std::vector<std::string> pictures, types;
    for (std::size_t i = 0; i < images["images"].size(); ++i) {
      const json& view = glb.doc["bufferViews"][glb.doc["images"][i]["bufferView"].get<int>()];
      pictures.push_back(glb.bin.substr(view.value("byteOffset", std::size_t{0}),
                                        view["byteLength"].get<std::size_t>()));
      const std::string type = glb.doc["images"][i]["mimeType"].get<std::string>();
      types.push_back(type);
      const std::string name =
          "image " + std::to_string(i) + (type == "image/jpeg" ? ".JPG" : ".png");
      std::ofstream(dir + "/" + name, std::ios::binary) << pictures.back();
      images["images"][i] = {
          {"uri", "image%20" + std::to_string(i) + name.substr(name.size() - 4)}};
    }
    std::ofstream(dir + "/images.gltf") << images.dump();
    const Glb out = ParseGlb(mocap::GltfCharacter::Read(dir + "/images.gltf", co).Animate(clips));
    ASSERT_EQ(out.doc["images"].size(), pictures.size());
    for (std::size_t i = 0; i < pictures.size(); ++i) {
      const json& image = out.doc["images"][i];
      EXPECT_EQ(image["mimeType"], types[i]) << "from the file's extension";
      EXPECT_FALSE(image.contains("uri"));
      const json& view = out.doc["bufferViews"][image["bufferView"].get<int>()];
      EXPECT_TRUE(out.bin.substr(view["byteOffset"].get<std::size_t>(),
                                 view["byteLength"].get<std::size_t>()) == pictures[i])
          << "image " << i;
    }
    EXPECT_EQ(out.doc["buffers"].size(), 1u);
    EXPECT_EQ(out.doc["buffers"][0]["byteLength"].get<std::size_t>(), out.bin.size());
  }
  // What cannot be read says which reference and why.
  const auto refused = [&](const std::string& uri, const std::string& says) {
    json doc = LoadGlb(cases[0].first).doc;
    doc["buffers"][0]["uri"] = uri;
    std::ofstream(dir + "/bad.gltf") << doc.dump();
    try {
      mocap::GltfCharacter::Read(dir + "/bad.gltf");
      ADD_FAILURE() << uri << " was read";
    } catch (const mocap::Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind(dir + "/bad.gltf: buffers[0].uri", 0), 0u) << m;
      EXPECT_NE(m.find(says), std::string::npos) << m;
    }
  };
  refused("missing.bin", "missing.bin");
  refused("https://example.com/figure.bin", "only relative paths and data URIs");
  refused("data:application/octet-stream;base64,@@@@", "not base64");
  refused("data:application/octet-stream,plain", "not base64");
}

TEST(Character, ConvertOntoWritesTheCharacterOrNothing) {
  const std::string dir = mocap_test::TempDir("character_cli");
  const std::string in = MakeCharacter(dir + "/figure.glb", mocap::Mocap21Skeleton());
  // A walk as BVH on mocap21 (what `mocap retarget` writes).
  mocap::WriteBvhFile(mocap::FromSkeletonMotion(mocap::Mocap21Skeleton(), CanonicalWalk()),
                      dir + "/walk.bvh");
  std::string out;
  const std::string bin = mocap_test::MocapBinary();
  ASSERT_EQ(mocap_test::Run(bin + " convert " + dir + "/walk.bvh --onto " + in + " -o " + dir +
                                "/out.glb --animation stroll --json",
                            &out, false),
            0)
      << out;
  const json report = json::parse(out);
  EXPECT_EQ(report["character"]["map"], "mocap21");
  EXPECT_EQ(report["animations"][0]["name"], "stroll");
  const Glb g = LoadGlb(dir + "/out.glb");
  EXPECT_EQ(g.doc["animations"].back()["name"], "stroll");
  // Refused before anything is written: a map naming joints the character lacks, a .gltf
  // output, and a BVH-only option.
  std::ofstream(dir + "/bad_map.json") << R"({"joints": {"Hips": "pelvis"}})";
  for (const std::string& args : {" --onto-map " + dir + "/bad_map.json -o " + dir + "/x.glb",
                                  " -o " + dir + "/x.gltf", " --order XYZ -o " + dir + "/x.glb"}) {
    EXPECT_NE(mocap_test::Run(bin + " convert " + dir + "/walk.bvh --onto " + in + args, &out), 0)
        << args;
    EXPECT_FALSE(std::filesystem::exists(dir + "/x.glb")) << args;
    EXPECT_FALSE(std::filesystem::exists(dir + "/x.gltf")) << args;
  }
  EXPECT_NE(out.find("--onto"), std::string::npos) << out;
}

}  // namespace
