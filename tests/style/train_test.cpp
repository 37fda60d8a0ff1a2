// Training through the public API on a tiny synthetic windows folder: reproducibility, resume
// equals an unbroken run, early stopping, the run folder's files, loading errors and the
// stitching of long clips (a loaded model's own calls: model_test.cpp). No torch in this file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "style/data.h"
#include "style/model.h"
#include "style/trainer.h"
#include "support/sinusoid_windows.h"
#include "support/test_support.h"
#include "support/tiny_model.h"

namespace {

namespace fs = std::filesystem;
using style::ModelKind;

constexpr int kT = mocap_test::kSinusoidT, kD = mocap_test::kSinusoidD;

const auto Tiny = &mocap_test::TinyModel;
const auto MakeWindows = &mocap_test::SmallTrainingWindows;

const auto Quick = &mocap_test::QuickTraining;

std::vector<std::string> TrainRows(const std::string& run) {
  std::ifstream in(run + "/log.csv");
  std::vector<std::string> rows;
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("train,", 0) == 0) rows.push_back(line);
  return rows;
}

TEST(Train, SameSeedSameLossesAndRunFolderFiles) {
  const auto data = MakeWindows("style_data_seed");
  const auto a = mocap_test::TempDir("style_run_seed_a"),
             b = mocap_test::TempDir("style_run_seed_b");
  const auto r = style::Train(data, a, Tiny(ModelKind::kModel2), Quick(2));
  style::Train(data, b, Tiny(ModelKind::kModel2), Quick(2));
  EXPECT_EQ(r.epochs_done, 2);
  EXPECT_EQ(r.steps, 10);
  EXPECT_EQ(r.stop_reason, "epochs");
  EXPECT_EQ(TrainRows(a).size(), 10u);
  EXPECT_EQ(TrainRows(a), TrainRows(b));
  for (const char* f : {"checkpoint.pt", "model.pt", "log.csv", "loss.png"})
    EXPECT_TRUE(fs::exists(fs::path(a) / f)) << f;
  // A second train into the same folder is refused.
  EXPECT_THROW(style::Train(data, a, Tiny(ModelKind::kModel2), Quick(2)), mocap::UsageError);
}

// Reconstruction of two fixed windows by a checkpoint file (or a run folder's model.pt).
std::vector<float> ProbeFile(const std::string& checkpoint) {
  const auto m = style::Model::Load(checkpoint);
  std::vector<float> w(2 * kT * kD);
  for (std::size_t i = 0; i < w.size(); ++i) w[i] = 5.0f + std::sin(0.1f * static_cast<float>(i));
  return m.Reconstruct(w);
}

std::vector<float> Probe(const std::string& run) { return ProbeFile(run + "/checkpoint.pt"); }

TEST(Train, ResumeAfterAStopMidEpochEqualsAnUnbrokenRun) {
  const auto data = MakeWindows("style_data_resume");
  const auto full = mocap_test::TempDir("style_run_full");
  style::Train(data, full, Tiny(ModelKind::kModel2), Quick(3));
  // Stopped after 7 steps (mid second epoch), with its checkpoint; then resumed.
  const auto part = mocap_test::TempDir("style_run_part");
  auto t = Quick(3);
  t.max_steps = 7;
  const auto r1 = style::Train(data, part, Tiny(ModelKind::kModel2), t);
  EXPECT_EQ(r1.stop_reason, "max steps");
  EXPECT_EQ(r1.steps, 7);
  style::ResumeOptions ro;
  ro.max_steps = 0;
  const auto r2 = style::Resume(part, ro);
  EXPECT_EQ(r2.steps, 15);
  EXPECT_EQ(TrainRows(part), TrainRows(full));
  const auto a = Probe(full), b = Probe(part);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-6) << i;
}

// Trains one epoch with `o` and checks the log's header, and that every row has its columns.
std::string TrainAndCheckHeader(const std::string& name, const style::ModelOptions& o,
                                const std::string& expected) {
  const auto run = mocap_test::TempDir(name);
  style::Train(MakeWindows(name + "_data"), run, o, Quick(1));
  std::ifstream in(run + "/log.csv");
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_EQ(header, expected);
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), std::count(row.begin(), row.end(), ','))
      << row;
  return run;
}

