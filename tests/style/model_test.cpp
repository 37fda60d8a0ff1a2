// style/model.h: a loaded run generates, transfers (decoded and residual) and classifies, and
// positions70 outputs keep the Hips under the root frame. No torch in this file.
#include "style/model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/fk.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "stitch.h"
#include "style/data.h"
#include "style/trainer.h"
#include "support/sinusoid_windows.h"
#include "support/test_support.h"
#include "support/tiny_model.h"

namespace {

namespace fs = std::filesystem;
using style::ModelKind;

constexpr int kT = mocap_test::kSinusoidT, kD = mocap_test::kSinusoidD;
using mocap_test::QuickTraining;
using mocap_test::SmallTrainingWindows;
using mocap_test::TinyModel;

TEST(Model, GenerateTransferClassify) {
  const auto data = SmallTrainingWindows("style_data_use");
  const auto run2 = mocap_test::TempDir("style_run_use2");
  style::Train(data, run2, TinyModel(ModelKind::kModel2), QuickTraining(2));
  const auto m2 = style::Model::Load(run2);
  EXPECT_EQ(m2.info().window, kT);
  EXPECT_EQ(m2.StyleIndex("happy"), 1);
  EXPECT_THROW(m2.StyleIndex("sad"), mocap::UsageError);
  const auto g = m2.Generate(3, 1, 42);
  EXPECT_EQ(g.size(), static_cast<std::size_t>(3 * kT * kD));
  EXPECT_EQ(g, m2.Generate(3, 1, 42));
  EXPECT_NE(g, m2.Generate(3, 1, 43));
  // Whole-clip transfer over a clip of 27 frames (three overlapping windows).
  std::vector<float> clip(27 * kD, 5.0f), sclip(15 * kD, 6.0f);
  style::ClipTransferOptions hop5;
  hop5.hop = 5;
  const auto out = style::TransferClip(m2, clip, 27, sclip, 15, -1, hop5);
  EXPECT_EQ(out.size(), clip.size());
  for (float v : out) EXPECT_TRUE(std::isfinite(v));

  const auto run1 = mocap_test::TempDir("style_run_use1");
  style::Train(data, run1, TinyModel(ModelKind::kModel1), QuickTraining(1));
  const auto m1 = style::Model::Load(run1);
  EXPECT_EQ(style::TransferClip(m1, clip, 27, {}, 0, 2, hop5).size(), clip.size());
  EXPECT_THROW(m1.StyleCodes(clip), mocap::UsageError);

  const auto runc = mocap_test::TempDir("style_run_usec");
  auto c = TinyModel(ModelKind::kClassifier);
  c.target = "content";
  style::Train(data, runc, c, QuickTraining(1));
  const auto mc = style::Model::Load(runc);
  std::vector<float> probs;
  const auto cls = mc.Classify(std::vector<float>(2 * kT * kD, 5.0f), &probs);
  EXPECT_EQ(cls.size(), 2u);
  EXPECT_EQ(probs.size(), 4u);
}

// positions70 holds the Hips' x and z at 0 by definition; the statistics give those constant
// channels a std of 1, so a network's raw output there is noise. Every model output (windows,
// clips, transfers) comes back with them at 0, and the Hips height as the network says.
// A Model2 run on positions70 windows of 8 frames (sines on every joint but the Hips' x and z),
// trained one epoch: its data folder and its run folder.
std::pair<std::string, std::string> TinyPositions70Run(const std::string& name) {
  constexpr int T = 8, D = 70, N = 12;
  const auto dir = mocap_test::TempDir(name + "_data");
  std::vector<float> mean(D, 0.0f), sd(D, 1.0f);
  for (const char* split : {"train", "val"}) {
    std::vector<float> w(static_cast<std::size_t>(N) * T * D, 0.0f);
    std::vector<std::int32_t> labels(2 * N), prov(2 * N, 0);
    for (int i = 0; i < N; ++i) {
      labels[2 * i] = i % 2;
      labels[2 * i + 1] = (i / 2) % 3;
      prov[2 * i] = i;
      for (int t = 0; t < T; ++t)
        for (int d = 3; d < 66; ++d)  // joints but the Hips' x and z, root speeds and turn
          w[(static_cast<std::size_t>(i) * T + t) * D + d] =
              static_cast<float>(std::sin(0.3 * t + 0.2 * d + i));
    }
    mocap_test::WriteWindowsSplit(dir, split, N, T, D, w, labels, prov);
  }
  mocap_test::WriteTestManifest(dir, "positions70", T, 4, D, N, N, 0, mean, sd);
  const auto run = mocap_test::TempDir(name + "_run");
  style::Train(dir, run, TinyModel(ModelKind::kModel2), QuickTraining(1));
  return {dir, run};
}

TEST(Model, Positions70OutputsKeepTheHipsUnderTheRootFrame) {
  constexpr int T = 8, D = 70;
  const auto [dir, run] = TinyPositions70Run("style_p70");
  const auto model = style::Model::Load(run);
  const auto data = style::LoadWindows(dir);
  const auto rec = model.Reconstruct(data.val.windows);
  const auto gen = model.Generate(2, 1, 5);
  bool height_moves = false;
  for (const auto* out : {&rec, &gen})
    for (std::size_t f = 0; f < out->size() / D; ++f) {
      EXPECT_EQ((*out)[f * D + 0], 0.0f);
      EXPECT_EQ((*out)[f * D + 2], 0.0f);
      height_moves = height_moves || (*out)[f * D + 1] != 0.0f;
    }
  EXPECT_TRUE(height_moves) << "only the Hips' x and z are defined as 0";

  // `mocap transfer -o -` writes the BVH alone on standard output; its --json report goes to
  // standard error (it used to be printed into the BVH).
  const auto bin = mocap_test::MocapBinary();
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  const auto npy = run + "/clip.npy";
  mocap::WriteNpy(npy, mocap::NpyType::Float32, {T, D}, data.val.windows.data());
  std::string out;
  ASSERT_EQ(mocap_test::Run(bin + " transfer " + run + " --content " + npy + " --style " + npy +
                                " -o - --json 2> " + run + "/report.json",
                            &out, false),
            0)
      << out;
  const auto bvh = mocap::ReadBvhString(out, "stdout");
  EXPECT_EQ(bvh.num_frames, T);
  const auto report = nlohmann::json::parse(mocap::ReadFileToString(run + "/report.json"));
  EXPECT_EQ(report.at("out"), "-");
  EXPECT_EQ(report.at("frames"), T);

  // --view: a page with the content, the style clip and the result, in that order, each a GLB
  // (the .npy clips decoded onto mocap21); one page shows one transfer, so a batch is refused.
  const std::string three = mocap_test::WriteFakeThreeJs(run + "/three");
  ASSERT_EQ(mocap_test::Run("MOCAP_THREE_DIR=" + three + " " + bin + " transfer " + run +
                                " --content " + npy + " --style " + npy + " -o " + run +
                                "/viewed.bvh --view " + run + "/viewed.html --json",
                            &out, false),
            0)
      << out;
  EXPECT_EQ(nlohmann::json::parse(out).at("view"), run + "/viewed.html");
  const auto shown = mocap_test::ViewerPageClips(mocap::ReadFileToString(run + "/viewed.html"));
  ASSERT_EQ(shown.size(), 3u);
  EXPECT_EQ(shown[0].first, "content: clip");
  EXPECT_EQ(shown[1].first, "style: clip");
  EXPECT_EQ(shown[2].first, "result: in the style of clip");
  for (const auto& c : shown) EXPECT_EQ(c.second.substr(0, 4), "glTF") << c.first;
  fs::copy_file(npy, run + "/clip2.npy");
  EXPECT_EQ(mocap_test::Run("MOCAP_THREE_DIR=" + three + " " + bin + " transfer " + run +
                            " --content " + npy + " --content " + run + "/clip2.npy --style " +
                            npy + " -o " + run + "/many/ --view " + run + "/many.html"),
            2);
  EXPECT_EQ(mocap_test::Run("MOCAP_THREE_DIR=" + run + "/none " + bin + " transfer " + run +
                                " --content " + npy + " --style " + npy + " -o " + run +
                                "/v2.bvh --view " + run + "/v2.html",
                            &out),
            1);
  EXPECT_FALSE(fs::exists(run + "/v2.bvh")) << "three.js is looked for before the transfer";

  // Batch: a folder of content clips (one of them bad) to an output pattern; each result is the
  // single-clip command's, byte for byte, and the bad clip fails alone (exit 1).
  fs::create_directories(run + "/contents");
  for (int i = 0; i < 2; ++i)
    mocap::WriteNpy(run + "/contents/c" + std::to_string(i) + ".npy", mocap::NpyType::Float32,
                    {T, D}, data.val.windows.data() + static_cast<std::size_t>(i + 1) * T * D);
  mocap::WriteFileAtomic(run + "/contents/bad.npy", "not an array");
  EXPECT_EQ(mocap_test::Run(bin + " transfer " + run + " --content " + run + "/contents --style " +
                                npy + " -o '" + run + "/batch/{stem}.bvh' --json",
                            &out, false),
            1)
      << out;
  const auto batch = nlohmann::json::parse(out);
  EXPECT_EQ(batch.at("written"), 2);
  EXPECT_EQ(batch.at("failed"), 1);
  for (int i = 0; i < 2; ++i) {
    const std::string c = run + "/contents/c" + std::to_string(i);
    ASSERT_EQ(mocap_test::Run(bin + " transfer " + run + " --content " + c + ".npy --style " + npy +
                              " -o " + c + ".bvh -q"),
              0);
    EXPECT_EQ(mocap::ReadFileToString(c + ".bvh"),
              mocap::ReadFileToString(run + "/batch/c" + std::to_string(i) + ".bvh"));
  }
  EXPECT_FALSE(fs::exists(run + "/batch/bad.bvh"));
}

// `mocap transfer` writes on the content clip's own skeleton by default (issue 15): a Bandai clip
// transferred at strength 0 (the content's own features) comes back on its 27 joints, within
// half a centimetre, the stance root included (residually, it adds the change the stance makes
// to the content's own root path); --rig canonical writes mocap21 and --rig FILE another BVH's.
TEST(Model, TransferWritesOnTheContentClipsOwnSkeleton) {
  const auto bandai = mocap_test::BandaiDir();
  MOCAP_REQUIRE_DATA(bandai, "Bandai-Namco clips");
  const auto bin = mocap_test::MocapBinary();
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  const auto [dir, run] = TinyPositions70Run("style_rig");
  const std::string content = bandai + "/dataset-2_walk_active_001.bvh";
  const std::string style = bandai + "/dataset-2_walk_exhausted_001.bvh";
  const std::string base = bin + " transfer " + run + " --content " + content + " --style " +
                           style + " --residual --strength 0 --no-pin";
  std::string out;
  ASSERT_EQ(mocap_test::Run(base + " -o " + run + "/own.bvh --json", &out, false), 0) << out;
  EXPECT_EQ(nlohmann::json::parse(out).at("rig"), "content");
  auto pose = [](const std::string& path, mocap::Skeleton* s) {
    mocap::Motion m;
    mocap::ToSkeletonMotion(mocap::ReadBvhFile(path), s, &m);
    return mocap::ForwardKinematics(*s, m);
  };
  mocap::Skeleton cs, os;
  const auto want = pose(content, &cs);
  const auto got = pose(run + "/own.bvh", &os);
  ASSERT_EQ(os.names, cs.names);
  ASSERT_EQ(got.num_frames, want.num_frames);
  double worst = 0;
  for (std::size_t i = 0; i < want.positions.size(); ++i)
    worst = std::max(worst, (got.positions[i] - want.positions[i]).norm());
  EXPECT_LT(worst, 0.5) << "centimetres";
  // With the feet pinned (the default), as the issue asks: the pins of a residual result keep
  // the content's own drift of each foot over a contact (they held a Bandai toe still, 3.7 cm
  // from where the clip has it, before 2026-12-24).
  const std::string pinned = bin + " transfer " + run + " --content " + content + " --style " +
                             style + " --residual --strength 0 -o " + run + "/pinned.bvh -q";
  ASSERT_EQ(mocap_test::Run(pinned), 0);
  mocap::Skeleton ps;
  const auto kept = pose(run + "/pinned.bvh", &ps);
  ASSERT_EQ(kept.num_frames, want.num_frames);
  double worst_pinned = 0;
  for (std::size_t i = 0; i < want.positions.size(); ++i)
    worst_pinned = std::max(worst_pinned, (kept.positions[i] - want.positions[i]).norm());
  EXPECT_LT(worst_pinned, 0.5) << "centimetres";

  ASSERT_EQ(mocap_test::Run(base + " -o " + run + "/canonical.bvh --rig canonical -q"), 0);
  mocap::Skeleton ks;
  pose(run + "/canonical.bvh", &ks);
  EXPECT_EQ(ks.names, mocap::Mocap21Skeleton().names);
  // --onto: the result as a new animation of a glTF character (one made here from the canonical
  // result), the character's own animation kept; a BVH output is refused with --onto.
  ASSERT_EQ(mocap_test::Run(bin + " convert " + run + "/canonical.bvh -o " + run + "/hero.glb -q"),
            0);
  ASSERT_EQ(
      mocap_test::Run(base + " --onto " + run + "/hero.glb -o " + run + "/hero_out.glb --json",
                      &out, false),
      0)
      << out;
  EXPECT_EQ(nlohmann::json::parse(out).at("onto"), run + "/hero.glb");
  {
    const std::string glb = mocap::ReadFileToString(run + "/hero_out.glb");
    std::uint32_t len = 0;
    std::memcpy(&len, glb.data() + 12, 4);
    const auto doc = nlohmann::json::parse(glb.substr(20, len));
    ASSERT_EQ(doc.at("animations").size(), 2u);
    EXPECT_EQ(doc["animations"][1]["name"],
              "dataset-2_walk_active_001 in the style of dataset-2_walk_exhausted_001");
  }
  EXPECT_NE(mocap_test::Run(base + " --onto " + run + "/hero.glb -o " + run + "/x.bvh"), 0);
  EXPECT_FALSE(fs::exists(run + "/x.bvh"));
  const auto corpus = mocap_test::CorpusDir();
  if (corpus.empty()) return;
  const std::string cmu = corpus + "/assimp/01_01.bvh";
  ASSERT_EQ(mocap_test::Run(base + " -o " + run + "/cmu.bvh --rig " + cmu + " --json", &out, false),
            0)
      << out;
  EXPECT_EQ(nlohmann::json::parse(out).at("rig"), cmu);
  mocap::Skeleton us, cmu_s;
  pose(run + "/cmu.bvh", &us);
  pose(cmu, &cmu_s);
  EXPECT_EQ(us.names, cmu_s.names);
}

TEST(Model, ResidualTransferKeepsWhatTheStyleDoesNotChange) {
  // By hand: x + (transferred - own).
  EXPECT_EQ(style::ResidualTransfer({1, 2, 3}, {10, 20, 30}, {9, 18, 33}),
            (std::vector<float>{2, 4, 0}));
  EXPECT_THROW(style::ResidualTransfer({1, 2}, {1}, {1, 2}), mocap::UsageError);
  // A clip put into its own style comes back unchanged, detail and all, though the model
  // reconstructs it poorly (trained one epoch); the plain decode does not.
  const auto data = SmallTrainingWindows("style_data_residual");
  const auto run1 = mocap_test::TempDir("style_run_residual1");
  style::Train(data, run1, TinyModel(ModelKind::kModel1), QuickTraining(1));
  const auto m1 = style::Model::Load(run1);
  const int frames = 27;
  std::vector<float> clip(frames * kD);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < kD; ++j)
      clip[f * kD + j] = 5.0f + 2.0f * std::sin(0.3f * f + j) + 0.2f * std::sin(2.9f * f);
  style::ClipTransferOptions plain_o, res_o;
  plain_o.hop = res_o.hop = 5;
  res_o.residual = true;
  res_o.content_style = 2;
  const auto same = style::TransferClip(m1, clip, frames, {}, 0, 2, res_o);
  const auto plain = style::TransferClip(m1, clip, frames, {}, 0, 2, plain_o);
  double err_same = 0, err_plain = 0;
  for (std::size_t i = 0; i < clip.size(); ++i) {
    err_same = std::max(err_same, std::abs(double(same[i] - clip[i])));
    err_plain = std::max(err_plain, std::abs(double(plain[i] - clip[i])));
  }
  EXPECT_LT(err_same, 1e-4);
  EXPECT_GT(err_plain, 0.1);
  // To another style the residual differs from the clip by exactly the decoder's change, times
  // the strength; the plain decode at strength s is own + s * change.
  const auto to0 = style::TransferClip(m1, clip, frames, {}, 0, 0, plain_o);
  for (double strength : {1.0, 0.0, 2.5}) {
    SCOPED_TRACE(strength);
    res_o.strength = strength;
    auto scaled = plain_o;
    scaled.strength = strength;
    scaled.content_style = 2;
    const auto other = style::TransferClip(m1, clip, frames, {}, 0, 0, res_o);
    const auto part = style::TransferClip(m1, clip, frames, {}, 0, 0, scaled);
    for (std::size_t i = 0; i < clip.size(); ++i) {
      const double change = to0[i] - plain[i];
      ASSERT_NEAR(other[i] - clip[i], strength * change, 1e-4) << i;
      ASSERT_NEAR(part[i] - plain[i], strength * change, 1e-4) << i;
    }
  }
  // Model1 needs the clip's own style for a residual transfer; strengths are >= 0.
  res_o.content_style = -1;
  EXPECT_THROW(style::TransferClip(m1, clip, frames, {}, 0, 0, res_o), mocap::UsageError);
  res_o.content_style = 2;
  res_o.strength = -1;
  EXPECT_THROW(style::TransferClip(m1, clip, frames, {}, 0, 0, res_o), mocap::UsageError);
}

