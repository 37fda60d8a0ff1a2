// Windows and data sets: labels, split, windows within clips, statistics, the folder on disk.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/npy.h"
#include "mocap/synth.h"
#include "mocap/windows.h"
#include "support/test_support.h"

namespace {

namespace fs = std::filesystem;
using mocap::Split;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Synthetic clips written as BVH: 2 contents x 2 styles x `takes`, `frames` frames each.
std::string SynthDir(const std::string& name, int takes, int frames) {
  const std::string dir = mocap_test::TempDir(name);
  mocap::SynthOptions o;
  o.takes = takes;
  o.frames = frames;
  o.contents = {"walk", "wave"};
  o.styles = {"sad", "proud"};
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  for (const auto& c : mocap::Synthesize(o))
    mocap::WriteBvhFile(mocap::FromSkeletonMotion(sk, c.motion), dir + "/" + c.name);
  return dir;
}

// ---- Labels ----------------------------------------------------------------------------

TEST(WindowsLabels, BuiltInRules) {
  auto l = mocap::ParseLabels("/data/dataset-2_walk-turn-left_exhausted_012.bvh");
  EXPECT_EQ(l.source, "bandai-namco");
  EXPECT_EQ(l.content, "walk-turn-left");
  EXPECT_EQ(l.style, "exhausted");
  EXPECT_EQ(l.take, "012");

  l = mocap::ParseLabels("samples/generated/synth_run_angry_003.bvh");
  EXPECT_EQ(l.source, "synth");
  EXPECT_EQ(l.content, "run");
  EXPECT_EQ(l.style, "angry");
  EXPECT_EQ(l.take, "003");

  l = mocap::ParseLabels("emilya/Simple Walk/Pride/Brian/SW_Pride_Brian_3.bvh");
  EXPECT_EQ(l.source, "emilya");
  EXPECT_EQ(l.content, "Simple Walk");
  EXPECT_EQ(l.style, "Pride");
  EXPECT_EQ(l.actor, "Brian");
  l = mocap::ParseLabels("e/Knocking on the Door/Panic Fear/Amelie/take.BVH");
  EXPECT_EQ(l.style, "Panic Fear");
  EXPECT_EQ(l.content, "Knocking on the Door");
  EXPECT_TRUE(mocap::IsSkippedDuplicate("e/Lift/Joy/Tom/Lift_Joy_Tom_1zyx.bvh"));
  EXPECT_FALSE(mocap::IsSkippedDuplicate("e/Lift/Joy/Tom/Lift_Joy_Tom_1.bvh"));

  l = mocap::ParseLabels("corpus/deep_motion_editing/data__xia_test__angry_13_000.bvh");
  EXPECT_EQ(l.source, "xia");
  EXPECT_EQ(l.style, "angry");
  EXPECT_EQ(l.content, "13");
  EXPECT_EQ(l.take, "000");

  l = mocap::ParseLabels("misc/01_01.bvh");
  EXPECT_FALSE(l.labelled());
  EXPECT_EQ(l.source, "");
}

TEST(WindowsLabels, UserPatterns) {
  mocap::LabelOptions o;
  o.pattern = "{content}_{style}_{take}";
  auto l = mocap::ParseLabels("x/walk_sad_3.bvh", o);
  EXPECT_EQ(l.source, "pattern");
  EXPECT_EQ(l.content, "walk");
  EXPECT_EQ(l.style, "sad");
  EXPECT_EQ(l.take, "3");
  // Fields take as little as they can; the last takes the rest.
  l = mocap::ParseLabels("x/a_b_c_d.bvh", o);
  EXPECT_EQ(l.content, "a");
  EXPECT_EQ(l.style, "b");
  EXPECT_EQ(l.take, "c_d");
  EXPECT_FALSE(mocap::ParseLabels("x/nounderscores.bvh", o).labelled());
  // Folders.
  o.pattern = "{content}/{style}/{actor}/{*}";
  l = mocap::ParseLabels("/root/Throw/Anger/Tom/take1.bvh", o);
  EXPECT_EQ(l.content, "Throw");
  EXPECT_EQ(l.style, "Anger");
  EXPECT_EQ(l.actor, "Tom");
  o.pattern = "style-{style}_{content}";
  l = mocap::ParseLabels("style-old_walk.bvh", o);
  EXPECT_EQ(l.style, "old");
  EXPECT_EQ(l.content, "walk");
  for (const char* bad :
       {"{content", "{colour}_{style}", "{take}", "{content}{style}", "a}b{style}"}) {
    o.pattern = bad;
    EXPECT_THROW(mocap::ParseLabels("a_b.bvh", o), mocap::UsageError) << bad;
  }
}

TEST(WindowsLabels, BandaiJsonLabelFileBesideTheClip) {
  const std::string root = mocap_test::TempDir("labels-json");
  fs::create_directories(root + "/cfg");
  fs::create_directories(root + "/data");
  std::ofstream(root + "/cfg/content_label.txt") << "dataset-2_walk\ndataset-2_run\ndataset-2_wave";
  std::ofstream(root + "/cfg/style_label.txt") << "dataset-2_active\ndataset-2_elderly\n";
  std::ofstream(root + "/data/clip7.json") << R"({"content": 1, "style": 1})";
  std::ofstream(root + "/data/clip8.json") << R"({"content": 9, "style": "proud"})";
  auto l = mocap::ParseLabels(root + "/data/clip7.bvh");
  EXPECT_EQ(l.source, "json");
  EXPECT_EQ(l.content, "run");
  EXPECT_EQ(l.style, "elderly");
  l = mocap::ParseLabels(root + "/data/clip8.bvh");
  EXPECT_EQ(l.content, "content9");  // index past the names
  EXPECT_EQ(l.style, "proud");
  mocap::LabelOptions no_json;
  no_json.json_labels = false;
  EXPECT_FALSE(mocap::ParseLabels(root + "/data/clip7.bvh", no_json).labelled());
}

TEST(WindowsLabels, RealBandaiJsonAgreesWithTheName) {
  const std::string dir = mocap_test::BandaiDir();
  MOCAP_REQUIRE_DATA(dir, "Bandai-Namco clips");
  const fs::path cfg = fs::path(dir).parent_path() / "cfg";
  std::error_code ec;
  if (!fs::is_directory(cfg, ec)) GTEST_SKIP() << "no cfg/ beside the Bandai data";
  // A renamed clip has only its JSON (indices into cfg/*.txt) to go by; the labels must be
  // those the file name gives.
  const std::string tmp = mocap_test::TempDir("bandai-json");
  fs::create_directories(tmp + "/cfg");
  fs::create_directories(tmp + "/data");
  for (const char* f : {"content_label.txt", "style_label.txt"})
    fs::copy_file(cfg / f, fs::path(tmp) / "cfg" / f);
  int k = 0;
  for (const char* name :
       {"dataset-2_walk_active_001", "dataset-2_raise-up-left-hand_youthful_010",
        "dataset-2_wave-both-hands_exhausted_005", "dataset-2_run_masculine_003"}) {
    const std::string renamed = tmp + "/data/clip" + std::to_string(k++);
    fs::copy_file(dir + "/" + name + ".json", renamed + ".json");
    const mocap::ClipLabels by_name = mocap::ParseLabels(dir + "/" + name + ".bvh");
    const mocap::ClipLabels by_json = mocap::ParseLabels(renamed + ".bvh");
    EXPECT_EQ(by_name.source, "bandai-namco");
    EXPECT_EQ(by_json.source, "json");
    EXPECT_EQ(by_json.content, by_name.content) << name;
    EXPECT_EQ(by_json.style, by_name.style) << name;
  }
}

// ---- Split -----------------------------------------------------------------------------

TEST(WindowsSplit, StratifiedDeterministicAndDisjoint) {
  // Strata of 5, 12, 3 and 30 clips.
  std::vector<std::pair<int, int>> keys;
  std::vector<std::string> names;
  const int sizes[4] = {5, 12, 3, 30};
  for (int s = 0; s < 4; ++s)
    for (int i = 0; i < sizes[s]; ++i) {
      keys.emplace_back(s, s % 2);
      names.push_back("clip_" + std::to_string(s) + "_" + std::to_string(i));
    }
  mocap::SplitOptions o;
  const auto a = mocap::SplitClips(keys, names, o);
  const auto b = mocap::SplitClips(keys, names, o);
  EXPECT_EQ(a, b);
  std::map<std::pair<int, int>, std::array<int, 3>> count;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_NE(a[i], Split::None);
    count[keys[i]][static_cast<int>(a[i])]++;
  }
  for (int s = 0; s < 4; ++s) {
    const auto& c = count[{s, s % 2}];
    EXPECT_EQ(c[0] + c[1] + c[2], sizes[s]);
    if (sizes[s] >= 5) {
      for (int k = 0; k < 3; ++k) EXPECT_GE(c[k], 1) << "stratum " << s << " split " << k;
    }
  }
  EXPECT_EQ(count[std::make_pair(3, 1)][0], 18);  // 60 / 20 / 20 of 30
  EXPECT_EQ(count[std::make_pair(3, 1)][1], 6);
  EXPECT_EQ(count[std::make_pair(0, 0)][0], 3);  // 5 -> 3 / 1 / 1
  // Another seed gives another split of the same sizes.
  mocap::SplitOptions o2;
  o2.seed = 99;
  const auto c2 = mocap::SplitClips(keys, names, o2);
  EXPECT_NE(a, c2);
  // The input order does not matter: the same clip gets the same split.
  std::vector<std::size_t> perm(keys.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = perm.size() - 1 - i;
  std::vector<std::pair<int, int>> pk;
  std::vector<std::string> pn;
  for (auto i : perm) pk.push_back(keys[i]), pn.push_back(names[i]);
  const auto p = mocap::SplitClips(pk, pn, o);
  for (std::size_t i = 0; i < perm.size(); ++i) EXPECT_EQ(p[i], a[perm[i]]);
}

// One clip per (content, style) pair, 16 contents x 15 styles: no stratum can give every split
// a clip. Before the fall-backs every clip went to train and test was empty.
TEST(WindowsSplit, OneTakePerPairFallsBackToContentStrata) {
  std::vector<std::pair<int, int>> keys;
  std::vector<std::string> names;
  for (int c = 0; c < 16; ++c)
    for (int s = 0; s < 15; ++s) {
      keys.emplace_back(c, s);
      names.push_back("c" + std::to_string(c) + "_s" + std::to_string(s) + "_001");
    }
  mocap::SplitOptions o;
  mocap::SplitReport r;
  const auto a = mocap::SplitClips(keys, names, o, &r);
  EXPECT_EQ(r.strata, 240);
  EXPECT_EQ(r.small_strata, 240);
  EXPECT_EQ(r.small_strata_clips, 240);
  EXPECT_EQ(r.content_groups, 16);
  EXPECT_EQ(r.content_clips, 240);
  EXPECT_EQ(r.plain_clips, 0);
  EXPECT_TRUE(r.empty.empty());
  // Every content's 15 clips cut 60/20/20: 9 / 3 / 3.
  std::map<int, std::array<int, 3>> per_content;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_NE(a[i], Split::None);
    per_content[keys[i].first][static_cast<int>(a[i])]++;
  }
  for (const auto& [c, n] : per_content) {
    EXPECT_EQ(n[0], 9) << "content " << c;
    EXPECT_EQ(n[1], 3) << "content " << c;
    EXPECT_EQ(n[2], 3) << "content " << c;
  }
  EXPECT_EQ(r.clips, (std::array<int, 3>{144, 48, 48}));
  EXPECT_NE(r.warning.find("240 of 240 (content, style) strata have too few clips"),
            std::string::npos)
      << r.warning;
  EXPECT_NE(r.warning.find("240 clips were split by content alone (16 contents)"),
            std::string::npos)
      << r.warning;
  // Deterministic and independent of the input order.
  EXPECT_EQ(mocap::SplitClips(keys, names, o), a);
  std::vector<std::pair<int, int>> rk(keys.rbegin(), keys.rend());
  std::vector<std::string> rn(names.rbegin(), names.rend());
  const auto b = mocap::SplitClips(rk, rn, o);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(b[a.size() - 1 - i], a[i]);
}