TEST(Train, Model2ExtraTermsAreLoggedUnderTheirOwnNames) {
  // --w-cycle, --w-content-adv and --w-content-cls add terms: the log header names every
  // column of every row, and the options survive the checkpoint.
  auto o = Tiny(ModelKind::kModel2);
  o.w_cycle = 1;
  o.w_content_adv = 0.5;
  auto m = style::Model::Load(TrainAndCheckHeader(
      "style_run_terms", o,
      "phase,epoch,step,total,rec,vel,d_prior,d_style,c_style,d_content,cycle"));
  EXPECT_EQ(m.info().options.w_content_adv, 0.5);
  EXPECT_EQ(m.info().options.w_cycle, 1.0);
  o.w_content_adv = 0;
  o.w_content_cls = 2;
  m = style::Model::Load(TrainAndCheckHeader("style_run_terms_cls", o,
                                             "phase,epoch,step,total,rec,vel,d_prior,d_style,"
                                             "c_style,c_content,cycle,cycle_content"));
  EXPECT_EQ(m.info().options.w_content_cls, 2.0);
  // Both content terms need content labels: here every content label is unknown (-1).
  const auto unlabeled = MakeWindows("style_data_nocontent");
  for (const char* split : {"train", "val"}) {
    const std::string path = unlabeled + "/" + split + "/labels.npy";
    const auto l = mocap::ReadNpy(path);
    std::vector<std::int32_t> v(l.i32(), l.i32() + l.size());
    for (std::size_t i = 0; i < v.size(); i += 2) v[i] = -1;
    mocap::WriteNpy(path, mocap::NpyType::Int32, l.shape, v.data());
  }
  for (int term = 0; term < 2; ++term) {
    auto c = Tiny(ModelKind::kModel2);
    (term == 0 ? c.w_content_adv : c.w_content_cls) = 0.5;
    try {
      style::Train(unlabeled, mocap_test::TempDir("style_run_nocontent"), c, Quick(1));
      ADD_FAILURE() << "trained a content term without content labels";
    } catch (const mocap::UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("content labels"), std::string::npos) << e.what();
    }
  }
  // Without them the same folder trains.
  EXPECT_NO_THROW(style::Train(unlabeled, mocap_test::TempDir("style_run_nocontent_ok"),
                               Tiny(ModelKind::kModel2), Quick(1)));
}