TEST(Model, FittedCodeGaussianOfOneWindowGeneratesItsReconstruction) {
  // Codes fitted to copies of one window have (nearly) no spread, so every generated window is
  // the decode of that window's code: its reconstruction. Without the fit, N(0, I) codes give
  // other windows.
  const auto data = SmallTrainingWindows("style_data_fit");
  const auto run = mocap_test::TempDir("style_run_fit");
  style::Train(data, run, TinyModel(ModelKind::kSaae), QuickTraining(1));
  auto m = style::Model::Load(run);
  std::vector<float> w(kT * kD), copies;
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = 5.0f + std::sin(0.37f * static_cast<float>(i));
  for (int k = 0; k < 20; ++k) copies.insert(copies.end(), w.begin(), w.end());
  const auto rec = m.Reconstruct(w);
  auto gap = [&](const std::vector<float>& g) {
    double d = 0;
    for (std::size_t i = 0; i < g.size(); ++i)
      d = std::max(d, std::abs(double(g[i] - rec[i % rec.size()])));
    return d;
  };
  EXPECT_GT(gap(m.Generate(4, -1, 3)), 1e-2);
  m.FitCodeGaussian(copies);
  EXPECT_LT(gap(m.Generate(4, -1, 3)), 2e-2);
  EXPECT_LT(gap(m.Generate(4, -1, 3)), 0.2 * gap(style::Model::Load(run).Generate(4, -1, 3)));
}

}  // namespace