TEST(WindowsSplit, ContentsTooSmallFallBackToPlainClipsAndLargeStrataStay) {
  // A stratum of 10 (large enough), two contents of one clip each, one content of two clips in
  // two strata: the large stratum is cut exactly as on its own; the four small clips cannot be
  // stratified by content (each content has fewer than 3) and are cut as plain clips, 2/1/1.
  std::vector<std::pair<int, int>> keys;
  std::vector<std::string> names;
  for (int i = 0; i < 10; ++i) keys.emplace_back(0, 0), names.push_back("big_" + std::to_string(i));
  const std::vector<std::pair<int, int>> small = {{1, 0}, {2, 1}, {3, 0}, {3, 1}};
  for (std::size_t i = 0; i < small.size(); ++i)
    keys.push_back(small[i]), names.push_back("small_" + std::to_string(i));
  mocap::SplitOptions o;
  mocap::SplitReport r;
  const auto a = mocap::SplitClips(keys, names, o, &r);
  const auto alone =
      mocap::SplitClips(std::vector<std::pair<int, int>>(keys.begin(), keys.begin() + 10),
                        std::vector<std::string>(names.begin(), names.begin() + 10), o);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(a[i], alone[i]);
  std::array<int, 3> small_count{};
  for (std::size_t i = 10; i < a.size(); ++i) small_count[static_cast<int>(a[i])]++;
  EXPECT_EQ(small_count, (std::array<int, 3>{2, 1, 1}));
  EXPECT_EQ(r.small_strata, 4);
  EXPECT_EQ(r.content_clips, 0);
  EXPECT_EQ(r.plain_clips, 4);
  EXPECT_NE(r.warning.find("4 clips were split as plain clips"), std::string::npos) << r.warning;
  // Strata all large enough: no warning.
  mocap::SplitReport r2;
  mocap::SplitClips(std::vector<std::pair<int, int>>(keys.begin(), keys.begin() + 10),
                    std::vector<std::string>(names.begin(), names.begin() + 10), o, &r2);
  EXPECT_EQ(r2.warning, "");
  EXPECT_EQ(r2.small_strata, 0);
}