TEST(Train, InitStartsFromAnotherRunsWeightsAndNewHeadsFresh) {
  const auto data = MakeWindows("style_data_init");
  const auto base = mocap_test::TempDir("style_run_init_base");
  style::Train(data, base, Tiny(ModelKind::kModel2), Quick(2));
  // Fine-tune with a new head and a learning rate too small to move anything in one step: the
  // shared weights are the base model's, so it reconstructs exactly as the base model.pt does.
  auto o = Tiny(ModelKind::kModel2);
  o.w_content_cls = 1;
  auto t = Quick(2);
  t.lr = 1e-30;
  t.max_steps = 1;
  style::TrainHooks hooks;
  hooks.init_from = base;
  const auto ft = mocap_test::TempDir("style_run_init_ft");
  const auto r = style::Train(data, ft, o, t, hooks);
  EXPECT_EQ(r.steps, 1);
  ASSERT_FALSE(r.init_fresh.empty());
  for (const auto& name : r.init_fresh) EXPECT_EQ(name.rfind("c_content.", 0), 0u) << name;
  EXPECT_GT(r.init_copied, 10);
  const auto a = ProbeFile(base + "/model.pt"), b = ProbeFile(ft + "/checkpoint.pt");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-5) << i;
  // Against a fresh initialization the reconstruction differs (the copy is what made it equal).
  const auto fresh = mocap_test::TempDir("style_run_init_fresh");
  style::Train(data, fresh, o, t);
  const auto c = ProbeFile(fresh + "/checkpoint.pt");
  double diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff = std::max(diff, std::abs(double(a[i] - c[i])));
  EXPECT_GT(diff, 1e-3);
  // Refused: another kind, a missing run, windows with other statistics.
  const auto bad = [&](const std::string& from, const std::string& windows, ModelKind kind,
                       const std::string& expect) {
    style::TrainHooks h;
    h.init_from = from;
    try {
      style::Train(windows, mocap_test::TempDir("style_run_init_bad"), Tiny(kind), t, h);
      ADD_FAILURE() << "initialized from " << from;
    } catch (const mocap::Error& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  bad(base, data, ModelKind::kModel1, "same kind");
  bad(base + "/nothing-here", data, ModelKind::kModel2, "no such checkpoint");
  const auto other = MakeWindows("style_data_init_other");
  auto manifest = nlohmann::json::parse(mocap::ReadFileToString(other + "/manifest.json"));
  manifest["stats"]["std"] = std::vector<float>(kD, 2.0f);
  mocap::WriteFileAtomic(other + "/manifest.json", manifest.dump());
  bad(base, other, ModelKind::kModel2, "normalization statistics");
}

TEST(Train, MemoryMappedWindowsTrainExactlyLikeWindowsInRam) {
  // The default reads batches from the memory-mapped .npy; --in-memory loads the split first.
  // Same bytes, same normalization: the logs and weights must be identical.
  const auto data = MakeWindows("style_data_mmap");
  const auto mapped = mocap_test::TempDir("style_run_mapped");
  const auto ram = mocap_test::TempDir("style_run_ram");
  const auto r1 = style::Train(data, mapped, Tiny(ModelKind::kModel2), Quick(2));
  style::TrainHooks in_memory;
  in_memory.in_memory = true;
  const auto r2 = style::Train(data, ram, Tiny(ModelKind::kModel2), Quick(2), in_memory);
  EXPECT_EQ(TrainRows(mapped), TrainRows(ram));
  EXPECT_EQ(r1.weights_fnv, r2.weights_fnv);
  EXPECT_NE(r1.weights_fnv, 0u);
  // The source itself: gathered rows are the file's rows, normalized.
  const auto d = style::LoadWindows(data);
  const auto src = style::WindowSource::Open(style::LoadWindowsManifest(data), "train", false);
  ASSERT_EQ(src.count(), d.train.count);
  const std::int64_t idx[3] = {5, 0, 23};
  std::vector<float> got(3 * kT * kD);
  src.Gather(idx, 3, d.normalizer, got.data());
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < kT * kD; ++j) {
      const int f = j % kD;
      const float want =
          (d.train.windows[idx[k] * kT * kD + j] - d.normalizer.a[f]) / d.normalizer.b[f];
      ASSERT_EQ(got[k * kT * kD + j], want) << k << " " << j;
    }
  EXPECT_EQ(src.style(), d.train.style);
  EXPECT_THROW(src.GatherRange(20, 25, d.normalizer, got.data()), mocap::Error);
}

TEST(Train, ResumeAfterAKillLosesOnlyThePartialEpoch) {
  // A run killed mid-epoch keeps its last end-of-epoch checkpoint (and log rows past it):
  // emulate with a one-epoch run whose log has extra rows, then resume to three epochs.
  const auto data = MakeWindows("style_data_kill");
  const auto full = mocap_test::TempDir("style_run_kill_full");
  style::Train(data, full, Tiny(ModelKind::kSaae), Quick(3));
  const auto part = mocap_test::TempDir("style_run_kill_part");
  style::Train(data, part, Tiny(ModelKind::kSaae), Quick(1));
  {
    std::ofstream log(part + "/log.csv", std::ios::app);
    log << "train,1,6,999,1,1,1\ntrain,1,7,999,1,1,1\n";
  }
  style::ResumeOptions ro;
  ro.epochs = 3;
  style::Resume(part, ro);
  EXPECT_EQ(TrainRows(part), TrainRows(full));
  const auto a = Probe(full), b = Probe(part);
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-6) << i;
}