namespace {

// A positions70 transfer, residual or decoded, keeps the content's turn rate, frame by frame:
// where a clip turns, and by how much, is what it does. The demo's proud style had turned its
// straight sad walk by 32 degrees. The other columns still take the style's change.
TEST(Model, ResidualTransferKeepsTheContentsTurn) {
  const auto [dir, run] = TinyPositions70Run("style_turn");
  const auto model = style::Model::Load(run);
  const auto data = style::LoadWindows(dir);
  constexpr int D = 70;
  const int frames = static_cast<int>(data.val.windows.size() / D);
  ASSERT_GE(frames, 8);
  std::vector<float> clip(data.val.windows.begin(), data.val.windows.end());
  for (int f = 0; f < frames; ++f)
    clip[f * D + mocap::positions70::kTurn] = 0.3f * std::sin(0.2f * f);
  std::vector<float> style_clip(clip.rbegin(), clip.rend());
  for (const bool residual : {true, false}) {
    SCOPED_TRACE(residual ? "residual" : "decode");
    style::ClipTransferOptions o;
    o.residual = residual;
    const auto out = style::TransferClip(model, clip, frames, style_clip, frames, -1, o);
    ASSERT_EQ(out.size(), clip.size());
    double other = 0;
    for (int f = 0; f < frames; ++f) {
      EXPECT_EQ(out[f * D + mocap::positions70::kTurn], clip[f * D + mocap::positions70::kTurn])
          << f;
      for (int j = 0; j < 63; ++j)
        other = std::max(other, std::abs(double(out[f * D + j] - clip[f * D + j])));
    }
    EXPECT_GT(other, 1e-4) << "the joints still take the style's change";
  }
}

}  // namespace