TEST(WindowsSplit, TooFewClipsLeaveASplitEmptyAndSayIt) {
  const std::vector<std::pair<int, int>> keys = {{0, 0}, {1, 1}};
  const std::vector<std::string> names = {"a", "b"};
  mocap::SplitOptions o;
  mocap::SplitReport r;
  const auto a = mocap::SplitClips(keys, names, o, &r);
  EXPECT_EQ(std::set<Split>(a.begin(), a.end()), (std::set<Split>{Split::Train, Split::Val}));
  EXPECT_EQ(r.clips, (std::array<int, 3>{1, 1, 0}));
  ASSERT_EQ(r.empty, (std::vector<Split>{Split::Test}));
  EXPECT_NE(r.warning.find("test is empty"), std::string::npos) << r.warning;
  // Asked for no test split (train + val = 1): nothing is missing.
  o.train = 0.5;
  o.val = 0.5;
  mocap::SplitClips(keys, names, o, &r);
  EXPECT_TRUE(r.empty.empty());
  EXPECT_EQ(r.clips, (std::array<int, 3>{1, 1, 0}));
  EXPECT_NE(r.warning.find("too few clips to give train and val one each"), std::string::npos)
      << r.warning;
  EXPECT_EQ(r.warning.find("empty"), std::string::npos) << r.warning;
  // Three clips in three strata: one in each split.
  o = {};
  mocap::SplitClips({{0, 0}, {0, 1}, {1, 0}}, {"x", "y", "z"}, o, &r);
  EXPECT_EQ(r.clips, (std::array<int, 3>{1, 1, 1}));
  EXPECT_TRUE(r.empty.empty());
}

// The split of the real Bandai-Namco data set stays what it was before the fall-backs: the
// README's figures (test split of 569 clips) depend on it. The hash is FNV-1a over the lines
// "FILE SPLIT\n" of the manifest `mocap windows --window 1` wrote before the change (2,902 clips;
// train 1,741, val 592, test 569).
TEST(WindowsSplit, BandaiSplitUnchanged) {
  const auto files = mocap_test::BandaiFiles();
  MOCAP_REQUIRE_DATA(files.empty() ? std::string() : files[0], "Bandai-Namco clips");
  std::vector<mocap::ClipLabels> labels;
  std::set<std::string> contents, styles;
  std::vector<std::string> names;
  for (const auto& f : files) {
    labels.push_back(mocap::ParseLabels(f));
    contents.insert(labels.back().content);
    styles.insert(labels.back().style);
    names.push_back(fs::path(f).filename().string());
  }
  ASSERT_EQ(files.size(), 2902u);
  const std::vector<std::string> cn(contents.begin(), contents.end()),
      sn(styles.begin(), styles.end());
  std::vector<std::pair<int, int>> keys;
  for (const auto& l : labels)
    keys.emplace_back(
        static_cast<int>(std::lower_bound(cn.begin(), cn.end(), l.content) - cn.begin()),
        static_cast<int>(std::lower_bound(sn.begin(), sn.end(), l.style) - sn.begin()));
  mocap::SplitReport r;
  const auto split = mocap::SplitClips(keys, names, {}, &r);
  std::vector<std::size_t> order(files.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return names[a] < names[b]; });
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::size_t i : order)
    for (char ch : names[i] + " " + mocap::SplitName(split[i]) + "\n") {
      h ^= static_cast<unsigned char>(ch);
      h *= 0x100000001b3ull;
    }
  EXPECT_EQ(r.clips, (std::array<int, 3>{1741, 592, 569}));
  EXPECT_EQ(h, 0x326ce5f1d0b4a142ull);
  EXPECT_EQ(r.small_strata, 0);
  EXPECT_EQ(r.warning, "");
}

TEST(WindowsSplit, OptionsValidate) {
  mocap::WindowOptions w;
  EXPECT_EQ(w.length, 200);
  EXPECT_EQ(w.stride, 20);
  EXPECT_EQ(w.fps, 0.0);
  w.length = 0;
  EXPECT_THROW(w.Validate(), mocap::UsageError);
  w = {};
  w.stride = -1;
  EXPECT_THROW(w.Validate(), mocap::UsageError);
  w = {};
  w.fps = -30;
  EXPECT_THROW(w.Validate(), mocap::UsageError);
  mocap::SplitOptions s;
  s.train = 0.9;
  s.val = 0.2;
  EXPECT_THROW(s.Validate(), mocap::UsageError);
  EXPECT_THROW(mocap::ParseSplit("training"), mocap::UsageError);
  EXPECT_EQ(mocap::ParseSplit("val"), Split::Val);
}

TEST(WindowsSplit, WindowStarts) {
  mocap::WindowOptions w;
  w.length = 60;
  w.stride = 10;
  EXPECT_EQ(mocap::WindowStarts(100, w), (std::vector<int>{0, 10, 20, 30, 40}));
  EXPECT_EQ(mocap::WindowStarts(60, w), (std::vector<int>{0}));
  EXPECT_TRUE(mocap::WindowStarts(59, w).empty());
  // pad_short: one window from half a window up; longer clips as before.
  w.pad_short = true;
  EXPECT_EQ(mocap::WindowStarts(59, w), (std::vector<int>{0}));
  EXPECT_EQ(mocap::WindowStarts(30, w), (std::vector<int>{0}));
  EXPECT_TRUE(mocap::WindowStarts(29, w).empty());
  EXPECT_TRUE(mocap::WindowStarts(0, w).empty());
  EXPECT_EQ(mocap::WindowStarts(100, w), (std::vector<int>{0, 10, 20, 30, 40}));
  // end_window: frames 100..104 of a 105-frame clip are in no window of the stride; one more
  // window, frames 45..104, ends on the last. A clip the stride ends on exactly gets none.
  w.pad_short = false;
  EXPECT_EQ(mocap::WindowStarts(105, w), (std::vector<int>{0, 10, 20, 30, 40}));
  w.end_window = true;
  EXPECT_EQ(mocap::WindowStarts(105, w), (std::vector<int>{0, 10, 20, 30, 40, 45}));
  EXPECT_EQ(mocap::WindowStarts(109, w), (std::vector<int>{0, 10, 20, 30, 40, 49}));
  EXPECT_EQ(mocap::WindowStarts(100, w), (std::vector<int>{0, 10, 20, 30, 40}));
  EXPECT_EQ(mocap::WindowStarts(61, w), (std::vector<int>{0, 1}));
  EXPECT_EQ(mocap::WindowStarts(60, w), (std::vector<int>{0}));
  EXPECT_TRUE(mocap::WindowStarts(59, w).empty());
  w.pad_short = true;  // a padded clip is one window, held to the end already
  EXPECT_EQ(mocap::WindowStarts(45, w), (std::vector<int>{0}));
}