TEST(Train, EarlyStoppingAndTimeBudget) {
  const auto data = MakeWindows("style_data_early");
  auto t = Quick(50);
  t.patience = 1;
  t.lr = 0.5;  // far too high: validation stops improving at once
  const auto r =
      style::Train(data, mocap_test::TempDir("style_run_early"), Tiny(ModelKind::kSvae), t);
  EXPECT_EQ(r.stop_reason, "early stop");
  EXPECT_LT(r.epochs_done, 50);
  auto b = Quick(1000);
  b.time_budget_min = 0.5 / 60;  // half a second
  const auto r2 =
      style::Train(data, mocap_test::TempDir("style_run_budget"), Tiny(ModelKind::kSaae), b);
  EXPECT_EQ(r2.stop_reason, "time budget");
  EXPECT_LT(r2.epochs_done, 1000);
}

TEST(Train, BadInputsGiveClearErrors) {
  EXPECT_THROW(style::LoadWindows(mocap_test::TempDir("style_empty")), mocap::Error);
  const auto data = MakeWindows("style_data_bad");
  auto bad = Tiny(ModelKind::kClassifier);
  bad.target = "mood";
  EXPECT_THROW(style::Train(data, mocap_test::TempDir("style_run_bad"), bad, Quick(1)),
               mocap::UsageError);
  // The kinematic content term measures hands in metres: windows of another layout are refused
  // before anything is written.
  auto kin = Tiny(ModelKind::kAdain);
  kin.w_cycle = 1;
  kin.w_content_kin = 1;
  const auto kin_run = mocap_test::TempDir("style_run_kin");
  try {
    style::Train(data, kin_run, kin, Quick(1));
    FAIL() << "custom windows were accepted";
  } catch (const mocap::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("positions70"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(kin_run + "/checkpoint.pt"));
  // Corrupt checkpoint: truncated.
  const auto run = mocap_test::TempDir("style_run_trunc");
  style::Train(data, run, Tiny(ModelKind::kSaae), Quick(1));
  const auto bytes = mocap::ReadFileToString(run + "/checkpoint.pt");
  mocap::WriteFileAtomic(run + "/checkpoint.pt", bytes.substr(0, bytes.size() / 2));
  try {
    style::Resume(run);
    FAIL();
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint.pt"), std::string::npos) << e.what();
  }
}

TEST(Stitch, CutThenBlendGivesTheClipBack) {
  const int frames = 23, dims = 2, window = 8, hop = 3;
  std::vector<float> clip(frames * dims);
  for (std::size_t i = 0; i < clip.size(); ++i) clip[i] = static_cast<float>(i) * 0.5f;
  int n = 0;
  const auto w = style::CutWindows(clip, frames, dims, window, hop, &n);
  EXPECT_EQ(n, 6);  // starts 0 3 6 9 12 and the last aligned to the end at 15
  EXPECT_EQ(w[((n - 1) * window + window - 1) * dims], clip[(frames - 1) * dims]);
  const auto back = style::BlendWindows(w, n, frames, dims, window, hop);
  for (std::size_t i = 0; i < clip.size(); ++i) EXPECT_NEAR(back[i], clip[i], 1e-5);
  // A clip shorter than a window is padded, then cut back.
  const auto s = style::CutWindows(std::vector<float>(3 * dims, 1.0f), 3, dims, window, hop, &n);
  EXPECT_EQ(n, 1);
  EXPECT_EQ(style::BlendWindows(s, n, 3, dims, window, hop).size(), 6u);
}

}  // namespace