namespace {

// A table of 2 activities x 2 styles over 70 columns, each cell's means given by `f`.
style::CellTable HandTable(const std::vector<std::int64_t>& counts) {
  style::CellTable t;
  t.contents = 2;
  t.styles = 2;
  t.dims = 70;
  t.count = counts;
  t.mean.resize(4 * 70);
  for (int cell = 0; cell < 4; ++cell)
    for (int j = 0; j < 70; ++j) t.mean[cell * 70 + j] = static_cast<float>(cell * 10 + j * 0.01);
  return t;
}

// A model2 run with a content head, trained briefly on the windows folder `dir`: its folder.
std::string TrainWithContentHead(const std::string& dir, const std::string& name) {
  const auto run = mocap_test::TempDir(name);
  auto mo = TinyModel(ModelKind::kModel2);
  mo.w_content_cls = 1;
  style::Train(dir, run, mo, QuickTraining(2));
  return run;
}

// What the model's own heads read in a transfer, as TransferClip reads it (windows every half
// window): the content clip's activity probabilities (act: per window; activity: their mean)
// and style, and the style clip's style (the largest mean probability).
struct HeadRead {
  std::vector<float> act;
  std::vector<double> activity;
  int from = -1, to = -1;
};
HeadRead ReadByHeads(const style::Model& model, const std::vector<float>& clip,
                     const std::vector<float>& style_clip, int frames) {
  const auto& info = model.info();
  const int T = info.window, D = info.dims;
  auto mean_row = [](const std::vector<float>& p, std::size_t k) {
    std::vector<double> m(k, 0.0);
    const std::size_t rows = p.size() / k;
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t j = 0; j < k; ++j) m[j] += p[r * k + j] / static_cast<double>(rows);
    return m;
  };
  auto arg_max = [](const std::vector<double>& v) {
    return static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
  };
  HeadRead h;
  int count = 0;
  std::vector<float> own, other;
  model.HeadProbabilities(style::CutWindows(clip, frames, D, T, T / 2, &count), &h.act, &own);
  model.HeadProbabilities(style::CutWindows(style_clip, frames, D, T, T / 2, &count), nullptr,
                          &other);
  h.activity = mean_row(h.act, info.content_names.size());
  h.from = arg_max(mean_row(own, info.style_names.size()));
  h.to = arg_max(mean_row(other, info.style_names.size()));
  return h;
}

}  // namespace