TEST(WindowsStats, StandardAndMinMaxByHand) {
  // Two windows of 2 frames over one clip of 3 frames: frames 0,1 and 1,2 (frame 1 twice).
  std::vector<float> clip(3 * 70, 0.0f);
  for (int f = 0; f < 3; ++f) {
    clip[f * 70 + 0] = static_cast<float>(f);  // 0 1 1 2 -> mean 1, std sqrt(0.5)
    clip[f * 70 + 1] = 5.0f;                   // constant -> std 1
    clip[f * 70 + 66] = f == 1 ? 1.0f : 0.0f;  // contact flag -> mean 0, std 1
  }
  const std::vector<mocap::WindowRef> w = {{clip.data(), 0}, {clip.data(), 1}};
  const mocap::NormStats s = mocap::ComputeStats(mocap::Layout::Positions70, w, 2);
  EXPECT_EQ(s.kind, "standard");
  EXPECT_NEAR(s.a[0], 1.0, 1e-12);
  EXPECT_NEAR(s.b[0], std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(s.a[1], 5.0, 1e-12);
  EXPECT_EQ(s.b[1], 1.0);
  EXPECT_EQ(s.a[66], 0.0);
  EXPECT_EQ(s.b[66], 1.0);
  const mocap::NormStats e = mocap::ComputeStats(mocap::Layout::Euler70, w, 2);
  EXPECT_EQ(e.kind, "minmax");
  EXPECT_EQ(e.a[0], 0.0);
  EXPECT_EQ(e.b[0], 2.0);
  EXPECT_EQ(e.a[1], 5.0);
  EXPECT_EQ(e.b[1], 6.0);  // equal min and max -> max = min + 1
}

// ---- Data set on disk ------------------------------------------------------------------

class WindowsDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(SynthDir("windows-synth", 5, 75));
    // One clip too short for a window, one file that does not parse, one unlabelled clip.
    const mocap::Skeleton sk = mocap::Mocap21Skeleton();
    mocap::SynthOptions o;
    o.frames = 20;
    mocap::WriteBvhFile(
        mocap::FromSkeletonMotion(sk, mocap::SynthesizeClip("walk", "sad", 9, o).motion),
        *dir_ + "/synth_walk_sad_009.bvh");
    std::ofstream(*dir_ + "/broken.bvh") << "HIERARCHY\nROOT Hips\n{\n";
    o.frames = 75;
    mocap::WriteBvhFile(
        mocap::FromSkeletonMotion(sk, mocap::SynthesizeClip("run", "tired", 1, o).motion),
        *dir_ + "/mystery.bvh");
  }
  static void TearDownTestSuite() { delete dir_; }
  static mocap::DatasetOptions Options(int threads) {
    mocap::DatasetOptions o;
    o.windows.length = 30;
    o.windows.stride = 10;
    o.windows.fps = 30;
    o.threads = threads;
    return o;
  }
  static std::string* dir_;
};
std::string* WindowsDataset::dir_ = nullptr;

TEST_F(WindowsDataset, ClipsSplitsAndSkips) {
  const mocap::Dataset ds = mocap::BuildDataset({*dir_}, Options(2));
  ASSERT_EQ(ds.clips.size(), 20u + 3u);
  EXPECT_EQ(ds.UsedClips(), 21);  // 20 + mystery
  EXPECT_EQ(ds.content_names, (std::vector<std::string>{"walk", "wave"}));
  EXPECT_EQ(ds.style_names, (std::vector<std::string>{"proud", "sad"}));
  std::map<std::string, std::string> skipped;
  for (const auto& c : ds.clips)
    if (!c.skipped.empty()) skipped[c.file] = c.skipped;
  ASSERT_EQ(skipped.size(), 2u);
  EXPECT_NE(skipped["synth_walk_sad_009.bvh"].find("shorter than a window"), std::string::npos);
  EXPECT_NE(skipped["broken.bvh"].find("broken.bvh"), std::string::npos);
  std::map<std::pair<int, int>, std::array<int, 3>> per;
  for (const auto& c : ds.clips) {
    if (!c.skipped.empty()) continue;
    EXPECT_EQ(c.frames, 75);
    EXPECT_EQ(c.starts, (std::vector<int>{0, 10, 20, 30, 40}));
    per[{c.content, c.style}][static_cast<int>(c.split)]++;
    if (c.file == "mystery.bvh") {
      EXPECT_EQ(c.content, -1);
      EXPECT_EQ(c.style, -1);
    }
  }
  for (const auto& [key, n] : per) {
    if (key.first < 0) continue;
    EXPECT_EQ(n[0], 3);
    EXPECT_EQ(n[1], 1);
    EXPECT_EQ(n[2], 1);
  }
  EXPECT_EQ(ds.fps, 30.0);
}

TEST_F(WindowsDataset, FolderOnDiskWindowsWithinClipsStatsFromTrain) {
  const mocap::Dataset ds = mocap::BuildDataset({*dir_}, Options(2));
  const std::string out = mocap_test::TempDir("windows-out");
  mocap::WriteWindows(ds, out);
  const auto manifest = nlohmann::json::parse(ReadAll(out + "/manifest.json"));
  EXPECT_EQ(manifest["format"], "mocap-windows");
  EXPECT_EQ(manifest["version"], 1);
  EXPECT_EQ(manifest["layout"], "positions70");
  EXPECT_EQ(manifest["window"], 30);
  EXPECT_EQ(manifest["stride"], 10);
  EXPECT_EQ(manifest["dims"], 70);
  EXPECT_EQ(manifest["fps"], 30.0);
  EXPECT_EQ(manifest["clips"].size(), 21u);
  EXPECT_EQ(manifest["skipped"].size(), 2u);
  // The clip too short for a window keeps its length and labels (how long a sad walk lasts);
  // the file that does not parse has neither.
  for (const auto& e : manifest["skipped"]) {
    if (e["file"] == "synth_walk_sad_009.bvh") {
      EXPECT_EQ(e["frames"], 20);
      EXPECT_EQ(e["content"], "walk");
      EXPECT_EQ(e["style"], "sad");
    } else {
      EXPECT_FALSE(e.contains("frames")) << e.dump();
    }
  }
  const mocap::WindowsManifest read = mocap::ReadWindowsManifest(out);
  EXPECT_TRUE(read.short_lengths_known);
  EXPECT_EQ(read.short_frames, (std::vector<int>{20}));
  EXPECT_EQ(read.short_contents, (std::vector<int>{0}));  // walk
  EXPECT_EQ(read.short_styles, (std::vector<int>{1}));    // sad
  ASSERT_EQ(read.clip_contents.size(), manifest["clips"].size());
  for (std::size_t i = 0; i < read.clip_contents.size(); ++i) {
    EXPECT_EQ(read.clip_contents[i], manifest["clips"][i]["content"].get<int>());
    EXPECT_EQ(read.clip_styles[i], manifest["clips"][i]["style"].get<int>());
  }
  // Clip index -> the clip's features (manifest order = used clips in file order).
  std::vector<const mocap::DatasetClip*> used;
  for (const auto& c : ds.clips)
    if (c.skipped.empty()) used.push_back(&c);
  std::map<int, Split> clip_split;
  std::vector<double> mean_train(70, 0.0), mean_all(70, 0.0);
  double n_train = 0, n_all = 0;
  for (Split s : mocap::kSplits) {
    const mocap::WindowSet w = mocap::LoadWindows(out, s);
    EXPECT_EQ(w.count, ds.Count(s));
    EXPECT_EQ(manifest["counts"][mocap::SplitName(s)], w.count);
    EXPECT_EQ(w.manifest.length, 30);
    for (int i = 0; i < w.count; ++i) {
      const int clip = w.provenance[i * 2], start = w.provenance[i * 2 + 1];
      ASSERT_GE(clip, 0);
      ASSERT_LT(clip, static_cast<int>(used.size()));
      // No clip in two splits.
      auto [it, fresh] = clip_split.emplace(clip, s);
      EXPECT_EQ(it->second, s) << "clip " << clip << " in two splits";
      (void)fresh;
      const mocap::DatasetClip& c = *used[static_cast<std::size_t>(clip)];
      EXPECT_EQ(manifest["clips"][clip]["file"], c.file);
      EXPECT_EQ(manifest["clips"][clip]["split"], mocap::SplitName(s));
      // The window lies inside its clip and holds exactly its frames.
      ASSERT_LE(start + 30, c.frames);
      ASSERT_TRUE(std::equal(w.window(i), w.window(i) + 30 * 70,
                             c.features.begin() + static_cast<std::ptrdiff_t>(start) * 70));
      EXPECT_EQ(w.labels[i * 2], c.content);
      EXPECT_EQ(w.labels[i * 2 + 1], c.style);
      for (int t = 0; t < 30; ++t)
        for (int d = 0; d < 70; ++d) {
          const double v = w.window(i)[t * 70 + d];
          if (s == Split::Train) mean_train[d] += v;
          mean_all[d] += v;
        }
      if (s == Split::Train) n_train += 30;
      n_all += 30;
    }
  }
  // Statistics are the training windows' own, not all windows'.
  const auto mean = manifest["stats"]["mean"].get<std::vector<double>>();
  const auto sd = manifest["stats"]["std"].get<std::vector<double>>();
  ASSERT_EQ(mean.size(), 70u);
  ASSERT_EQ(sd.size(), 70u);
  double differs = 0;
  for (int d = 0; d < 66; ++d) {
    EXPECT_NEAR(mean[d], mean_train[d] / n_train, 1e-5 * (1 + std::fabs(mean[d]))) << d;
    differs = std::max(differs, std::fabs(mean[d] - mean_all[d] / n_all));
    EXPECT_GE(sd[d], 1e-4);
  }
  EXPECT_GT(differs, 1e-4);
  for (int d = 66; d < 70; ++d) EXPECT_EQ(sd[d], 1.0);
}