namespace {

TEST(Cli, TrainResumeGenerateAndErrors) {
  const auto bin = mocap_test::MocapBinary();
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  const auto data = MakeWindows("style_data_cli");
  const auto run = mocap_test::TempDir("style_run_cli") + "/run";
  const std::string tiny = " --hidden 8 --code 4 --style-dim 2 --batch 8 -q";
  std::string out;
  ASSERT_EQ(mocap_test::Run(bin + " train --model model2 --preset paper --data " + data + " -o " +
                                run + " --epochs 1 --json" + tiny,
                            &out, false),
            0)
      << out;
  EXPECT_EQ(nlohmann::json::parse(out).at("epochs"), 1);
  ASSERT_EQ(mocap_test::Run(bin + " train --resume " + run + " --epochs 2 -q", &out), 0) << out;
  const auto gen = mocap_test::TempDir("style_gen_cli");
  ASSERT_EQ(
      mocap_test::Run(bin + " generate " + run + " -n 4 --style angry --no-bvh -q -o " + gen, &out),
      0)
      << out;
  EXPECT_EQ(mocap::ReadNpy(gen + "/windows.npy").shape, (std::vector<std::int64_t>{4, kT, kD}));
  // Errors: unknown style (usage, 2), a damaged checkpoint (bad input, 1), one line each.
  EXPECT_EQ(mocap_test::Run(bin + " generate " + run + " --style sad -o " + gen, &out), 2);
  EXPECT_NE(out.find("unknown style 'sad'"), std::string::npos) << out;
  EXPECT_EQ(mocap_test::Run(bin + " generate " + run + " --no-bvh --rig rig.bvh -o " + gen, &out),
            2);
  EXPECT_NE(out.find("--rig writes BVH files; drop --no-bvh"), std::string::npos) << out;
  // --init: a new run from this one's weights; the JSON says what was copied and what is new.
  ASSERT_EQ(mocap_test::Run(bin + " train --model model2 --init " + run + " --data " + data +
                                " -o " + run + "-ft --w-content-cls 1 --max-steps 2 --json" + tiny,
                            &out, false),
            0)
      << out;
  const auto init = nlohmann::json::parse(out).at("init");
  EXPECT_GT(init.at("copied").get<int>(), 10);
  EXPECT_FALSE(init.at("fresh").empty());
  EXPECT_EQ(mocap_test::Run(bin + " train --resume " + run + " --init " + run, &out), 2);
  EXPECT_NE(out.find("--init starts a new run"), std::string::npos) << out;
  mocap::WriteFileAtomic(run + "/model.pt", "garbage");
  EXPECT_EQ(mocap_test::Run(bin + " generate " + run + " -o " + gen, &out), 1);
  EXPECT_NE(out.find("not a readable checkpoint"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

// The one command (adain, the transfer preset) on windows that are not positions70, and with
// --w-cycle 0: the preset's terms that such a run cannot have are left out, not refused. Given
// by hand, the same terms are refused with the reason. log.csv's header names the terms a run
// trained with.
TEST(Cli, ThePresetLeavesOutTheTermsARunCannotHave) {
  const auto bin = mocap_test::MocapBinary();
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  const auto data = MakeWindows("style_data_preset_terms");  // custom layout, content labels
  const auto dir = mocap_test::TempDir("style_run_preset_terms");
  const std::string tiny = " --hidden 8 --code 4 --batch 8 --max-steps 2 -q";
  auto header = [](const std::string& run) {
    std::ifstream in(run + "/log.csv");
    std::string line;
    std::getline(in, line);
    return "," + line + ",";
  };
  std::string out;
  ASSERT_EQ(mocap_test::Run(bin + " train --data " + data + " -o " + dir + "/plain" + tiny, &out),
            0)
      << out;
  EXPECT_NE(header(dir + "/plain").find(",cell,"), std::string::npos) << header(dir + "/plain");
  EXPECT_EQ(header(dir + "/plain").find(",ground,"), std::string::npos) << header(dir + "/plain");
  ASSERT_EQ(mocap_test::Run(
                bin + " train --data " + data + " -o " + dir + "/nocycle --w-cycle 0" + tiny, &out),
            0)
      << out;
  for (const char* term : {",cycle,", ",cell,", ",ground,"})
    EXPECT_EQ(header(dir + "/nocycle").find(term), std::string::npos) << header(dir + "/nocycle");
  EXPECT_EQ(mocap_test::Run(
                bin + " train --data " + data + " -o " + dir + "/ground --w-ground 1" + tiny, &out),
            2);
  EXPECT_NE(out.find("--w-ground measures joints in metres"), std::string::npos) << out;
  EXPECT_EQ(mocap_test::Run(bin + " train --data " + data + " -o " + dir + "/cell --w-cycle 0" +
                                " --w-cell 1" + tiny,
                            &out),
            2);
  EXPECT_NE(out.find("--w-cell needs the cycle term"), std::string::npos) << out;
}

// Issue 16's rough edges of train, classify and decode, as a script meets them.
TEST(Cli, ProgressResumeExpectAndReportsForScripts) {
  const auto bin = mocap_test::MocapBinary();
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  const auto data = MakeWindows("style_data_edges");
  const auto dir = mocap_test::TempDir("style_run_edges");
  const auto run = dir + "/run";
  const std::string tiny = " --hidden 8 --code 4 --style-dim 2 --batch 8";
  std::string out;
  // Stopped inside the first epoch: no validation yet, said in words (not "inf at epoch 0").
  ASSERT_EQ(mocap_test::Run(bin + " train --model model2 --preset paper --data " + data + " -o " +
                                run + " --max-steps 1" + tiny + " 2>" + dir + "/first.log",
                            &out, false),
            0);
  const auto first = mocap::ReadFileToString(dir + "/first.log");
  EXPECT_NE(first.find("no epoch finished"), std::string::npos) << first;
  EXPECT_EQ(first.find("inf"), std::string::npos) << first;
  // A log that is not a terminal gets plain lines: no carriage return, no escape code.
  EXPECT_EQ(first.find('\r'), std::string::npos) << first;
  EXPECT_EQ(first.find('\033'), std::string::npos) << first;
  // A budgeted run, then --resume with more epochs and no budget: it runs to the epochs (the
  // first run's budget does not carry over).
  fs::remove_all(run);
  ASSERT_EQ(mocap_test::Run(bin + " train --model model2 --preset paper --data " + data + " -o " +
                                run + " --epochs 2 --time-budget 5 -q" + tiny,
                            &out),
            0)
      << out;
  ASSERT_EQ(mocap_test::Run(bin + " train --resume " + run + " --epochs 4 --patience 0 --json",
                            &out, false),
            0)
      << out;
  auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("epochs"), 4);
  EXPECT_EQ(j.at("stop"), "epochs");
  // classify --expect: a miss says what was found, on standard error, even with --quiet; an
  // unknown label is a usage error.
  const auto clf = dir + "/clf";
  ASSERT_EQ(mocap_test::Run(bin + " train --model classifier --data " + data + " -o " + clf +
                                " --epochs 1 -q --hidden 8 --batch 8",
                            &out),
            0)
      << out;
  const auto npy = dir + "/clip.npy";
  const auto w = style::LoadWindows(data);
  mocap::WriteNpy(npy, mocap::NpyType::Float32, {kT, kD}, w.train.windows.data());
  ASSERT_EQ(mocap_test::Run(bin + " classify " + clf + " " + npy + " --json", &out, false), 0);
  const std::string got = nlohmann::json::parse(out)[0].at("label");
  const std::string other = got == "calm" ? "angry" : "calm";
  EXPECT_EQ(
      mocap_test::Run(bin + " classify " + clf + " " + npy + " --expect " + got + " -q", &out), 0);
  EXPECT_EQ(out, "");
  EXPECT_EQ(
      mocap_test::Run(bin + " classify " + clf + " " + npy + " --expect " + other + " -q", &out),
      1);
  EXPECT_NE(out.find("expected '" + other + "', got '" + got + "'"), std::string::npos) << out;
  EXPECT_EQ(mocap_test::Run(bin + " classify " + clf + " " + npy + " --expect sad -q", &out), 2);
  EXPECT_NE(out.find("calm, happy, angry"), std::string::npos) << out;
}

// The transfer preset chooses the run's default transfer on the validation split and stores it
// in both checkpoint files; TransferClip's FromRun and `mocap transfer RUN` use it, and flags
// override it.
TEST(Train, TheChosenTransferIsStoredAndUsedByDefault) {
  const auto data = MakeWindows("style_data_select");
  const auto run = mocap_test::TempDir("style_run_select");
  fs::remove_all(run);
  auto t = Quick(3);
  t.select_transfer = true;
  const auto r = style::Train(data, run, Tiny(ModelKind::kModel2), t);
  ASSERT_TRUE(r.transfer.chosen);
  // On whole validation clips (the folder has their provenance): 200 pairs drawn from them.
  EXPECT_EQ(r.transfer.basis, "clips");
  EXPECT_EQ(r.transfer.pairs, 200);
  EXPECT_EQ(r.transfer.candidates.size(), 10u);
  {
    // Without the validation split's provenance, on its windows: each of the 9 with a partner.
    const auto bare = mocap_test::TempDir("style_data_select_bare");
    fs::remove_all(bare);
    fs::copy(data, bare, fs::copy_options::recursive);
    fs::remove(fs::path(bare) / "val" / "provenance.npy");
    const auto run2 = mocap_test::TempDir("style_run_select_bare");
    fs::remove_all(run2);
    const auto w = style::Train(bare, run2, Tiny(ModelKind::kModel2), t);
    ASSERT_TRUE(w.transfer.chosen);
    EXPECT_EQ(w.transfer.basis, "windows");
    EXPECT_EQ(w.transfer.pairs, 9);
    EXPECT_EQ(w.transfer.candidates.size(), 10u);
  }
  EXPECT_TRUE(r.transfer.mode == "decode" || r.transfer.mode == "residual");
  EXPECT_GE(r.transfer.strength, 0.5);
  EXPECT_LE(r.transfer.strength, 1.5);
  for (const char* file : {"model.pt", "checkpoint.pt"}) {
    const auto m = style::Model::Load(run + "/" + file);
    SCOPED_TRACE(file);
    EXPECT_TRUE(m.info().transfer.chosen);
    EXPECT_EQ(m.info().transfer.mode, r.transfer.mode);
    EXPECT_DOUBLE_EQ(m.info().transfer.strength, r.transfer.strength);
  }
  const auto model = style::Model::Load(run);
  const auto from_run = style::ClipTransferOptions::FromRun(model.info());
  EXPECT_EQ(from_run.residual, r.transfer.mode == "residual");
  EXPECT_DOUBLE_EQ(from_run.strength, r.transfer.strength);
  // A clip of 25 frames.
  const auto w = style::LoadWindows(data);
  std::vector<float> clip(w.val.windows.begin(), w.val.windows.begin() + 25 * kD);
  style::ClipTransferOptions manual;
  manual.residual = r.transfer.mode == "residual";
  manual.strength = r.transfer.strength;
  EXPECT_EQ(style::TransferClip(model, clip, 25, clip, 25, -1, from_run),
            style::TransferClip(model, clip, 25, clip, 25, -1, manual));
  // The CLI says which transfer it used.
  const auto bin = mocap_test::MocapBinary();
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  const auto npy = run + "/clip.npy";
  mocap::WriteNpy(npy, mocap::NpyType::Float32, {25, kD}, clip.data());
  std::string out;
  ASSERT_EQ(mocap_test::Run(bin + " transfer " + run + " --content " + npy + " --style " + npy +
                                " -o " + run + "/out.npy --json",
                            &out, false),
            0)
      << out;
  auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("transfer"), r.transfer.mode);
  EXPECT_DOUBLE_EQ(j.at("strength").get<double>(), r.transfer.strength);
  EXPECT_EQ(j.at("transfer_from"), "run (chosen on validation)");
  const auto written = mocap::ReadNpy(run + "/out.npy");
  const auto expect = style::TransferClip(model, clip, 25, clip, 25, -1, from_run);
  EXPECT_EQ(std::vector<float>(written.f32(), written.f32() + written.size()), expect);
  ASSERT_EQ(mocap_test::Run(bin + " transfer " + run + " --content " + npy + " --style " + npy +
                                " -o " + run + "/out.npy --decode --strength 1 --json",
                            &out, false),
            0)
      << out;
  j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("transfer"), "decode");
  EXPECT_EQ(j.at("transfer_from"), "flags");
}

}  // namespace