TEST(Posture, TheClipsMeanChangeBecomesTheCellsShiftAndItsCourseInTimeStays) {
  constexpr int F = 5, D = 70;
  std::vector<float> content(F * D), clip(F * D);
  for (int f = 0; f < F; ++f)
    for (int j = 0; j < D; ++j) {
      content[f * D + j] = static_cast<float>(0.1 * j + f);
      clip[f * D + j] = content[f * D + j] + static_cast<float>(0.5 + 0.2 * f - 0.01 * j);
    }
  const auto table = HandTable({20, 20, 20, 20});
  // Activity 1 read for sure, from style 0 to style 1: cells 2 (1, 0) and 3 (1, 1), whose means
  // differ by 10 in every column. The transfer's own mean change is 0.5 + 0.2 * 2 - 0.01 j.
  auto out = clip;
  style::ApplyCellPosture(&out, content, F, table, {0.0f, 1.0f}, 0, 1, 1.0);
  for (int f = 0; f < F; ++f)
    for (int j = 0; j < D; ++j) {
      const double own = 0.5 + 0.2 * f - 0.01 * j, own_mean = 0.9 - 0.01 * j;
      const double want = j < 63 ? content[f * D + j] + 10.0 + (own - own_mean) : clip[f * D + j];
      EXPECT_NEAR(out[f * D + j], want, 1e-4) << f << " " << j;
    }
  // Half each activity: activity 0's cells (0 and 1) also differ by 10; at strength 0.5, 5.
  out = clip;
  style::ApplyCellPosture(&out, content, F, table, {0.5f, 0.5f}, 0, 1, 0.5);
  double mean0 = 0;
  for (int f = 0; f < F; ++f) mean0 += (out[f * D + 0] - content[f * D + 0]) / F;
  EXPECT_NEAR(mean0, 5.0, 1e-4);
  // The other way round, 1 to 0: -10.
  out = clip;
  style::ApplyCellPosture(&out, content, F, table, {1.0f, 0.0f}, 1, 0, 1.0);
  mean0 = 0;
  for (int f = 0; f < F; ++f) mean0 += (out[f * D + 7] - content[f * D + 7]) / F;
  EXPECT_NEAR(mean0, -10.0, 1e-4);
}

TEST(Posture, AnActivityWhoseCellsAreThinKeepsTheTransfersOwnChangeForItsShare) {
  constexpr int F = 4, D = 70;
  std::vector<float> content(F * D, 1.0f), clip(F * D, 3.0f);  // own mean change 2
  // Activity 0's cell (0, 1) rests on fewer windows than a posture needs; activity 1's do not.
  const auto table = HandTable({20, style::kPostureMinWindows - 1, 20, 20});
  auto out = clip;
  style::ApplyCellPosture(&out, content, F, table, {1.0f, 0.0f}, 0, 1, 1.0);
  EXPECT_EQ(out, clip) << "a thin cell moves nothing";
  out = clip;
  style::ApplyCellPosture(&out, content, F, table, {0.25f, 0.75f}, 0, 1, 1.0);
  for (int f = 0; f < F; ++f) EXPECT_NEAR(out[f * D + 10], 1.0 + 0.25 * 2 + 0.75 * 10, 1e-4);
  // Sizes and styles are checked.
  EXPECT_THROW(style::ApplyCellPosture(&out, content, F, table, {1.0f}, 0, 1, 1.0),
               mocap::UsageError);
  EXPECT_THROW(style::ApplyCellPosture(&out, content, F, table, {1.0f, 0.0f}, 0, 2, 1.0),
               mocap::UsageError);
  EXPECT_THROW(style::ApplyCellPosture(&out, content, F + 1, table, {1.0f, 0.0f}, 0, 1, 1.0),
               mocap::UsageError);
}

// Whether an activity keeps its timing, from hand-set cell means: the fastest root speed of its
// cells that hold windows, against kTempoMaxTravel (0.25 m/s). A cell without windows holds the
// normalizer's offset (the whole data's mean, here a walking speed), which says nothing of it.
TEST(Tempo, AnActivityTravelsByItsCellsThatHoldWindows) {
  style::CellTable t;
  t.contents = 3;
  t.styles = 2;
  t.dims = 70;
  t.count = {20, 20, 20, 0, 0, 0};
  t.mean.assign(6 * 70, 0.0f);
  auto speed = [&](int cell, float x, float z) {
    t.mean[cell * 70 + mocap::positions70::kRootVelX] = x;
    t.mean[cell * 70 + mocap::positions70::kRootVelZ] = z;
  };
  speed(0, 0.3f, 0.4f);    // walk, style 0: 0.5 m/s
  speed(1, 0.0f, 0.1f);    // walk, style 1: a slow shuffle, 0.1 m/s
  speed(2, 0.12f, 0.16f);  // raise, style 0: 0.2 m/s of sway
  speed(3, 0.0f, 0.6f);    // raise, style 1: no windows; the data's mean
  speed(4, 0.0f, 0.6f);    // wave: no windows at all
  speed(5, 0.0f, 0.6f);
  EXPECT_TRUE(style::ActivityTravels(t, 0)) << "its fastest cell walks";
  EXPECT_FALSE(style::ActivityTravels(t, 1)) << "the empty cell's offset is not its speed";
  EXPECT_TRUE(style::ActivityTravels(t, 2)) << "no window to read it from: keeps its timing";
  t.count[3] = 1;  // one window that moves at 0.6 m/s
  EXPECT_TRUE(style::ActivityTravels(t, 1));
  EXPECT_TRUE(style::ActivityTravels(t, 3)) << "out of range";
  EXPECT_TRUE(style::ActivityTravels(t, -1)) << "out of range";
}