TEST_F(WindowsDataset, PadShortHoldsTheLastFrameAndTheManifestSaysSo) {
  // The fixture's 20-frame clip is shorter than a 30-frame window and at least half of one.
  mocap::DatasetOptions o = Options(2);
  o.windows.pad_short = true;
  const mocap::Dataset ds = mocap::BuildDataset({*dir_}, o);
  EXPECT_EQ(ds.UsedClips(), 22);  // the 21 of ClipsSplitsAndSkips and the short clip
  const mocap::DatasetClip* short_clip = nullptr;
  for (const auto& c : ds.clips) {
    if (c.file == "synth_walk_sad_009.bvh") short_clip = &c;
    if (c.skipped.empty() && c.file != "synth_walk_sad_009.bvh") {
      EXPECT_EQ(c.padded, 0);
    }
  }
  ASSERT_NE(short_clip, nullptr);
  const mocap::DatasetClip& c = *short_clip;
  ASSERT_TRUE(c.skipped.empty()) << c.skipped;
  EXPECT_EQ(c.frames, 20);
  EXPECT_EQ(c.padded, 10);
  EXPECT_EQ(c.starts, (std::vector<int>{0}));
  ASSERT_EQ(c.features.size(), 30u * 70u);
  // Frames 20..29 are frame 19 again; the clip itself moves.
  const auto frame = [&](int t) {
    return c.features.begin() + static_cast<std::ptrdiff_t>(t) * 70;
  };
  for (int t = 20; t < 30; ++t) EXPECT_TRUE(std::equal(frame(t), frame(t) + 70, frame(19))) << t;
  EXPECT_FALSE(std::equal(frame(0), frame(0) + 63, frame(19)));

  const std::string out = mocap_test::TempDir("windows-padded");
  mocap::WriteWindows(ds, out);
  const auto manifest = nlohmann::json::parse(ReadAll(out + "/manifest.json"));
  EXPECT_EQ(manifest["pad_short"], true);
  int index = -1, padded_entries = 0;
  for (std::size_t i = 0; i < manifest["clips"].size(); ++i) {
    const auto& e = manifest["clips"][i];
    padded_entries += e.contains("padded");
    if (e["file"] == "synth_walk_sad_009.bvh") index = static_cast<int>(i);
  }
  ASSERT_GE(index, 0);
  EXPECT_EQ(padded_entries, 1);
  EXPECT_EQ(manifest["clips"][index]["frames"], 20);
  EXPECT_EQ(manifest["clips"][index]["padded"], 10);
  const mocap::WindowSet w = mocap::LoadWindows(out, c.split);
  int found = 0;
  for (int i = 0; i < w.count; ++i)
    if (w.provenance[i * 2] == index) {
      ++found;
      EXPECT_TRUE(std::equal(w.window(i), w.window(i) + 30 * 70, c.features.begin()));
    }
  EXPECT_EQ(found, 1);
  EXPECT_EQ(w.manifest.clip_frames[static_cast<std::size_t>(index)], 20);

  // Without the flag the clip is skipped; below half a window it is skipped even with it.
  o.windows.length = 41;
  const mocap::Dataset longer = mocap::BuildDataset({*dir_}, o);
  for (const auto& k : longer.clips)
    if (k.file == "synth_walk_sad_009.bvh") {
      EXPECT_NE(k.skipped.find("shorter than a window of 41"), std::string::npos) << k.skipped;
      EXPECT_NE(k.skipped.find("--pad-short pads from half a window"), std::string::npos);
    }
}

TEST_F(WindowsDataset, EndWindowCoversEachClipsLastFramesAndTheManifestSaysSo) {
  // The fixture's clips are 75 frames: windows of 30 every 10 frames stop at frame 69.
  const mocap::Dataset plain = mocap::BuildDataset({*dir_}, Options(2));
  mocap::DatasetOptions o = Options(2);
  o.windows.end_window = true;
  const mocap::Dataset ds = mocap::BuildDataset({*dir_}, o);
  ASSERT_EQ(ds.UsedClips(), plain.UsedClips());
  ASSERT_EQ(ds.clips.size(), plain.clips.size());
  int checked = 0;
  for (std::size_t i = 0; i < ds.clips.size(); ++i) {
    const mocap::DatasetClip& c = ds.clips[i];
    if (!c.skipped.empty()) continue;
    SCOPED_TRACE(c.file);
    ASSERT_EQ(c.frames, 75);
    EXPECT_EQ(plain.clips[i].starts, (std::vector<int>{0, 10, 20, 30, 40}));
    EXPECT_EQ(c.starts, (std::vector<int>{0, 10, 20, 30, 40, 45}));
    EXPECT_EQ(c.split, plain.clips[i].split);  // the split is by clip, not by window
    ++checked;
  }
  EXPECT_EQ(checked, 21);

  const std::string out = mocap_test::TempDir("windows-end");
  mocap::WriteWindows(ds, out);
  const auto manifest = nlohmann::json::parse(ReadAll(out + "/manifest.json"));
  EXPECT_EQ(manifest["end_window"], true);
  EXPECT_EQ(manifest["stride"], 10);
  for (const auto& e : manifest["clips"]) EXPECT_EQ(e["windows"], 6) << e["file"];
  // The window that ends the clip holds its last 30 frames as the clip's features have them.
  int ends = 0;
  for (Split s : mocap::kSplits) {
    const mocap::WindowSet w = mocap::LoadWindows(out, s);
    for (int k = 0; k < w.count; ++k) {
      if (w.provenance[k * 2 + 1] != 45) continue;
      const mocap::DatasetClip* c = nullptr;
      int index = 0;
      for (const auto& dc : ds.clips)
        if (dc.skipped.empty() && index++ == w.provenance[k * 2]) c = &dc;
      ASSERT_NE(c, nullptr);
      EXPECT_EQ(c->split, s);
      EXPECT_TRUE(std::equal(w.window(k), w.window(k) + 30 * 70, c->features.begin() + 45 * 70));
      ++ends;
    }
  }
  EXPECT_EQ(ends, 21);
  // Statistics come from the training windows, the end ones too: frames 70..74 count now.
  EXPECT_NE(ds.stats.a, plain.stats.a);
}

TEST_F(WindowsDataset, SplitFromKeepsAnEarlierFoldersSplit) {
  const std::string first = mocap_test::TempDir("windows-split-first");
  mocap::WriteWindows(mocap::BuildDataset({*dir_}, Options(2)), first);
  // Another seed would move clips; --split-from keeps the first folder's split, and the clip
  // that folder skipped (padded now) is split on its own.
  mocap::DatasetOptions o = Options(2);
  o.windows.pad_short = true;
  o.split.seed = 99;
  o.split_from = first;
  const mocap::Dataset again = mocap::BuildDataset({*dir_}, o);
  const mocap::WindowsManifest kept = mocap::ReadWindowsManifest(first);
  std::map<std::string, Split> before;
  for (std::size_t i = 0; i < kept.clip_files.size(); ++i)
    before[kept.clip_files[i]] = kept.clip_splits[i];
  ASSERT_EQ(before.size(), 21u);
  int same = 0;
  for (const auto& c : again.clips) {
    if (!c.skipped.empty()) continue;
    const auto it = before.find(c.file);
    if (it == before.end()) {
      EXPECT_EQ(c.file, "synth_walk_sad_009.bvh");
      EXPECT_NE(c.split, Split::None);
    } else {
      same += c.split == it->second;
    }
  }
  EXPECT_EQ(same, 21);
  EXPECT_EQ(again.split_report.clips[0] + again.split_report.clips[1] + again.split_report.clips[2],
            22);
  // Without it, seed 99 moves some of them (the check that the above could fail).
  o.split_from.clear();
  int moved = 0;
  for (const auto& c : mocap::BuildDataset({*dir_}, o).clips)
    if (c.skipped.empty() && before.count(c.file)) moved += c.split != before[c.file];
  EXPECT_GT(moved, 0);
  // A folder that names none of the clips is refused.
  const std::string other = mocap_test::TempDir("windows-split-other");
  fs::copy_file(*dir_ + "/mystery.bvh", other + "/renamed.bvh");
  o.split_from = first;
  try {
    mocap::BuildDataset({other}, o);
    ADD_FAILURE() << "no error";
  } catch (const mocap::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("names none of the 1 usable clips"), std::string::npos)
        << e.what();
  }
  o.split_from = other;  // no manifest there
  EXPECT_THROW(mocap::BuildDataset({*dir_}, o), mocap::IoError);
}

TEST_F(WindowsDataset, StaleTemporariesInTheFolderAreRemoved) {
  // A run killed while writing leaves NAME.tmp-PID-RAND files; the next run removes those of
  // dead processes beside every file it writes, and keeps a live process's.
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  int status = 0;
  ::waitpid(dead, &status, 0);
  const std::string out = mocap_test::TempDir("windows-stale");
  fs::create_directories(out + "/train");
  const std::string d = std::to_string(dead), self = std::to_string(::getpid());
  const std::vector<std::string> stale = {"/manifest.json.tmp-" + d + "-1",
                                          "/train/windows.npy.tmp-" + d + "-2",
                                          "/train/labels.npy.tmp-" + d + "-3"};
  const std::string live = "/train/windows.npy.tmp-" + self + "-4";
  for (const auto& f : stale) std::ofstream(out + f) << "x";
  std::ofstream(out + live) << "x";
  mocap::WriteWindows(mocap::BuildDataset({*dir_}, Options(1)), out);
  for (const auto& f : stale) EXPECT_FALSE(fs::exists(out + f)) << f;
  EXPECT_TRUE(fs::exists(out + live));
}

TEST_F(WindowsDataset, LoadWindowsRejectsDamagedFolders) {
  const std::string out = mocap_test::TempDir("windows-damaged");
  mocap::WriteWindows(mocap::BuildDataset({*dir_}, Options(2)), out);
  EXPECT_NO_THROW(mocap::LoadWindows(out, Split::Test));
  fs::resize_file(out + "/test/windows.npy", fs::file_size(out + "/test/windows.npy") - 4);
  EXPECT_THROW(mocap::LoadWindows(out, Split::Test), mocap::ParseError);
  fs::copy_file(out + "/train/labels.npy", out + "/val/labels.npy",
                fs::copy_options::overwrite_existing);  // N of another split
  EXPECT_THROW(mocap::LoadWindows(out, Split::Val), mocap::ParseError);
  std::ofstream(out + "/manifest.json") << "{\"format\": \"mocap-windows\"";
  EXPECT_THROW(mocap::LoadWindows(out, Split::Train), mocap::ParseError);
  EXPECT_THROW(mocap::LoadWindows(out + "/nowhere", Split::Train), mocap::IoError);
}