// How long each cell's clips last: the median over the training split and the short clips no
// split holds; the style's tempo is the ratio for the activity the model reads, capped at 1.
TEST(Tempo, ARunStoresItsCellsLengthsAndATransferTakesTheirRatio) {
  constexpr int T = 8, D = 70, N = 48;
  const auto dir = mocap_test::TempDir("style_tempo_data");
  // Window i of a split is a clip of its own: clip i (train) or N + i (val) of the manifest.
  for (const char* split : {"train", "val"}) {
    const bool val = std::string(split) == "val";
    std::vector<float> w(static_cast<std::size_t>(N) * T * D, 0.0f);
    std::vector<std::int32_t> labels(2 * N), prov(2 * N, 0);
    for (int i = 0; i < N; ++i) {
      const int c = i % 2, s = (i / 2) % 3;
      labels[2 * i] = c;
      labels[2 * i + 1] = s;
      prov[2 * i] = val ? N + i : i;
      for (int t = 0; t < T; ++t) {
        float* row = &w[(static_cast<std::size_t>(i) * T + t) * D];
        for (int d = 3; d < 63; ++d)
          row[d] =
              static_cast<float>(std::sin(0.3 * t + 0.2 * d * (c + 1) + i) + 0.8 * s - 0.4 * c);
        // Walks travel forward at 1.2 m/s; runs stand (in this data set).
        row[mocap::positions70::kRootVelZ] = c == 0 ? 1.2f : 0.0f;
      }
    }
    mocap_test::WriteWindowsSplit(dir, split, N, T, D, w, labels, prov);
  }
  mocap_test::WriteTestManifest(dir, "positions70", T, 4, D, N, N, 0, std::vector<float>(D, 0.0f),
                                std::vector<float>(D, 1.0f));
  // The 8 training clips of cell (c, s) last 100 (s + 1) + 10 c + r - 3 frames, r = 0 to 7;
  // four of (run, happy)'s have no length (too few to use); (run, angry) also has three clips
  // too short for a window. The val clips (8 frames) are not looked at.
  auto m = nlohmann::json::parse(mocap::ReadFileToString(dir + "/manifest.json"));
  for (int k = 0; k < 2 * N; ++k) {
    const int i = k % N, c = i % 2, s = (i / 2) % 3, r = i / 6;
    const bool train = k < N;
    int frames = train ? 100 * (s + 1) + 10 * c + r - 3 : T;
    if (train && c == 1 && s == 1 && r >= 4) frames = 0;
    m["clips"].push_back({{"file", "clip" + std::to_string(k) + ".bvh"},
                          {"split", train ? "train" : "val"},
                          {"content", c},
                          {"style", s},
                          {"frames", frames},
                          {"windows", 1}});
  }
  m["skipped"] = nlohmann::json::array();
  for (int i = 0; i < 3; ++i)
    m["skipped"].push_back({{"file", "short" + std::to_string(i) + ".bvh"},
                            {"reason", "shorter than a window of 8 frames"},
                            {"frames", 40},
                            {"content", "run"},
                            {"style", "angry"}});
  m["skipped"].push_back({{"file", "broken.bvh"}, {"reason", "broken.bvh: line 3: no MOTION"}});
  mocap::WriteFileAtomic(dir + "/manifest.json", m.dump());
  const auto run = TrainWithContentHead(dir, "style_tempo_run");
  const auto model = style::Model::Load(run);
  const auto& info = model.info();
  ASSERT_TRUE(info.tempo_ready);
  // cell = content * 3 + style; 8 lengths L - 3 to L + 4: L + 0.5. (run, happy): L - 3 to L, so
  // L - 1.5; (run, angry): 40, 40, 40, L - 3, ..., L + 4, the sixth of 11: L - 1.
  const std::vector<float> medians = {100.5f, 200.5f, 300.5f, 110.5f, 208.5f, 309};
  const std::vector<std::int64_t> clips = {8, 8, 8, 8, 4, 11};
  EXPECT_EQ(info.cells.frames, medians);
  EXPECT_EQ(info.cells.clips, clips);

  // The factor for clips of the val windows, as the model reads them.
  const auto data = style::LoadWindows(dir);
  const int frames = 2 * T;
  auto val_clip = [&](int first) {
    return std::vector<float>(data.val.windows.begin() + first * T * D,
                              data.val.windows.begin() + (first + 2) * T * D);
  };
  double fastest = 1;
  int fast_content = -1, fast_style = -1;
  for (int a = 0; a + 2 <= N; a += 6)
    for (int b = 0; b + 2 <= N; b += 5) {
      const auto content = val_clip(a), style_clip = val_clip(b);
      const double got = style::TempoFactor(model, content, frames, style_clip, frames, -1);
      const auto read = ReadByHeads(model, content, style_clip, frames);
      const auto& pa = read.activity;
      const int from = read.from, to = read.to;
      double log_factor = 0;
      for (int c = 1; c < 2; ++c) {  // walks travel: their share keeps its timing
        if (clips[c * 3 + from] < style::kTempoMinClips ||
            clips[c * 3 + to] < style::kTempoMinClips)
          continue;  // (run, happy): 4 clips
        log_factor += pa[c] * std::log(medians[c * 3 + to] / medians[c * 3 + from]);
      }
      EXPECT_NEAR(got, std::min(1.0, std::exp(log_factor)), 1e-6) << a << " " << b;
      EXPECT_LE(got, 1.0) << "never slower";
      if (got < fastest) {
        fastest = got;
        fast_content = a;
        fast_style = b;
      }
    }
  // The label instead of a style clip; out of range refused.
  const auto c0 = val_clip(0);
  EXPECT_LE(style::TempoFactor(model, c0, frames, {}, 0, 0), 1.0);
  EXPECT_THROW(style::TempoFactor(model, c0, frames, {}, 0, 3), mocap::UsageError);
  ASSERT_LT(fastest, 0.9) << "some pair of the val clips is made faster";

  // `mocap transfer --tempo` plays the content that much faster; --json says by how much.
  const auto bin = mocap_test::MocapBinary();
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  const auto content = val_clip(fast_content), style_clip = val_clip(fast_style);
  mocap::WriteNpy(run + "/content.npy", mocap::NpyType::Float32, {frames, D}, content.data());
  mocap::WriteNpy(run + "/style.npy", mocap::NpyType::Float32, {frames, D}, style_clip.data());
  std::string out;
  ASSERT_EQ(
      mocap_test::Run(bin + " transfer " + run + " --content " + run + "/content.npy" +
                          " --style " + run + "/style.npy -o " + run + "/out.npy --tempo --json -q",
                      &out, false),
      0)
      << out;
  const auto j = nlohmann::json::parse(out.substr(out.find('{')));
  EXPECT_NEAR(j.at("tempo").get<double>(), fastest, 1e-6) << out;
  EXPECT_EQ(j.at("content_frames"), frames);
  const auto written = mocap::ReadNpy(run + "/out.npy");
  int want = 0;
  mocap::RetimePositions70(content, frames, fastest, &want);
  EXPECT_EQ(written.shape[0], want);
  EXPECT_EQ(j.at("frames"), want);
  // `--no-tempo` keeps the content's frames, one for one.
  ASSERT_EQ(mocap_test::Run(bin + " transfer " + run + " --content " + run + "/content.npy" +
                                " --style " + run + "/style.npy -o " + run +
                                "/same.npy --no-tempo --json -q",
                            &out, false),
            0)
      << out;
  EXPECT_EQ(mocap::ReadNpy(run + "/same.npy").shape[0], frames);
  // The choice with the tempo (`mocap tune RUN --tempo on`, adain's preset in training): the
  // candidates are judged on retimed clips, the recipe says so, and `mocap transfer RUN` then
  // retimes with no flag.
  EXPECT_FALSE(info.transfer.tempo);
  style::ChooseOptions co;
  co.tempo = "on";
  co.seconds = 600;
  co.seed = 3;
  const auto recipe = style::ChooseTransfer(run, co);
  ASSERT_TRUE(recipe.chosen);
  EXPECT_EQ(recipe.basis, "clips");
  EXPECT_TRUE(recipe.tempo);
  const auto tuned = style::Model::Load(run);
  EXPECT_TRUE(tuned.info().transfer.tempo);
  EXPECT_TRUE(style::ClipTransferOptions::FromRun(tuned.info()).tempo);
  ASSERT_EQ(mocap_test::Run(bin + " transfer " + run + " --content " + run + "/content.npy" +
                                " --style " + run + "/style.npy -o " + run + "/run.npy --json -q",
                            &out, false),
            0)
      << out;
  const auto jr = nlohmann::json::parse(out.substr(out.find('{')));
  EXPECT_EQ(jr.at("transfer_from"), "run (chosen on validation)");
  EXPECT_NEAR(jr.at("tempo").get<double>(), fastest, 1e-6) << out;
  EXPECT_EQ(mocap::ReadNpy(run + "/run.npy").shape[0], want);
  EXPECT_THROW(
      [&] {
        style::ChooseOptions bad;
        bad.tempo = "maybe";
        style::ChooseTransfer(run, bad);
      }(),
      mocap::UsageError);

  // A run without the lengths refuses, saying what it needs, and writes nothing.
  const auto [plain_dir, plain_run] = TinyPositions70Run("style_tempo_plain");
  EXPECT_NE(mocap_test::Run(bin + " transfer " + plain_run + " --content " + run +
                                "/content.npy --style " + run + "/style.npy -o " + plain_run +
                                "/out.npy --tempo 2>&1",
                            &out, false),
            0);
  EXPECT_NE(out.find("--tempo needs"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(plain_run + "/out.npy"));
}

// A model2 run with a content head on positions70 windows whose (activity, style) cells stand
// apart: 8 windows a cell, each cell's joints offset by its own amount.
TEST(Posture, ARunStoresItsCellsAndATransferTakesTheirShift) {
  constexpr int T = 8, D = 70, N = 48;
  const auto dir = mocap_test::TempDir("style_posture_data");
  std::vector<float> mean(D, 0.0f), sd(D, 1.0f);
  std::vector<float> train;
  std::vector<std::int32_t> train_labels;
  for (const char* split : {"train", "val"}) {
    std::vector<float> w(static_cast<std::size_t>(N) * T * D, 0.0f);
    std::vector<std::int32_t> labels(2 * N), prov(2 * N, 0);
    for (int i = 0; i < N; ++i) {
      const int c = i % 2, s = (i / 2) % 3;
      labels[2 * i] = c;
      labels[2 * i + 1] = s;
      prov[2 * i] = i;
      for (int t = 0; t < T; ++t)
        for (int d = 3; d < 66; ++d)
          w[(static_cast<std::size_t>(i) * T + t) * D + d] =
              static_cast<float>(std::sin(0.3 * t + 0.2 * d * (c + 1) + i) + 0.3 * s - 0.2 * c);
    }
    mocap_test::WriteWindowsSplit(dir, split, N, T, D, w, labels, prov);
    if (std::string(split) == "train") {
      train = w;
      train_labels = labels;
    }
  }
  mocap_test::WriteTestManifest(dir, "positions70", T, 4, D, N, N, 0, mean, sd);
  const auto run = TrainWithContentHead(dir, "style_posture_run");
  const auto model = style::Model::Load(run);
  const auto& info = model.info();
  ASSERT_TRUE(info.posture_ready);
  ASSERT_EQ(info.cells.contents, 2);
  ASSERT_EQ(info.cells.styles, 3);
  ASSERT_EQ(info.cells.dims, D);
  // The table is the training windows' own: the mean over each cell's windows and frames.
  for (int cell = 0; cell < 6; ++cell) {
    EXPECT_EQ(info.cells.count[cell], 8) << cell;
    for (int j = 0; j < D; ++j) {
      double sum = 0;
      int n = 0;
      for (int i = 0; i < N; ++i) {
        if (train_labels[2 * i] * 3 + train_labels[2 * i + 1] != cell) continue;
        for (int t = 0; t < T; ++t) sum += train[(static_cast<std::size_t>(i) * T + t) * D + j];
        n += T;
      }
      EXPECT_NEAR(info.cells.mean[cell * D + j], sum / n, 1e-4) << cell << " " << j;
    }
  }
  // A whole clip of three val windows, in the style of another.
  const auto data = style::LoadWindows(dir);
  const int frames = 3 * T;
  std::vector<float> clip(data.val.windows.begin(), data.val.windows.begin() + frames * D);
  std::vector<float> style_clip(data.val.windows.begin() + 8 * T * D,
                                data.val.windows.begin() + (8 * T + frames) * D);
  style::ClipTransferOptions o;
  o.residual = true;
  o.stance_root = false;
  const auto plain = style::TransferClip(model, clip, frames, style_clip, frames, -1, o);
  o.posture = true;
  const auto kept = style::TransferClip(model, clip, frames, style_clip, frames, -1, o);
  // The two steps TransferClip is made of give the same, the parts made with the own decode too.
  const auto parts =
      style::PrepareClipTransfer(model, clip, frames, style_clip, frames, -1, o, true);
  EXPECT_EQ(style::FinishClipTransfer(model, parts, clip, frames, o), kept);
  // What the model reads: the activity (mean of its head over the clip's windows) and the styles.
  const auto read = ReadByHeads(model, clip, style_clip, frames);
  ASSERT_EQ(read.act.size(), static_cast<std::size_t>(2 * (read.act.size() / 2)));
  const auto& pa = read.activity;
  const int from = read.from, to = read.to;
  double moved = 0;
  for (int j = 3; j < 63; ++j) {
    double change = 0, want = 0;
    for (int f = 0; f < frames; ++f) change += (kept[f * D + j] - clip[f * D + j]) / frames;
    for (int c = 0; c < 2; ++c)
      want +=
          pa[c] * (info.cells.mean[(c * 3 + to) * D + j] - info.cells.mean[(c * 3 + from) * D + j]);
    EXPECT_NEAR(change, want, 1e-4) << j;
    // The course in time is the plain transfer's.
    for (int f = 1; f < frames; ++f)
      EXPECT_NEAR(kept[f * D + j] - kept[j], plain[f * D + j] - plain[j], 1e-4) << f << " " << j;
    moved = std::max(moved, std::abs(double(kept[j] - plain[j])));
  }
  if (from != to) {
    EXPECT_GT(moved, 1e-3) << "the posture moves the transfer";
  }
  // At strength 0 the residual transfer is the content clip, posture or not.
  o.strength = 0;
  const auto none = style::TransferClip(model, clip, frames, style_clip, frames, -1, o);
  for (int j = 0; j < 63; ++j) EXPECT_NEAR(none[j], clip[j], 1e-5) << j;

  // `mocap transfer --posture` refuses a run without heads or cells, saying what it needs.
  const auto bin = mocap_test::MocapBinary();
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  const auto [plain_dir, plain_run] = TinyPositions70Run("style_posture_plain");
  const auto npy = plain_run + "/clip.npy";
  mocap::WriteNpy(npy, mocap::NpyType::Float32, {T, D}, data.val.windows.data());
  std::string out;
  EXPECT_NE(mocap_test::Run(bin + " transfer " + plain_run + " --content " + npy + " --style " +
                                npy + " -o " + plain_run + "/out.npy --posture 2>&1",
                            &out, false),
            0);
  EXPECT_NE(out.find("--posture needs"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(plain_run + "/out.npy"));
  // On the run with cells, --json says which was used.
  const auto npy2 = run + "/clip.npy";
  mocap::WriteNpy(npy2, mocap::NpyType::Float32, {frames, D}, clip.data());
  ASSERT_EQ(mocap_test::Run(bin + " transfer " + run + " --content " + npy2 + " --style " + npy2 +
                                " -o " + run + "/out.npy --posture --json -q",
                            &out, false),
            0)
      << out;
  EXPECT_EQ(nlohmann::json::parse(out.substr(out.find('{'))).at("posture"), true) << out;
}