// One set of manifest rules for every reader (libmocap, libstyle, decode): each edit of a
// good manifest below is refused with the file named, and a custom layout of any width reads.
TEST_F(WindowsDataset, ManifestRules) {
  const std::string out = mocap_test::TempDir("windows-manifest");
  mocap::WriteWindows(mocap::BuildDataset({*dir_}, Options(2)), out);
  const auto good = nlohmann::json::parse(ReadAll(out + "/manifest.json"));
  const auto m = mocap::ReadWindowsManifest(out);
  EXPECT_EQ(m.layout, mocap::Layout::Positions70);
  EXPECT_EQ(m.dims, 70);
  EXPECT_EQ(m.length, good["window"].get<int>());
  EXPECT_EQ(m.clip_files.size(), good["clips"].size());
  EXPECT_EQ(m.stats.a.size(), 70u);
  auto refused = [&](const char* what, const std::function<void(nlohmann::json&)>& edit) {
    auto j = good;
    edit(j);
    std::ofstream(out + "/manifest.json") << j.dump();
    try {
      mocap::ReadWindowsManifest(out);
      ADD_FAILURE() << what << ": accepted";
    } catch (const mocap::ParseError& e) {
      EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
    }
  };
  refused("version 2", [](auto& j) { j["version"] = 2; });
  refused("unknown format", [](auto& j) { j["format"] = "npz"; });
  refused("unknown layout", [](auto& j) { j["layout"] = "positions73"; });
  refused("positions70 of 69 dims", [](auto& j) { j["dims"] = 69; });
  refused("window 0", [](auto& j) { j["window"] = 0; });
  refused("69 means", [](auto& j) { j["stats"]["mean"].erase(0); });
  refused("unknown stats", [](auto& j) { j["stats"]["kind"] = "zscore"; });
  refused("negative fps", [](auto& j) { j["fps"] = -30; });
  refused("no stats", [](auto& j) { j.erase("stats"); });
  auto custom = good;
  custom["layout"] = "custom";
  custom["dims"] = 3;
  custom["stats"] = {{"kind", "minmax"}, {"min", {0, 0, 0}}, {"max", {1, 2, 3}}};
  custom.erase("labels");
  custom.erase("clips");
  custom.erase("fps");
  std::ofstream(out + "/manifest.json") << custom.dump();
  const auto c = mocap::ReadWindowsManifest(out);
  EXPECT_EQ(c.layout, mocap::Layout::Custom);
  EXPECT_EQ(c.dims, 3);
  EXPECT_EQ(c.fps, 0.0);
  EXPECT_TRUE(c.content_names.empty() && c.clip_files.empty());
  EXPECT_EQ(c.stats.b, (std::vector<double>{1, 2, 3}));
  EXPECT_THROW(mocap::ReadWindowsManifest(out + "/nowhere"), mocap::IoError);
}

TEST_F(WindowsDataset, SameBytesForAnyThreadCount) {
  const std::string a = mocap_test::TempDir("windows-t1"), b = mocap_test::TempDir("windows-t3");
  mocap::WriteWindows(mocap::BuildDataset({*dir_}, Options(1)), a);
  mocap::WriteWindows(mocap::BuildDataset({*dir_}, Options(3)), b);
  for (const char* f :
       {"manifest.json", "train/windows.npy", "train/labels.npy", "train/provenance.npy",
        "val/windows.npy", "test/windows.npy", "test/provenance.npy"}) {
    const std::string x = ReadAll(a + "/" + f), y = ReadAll(b + "/" + f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_TRUE(x == y) << f << " differs between 1 and 3 threads";
  }
}

TEST_F(WindowsDataset, NumpyLoadsTheFolder) {
  std::string py;
  for (const char* p : {"/usr/bin/python3", "python3"})
    if (mocap_test::Run(std::string(p) + " -c 'import numpy' >/dev/null 2>&1") == 0) {
      py = p;
      break;
    }
  if (py.empty()) GTEST_SKIP() << "python3 with numpy not installed";
  const mocap::Dataset ds = mocap::BuildDataset({*dir_}, Options(2));
  const std::string out = mocap_test::TempDir("windows-np");
  mocap::WriteWindows(ds, out);
  const mocap::WindowSet w = mocap::LoadWindows(out, Split::Val);
  double sum = 0;
  for (float v : w.windows) sum += v;
  std::string got;
  ASSERT_EQ(mocap_test::Run(py + " -c \"import numpy as np, json; d = '" + out +
                                "'; x = np.load(d + '/val/windows.npy'); l = np.load(d + "
                                "'/val/labels.npy'); p = np.load(d + '/val/provenance.npy'); "
                                "m = json.load(open(d + '/manifest.json')); "
                                "print(x.dtype, x.shape, l.dtype, l.shape, p.shape, "
                                "'%.3f' % x.astype('f8').sum(), m['counts']['val'])\"",
                            &got),
            0)
      << got;
  char want[256];
  std::snprintf(want, sizeof(want), "float32 (%d, 30, 70) int32 (%d, 2) (%d, 2) %.3f %d\n", w.count,
                w.count, w.count, sum, w.count);
  EXPECT_EQ(got, want);
}

TEST_F(WindowsDataset, CliSummaryDecodeAndNothingUsable) {
  const std::string bin = mocap_test::MocapBinary();
  const std::string out = mocap_test::TempDir("windows-cli");
  std::string text;
  ASSERT_EQ(mocap_test::Run(bin + " windows " + *dir_ + " -o " + out +
                                " --window 30 --stride 10 --fps 30 -j 2 --json 2>/dev/null",
                            &text, false),
            0)
      << text;
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["clips"], 21);
  EXPECT_EQ(j["unlabelled"], 1);
  EXPECT_EQ(j["windows"]["train"].get<int>() + j["windows"]["val"].get<int>() +
                j["windows"]["test"].get<int>(),
            21 * 5);
  EXPECT_EQ(j["skipped"].size(), 2u);
  EXPECT_EQ(j["windows_per_style"]["sad"][0], 30);  // 2 contents x 3 train clips x 5
  // Decode a test window back to BVH; it reads and has the window's length.
  const std::string bvh = out + "/w0.bvh";
  ASSERT_EQ(mocap_test::Run(bin + " decode " + out + " --split test --index 0 -o " + bvh, &text), 0)
      << text;
  mocap::Skeleton sk;
  mocap::Motion m;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(bvh), &sk, &m);
  EXPECT_EQ(m.num_frames, 30);
  EXPECT_EQ(sk.Find("LeftToes") >= 0, true);
  EXPECT_EQ(mocap_test::Run(bin + " decode " + out + " --index 100000 -o " + bvh, &text), 2);
  // A bare .npy: the manifest one folder up gives layout and rate.
  ASSERT_EQ(mocap_test::Run(bin + " decode " + out + "/val/windows.npy --index 1 -o " + bvh, &text),
            0)
      << text;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(bvh), &sk, &m);
  EXPECT_EQ(m.num_frames, 30);
  // Nothing usable: exit 1 with a one-line reason.
  const std::string empty = mocap_test::TempDir("windows-empty");
  std::ofstream(empty + "/broken.bvh") << "nonsense";
  EXPECT_EQ(mocap_test::Run(bin + " windows " + empty + " -o " + out + "/none -q", &text), 1);
  EXPECT_NE(text.find("no usable clips"), std::string::npos) << text;
  EXPECT_EQ(mocap_test::Run(bin + " windows /no/such/dir -o " + out + "/none -q", &text), 1);
  EXPECT_EQ(mocap_test::Run(bin + " windows " + empty + " -o x --window 0", &text), 2);
}

// A library with one take per (content, style) pair (16 contents x 15 styles) through
// `mocap windows`: a warning saying what was done, a non-empty test split, no clip in two splits.
TEST(WindowsCliSplit, OneTakePerPairGetsATestSplit) {
  const std::string dir = mocap_test::TempDir("windows-one-take");
  mocap::SynthOptions so;
  so.frames = 40;
  const std::string bvh = mocap::WriteBvhString(mocap::FromSkeletonMotion(
      mocap::Mocap21Skeleton(), mocap::SynthesizeClip("walk", "sad", 1, so).motion));
  char name[64];
  for (int c = 0; c < 16; ++c)
    for (int s = 0; s < 15; ++s) {
      std::snprintf(name, sizeof name, "/synth_c%02d_s%02d_001.bvh", c, s);
      std::ofstream(dir + name, std::ios::binary) << bvh;
    }
  const std::string bin = mocap_test::MocapBinary();
  const std::string out = dir + "/w";
  std::string text;
  ASSERT_EQ(mocap_test::Run(bin + " windows " + dir + " -o " + out +
                                " --window 30 --stride 10 -j 2 --json 2>" + dir + "/err.txt",
                            &text, false),
            0)
      << text << ReadAll(dir + "/err.txt");
  const std::string err = ReadAll(dir + "/err.txt");
  EXPECT_NE(err.find("mocap windows: warning: split: 240 of 240 (content, style) strata have too "
                     "few clips"),
            std::string::npos)
      << err;
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(j["clips"], 240);
  EXPECT_EQ(j["clips_per_split"]["train"], 144);
  EXPECT_EQ(j["clips_per_split"]["val"], 48);
  EXPECT_EQ(j["clips_per_split"]["test"], 48);
  EXPECT_EQ(j["windows"]["test"], 48 * 2);  // 40 frames: windows at 0 and 10
  ASSERT_EQ(j["warnings"].size(), 1u);
  // The folder: each clip in one split, and every window of a split from a clip of that split.
  const auto manifest = nlohmann::json::parse(ReadAll(out + "/manifest.json"));
  ASSERT_EQ(manifest["clips"].size(), 240u);
  std::set<std::string> files;
  for (const auto& c : manifest["clips"]) files.insert(c["file"].get<std::string>());
  EXPECT_EQ(files.size(), 240u);
  std::map<int, std::set<std::string>> contents_in;  // split -> contents seen
  for (Split sp : mocap::kSplits) {
    const mocap::WindowSet w = mocap::LoadWindows(out, sp);
    EXPECT_GT(w.count, 0) << mocap::SplitName(sp);
    for (int i = 0; i < w.count; ++i) {
      const auto& clip = manifest["clips"][w.provenance[2 * i]];
      EXPECT_EQ(clip["split"], mocap::SplitName(sp));
      contents_in[static_cast<int>(sp)].insert(w.manifest.content_names[w.labels[2 * i]]);
    }
  }
  for (const auto& [sp, cs] : contents_in) EXPECT_EQ(cs.size(), 16u) << "split " << sp;
}

TEST(WindowsCliSplit, AnEmptySplitIsAnErrorUnlessAskedFor) {
  const std::string dir = mocap_test::TempDir("windows-two-clips");
  mocap::SynthOptions so;
  so.frames = 40;
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  mocap::WriteBvhFile(
      mocap::FromSkeletonMotion(sk, mocap::SynthesizeClip("walk", "sad", 1, so).motion),
      dir + "/synth_walk_sad_001.bvh");
  mocap::WriteBvhFile(
      mocap::FromSkeletonMotion(sk, mocap::SynthesizeClip("run", "proud", 1, so).motion),
      dir + "/synth_run_proud_001.bvh");
  const std::string bin = mocap_test::MocapBinary();
  const std::string base = bin + " windows " + dir + " --window 30 --stride 10 -q -o " + dir;
  std::string text;
  EXPECT_EQ(mocap_test::Run(base + "/a", &text), 1) << text;
  EXPECT_NE(text.find("the test split would be empty: 2 usable clips gave train 1, val 1, test 0"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("--split 80/20/0"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir + "/a/manifest.json"));
  // Asked for: no test split.
  EXPECT_EQ(mocap_test::Run(base + "/b --split 50/50/0", &text), 0) << text;
  const auto m = nlohmann::json::parse(ReadAll(dir + "/b/manifest.json"));
  EXPECT_EQ(m["counts"]["test"], 0);
  EXPECT_EQ(m["counts"]["train"], 2);
  EXPECT_EQ(m["counts"]["val"], 2);
  EXPECT_EQ(mocap_test::Run(base + "/c --split 0.5/0.5/0", &text), 0) << text;
  // Bad fractions are usage errors.
  EXPECT_EQ(mocap_test::Run(base + "/d --split 60/20", &text), 2) << text;
  EXPECT_EQ(mocap_test::Run(base + "/d --split 60/20/30", &text), 2) << text;
  EXPECT_NE(text.find("sum to"), std::string::npos) << text;
  EXPECT_EQ(mocap_test::Run(base + "/d --split 0/50/50", &text), 2) << text;
  EXPECT_EQ(mocap_test::Run(base + "/d --split x/50/50", &text), 2) << text;
}

TEST(WindowsDatasetEmilya, FoldersGiveLabelsAndZyxCopiesAreSkipped) {
  const std::string root = mocap_test::TempDir("windows-emilya");
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  mocap::SynthOptions o;
  o.frames = 40;
  const std::string a = root + "/Simple Walk/Pride/Brian", b = root + "/Lift/Sadness/Amelie";
  fs::create_directories(a);
  fs::create_directories(b);
  const auto doc =
      mocap::FromSkeletonMotion(sk, mocap::SynthesizeClip("walk", "proud", 1, o).motion);
  mocap::WriteBvhFile(doc, a + "/SW_1.bvh");
  mocap::WriteBvhFile(doc, a + "/SW_1zyx.bvh");
  mocap::WriteBvhFile(doc, b + "/L_2.bvh");
  mocap::DatasetOptions opts;
  opts.windows.length = 30;
  const mocap::Dataset ds = mocap::BuildDataset({root}, opts);
  ASSERT_EQ(ds.clips.size(), 3u);
  EXPECT_EQ(ds.UsedClips(), 2);
  EXPECT_EQ(ds.content_names, (std::vector<std::string>{"Lift", "Simple Walk"}));
  EXPECT_EQ(ds.style_names, (std::vector<std::string>{"Pride", "Sadness"}));
  for (const auto& c : ds.clips) {
    if (c.file == "Simple Walk/Pride/Brian/SW_1zyx.bvh") {
      EXPECT_NE(c.skipped.find("zyx"), std::string::npos);
    } else {
      EXPECT_EQ(c.skipped, "");
      EXPECT_EQ(c.labels.source, "emilya");
    }
  }
}

TEST(WindowsBandai, SmallSubsetWithTheRecipe) {
  const auto files = mocap_test::BandaiFiles();
  MOCAP_REQUIRE_DATA(files.empty() ? std::string() : files[0], "Bandai-Namco clips");
  // Every 60th clip: ~48 clips, all contents and styles.
  std::vector<std::string> pick;
  for (std::size_t i = 0; i < files.size(); i += 60) pick.push_back(files[i]);
  mocap::DatasetOptions o;
  o.windows.length = 60;
  o.windows.stride = 10;
  o.windows.fps = 30;
  o.threads = 2;
  const mocap::Dataset ds = mocap::BuildDataset(pick, o);
  EXPECT_GT(ds.UsedClips(), static_cast<int>(pick.size()) * 2 / 3);
  for (const auto& c : ds.clips) {
    if (c.skipped.empty()) {
      EXPECT_EQ(c.labels.source, "bandai-namco");
      EXPECT_GE(c.content, 0);
      EXPECT_GE(c.style, 0);
    } else {
      EXPECT_NE(c.skipped.find("shorter than a window"), std::string::npos) << c.skipped;
    }
  }
  EXPECT_EQ(ds.style_names.size(), 7u);
  EXPECT_EQ(ds.fps, 30.0);
}

}  // namespace
