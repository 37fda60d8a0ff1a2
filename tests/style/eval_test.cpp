// The evaluation (style/evaluate.h) on a tiny synthetic windows folder with tiny models trained
// for a few steps: report keys and ranges, determinism in the seed, clear errors, and a sanity
// truth of the likelihood with the metrics directly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "clip_eval.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "mocap/synth.h"
#include "mocap/windows.h"
#include "stitch.h"
#include "style/evaluate.h"
#include "style/model.h"
#include "style/trainer.h"
#include "support/sinusoid_windows.h"
#include "support/test_support.h"
#include "support/tiny_model.h"

namespace {

namespace fs = std::filesystem;
using style::ModelKind;

constexpr int kT = mocap_test::kSinusoidT, kD = mocap_test::kSinusoidD;

std::string MakeEvalWindows(const std::string& name, int window = kT) {
  return mocap_test::MakeSinusoidWindows(name, 30, 12, 18, 0.05, window);
}

std::string TrainTiny(const std::string& data, const std::string& name, ModelKind kind,
                      const std::string& target = "style") {
  auto o = mocap_test::TinyModel(kind);
  o.hidden = 12;
  o.target = target;
  style::TrainOptions t;
  t.epochs = 3;
  t.batch = 10;
  t.lr = 5e-3;
  t.seed = 3;
  t.patience = 0;
  const auto run = mocap_test::TempDir(name);
  fs::remove_all(run);
  style::Train(data, run, o, t);
  return run;
}

struct Fixture {
  std::string data, svae, model1, model2, style_clf, content_clf;
};

const Fixture& Shared() {
  static const Fixture f = [] {
    Fixture x;
    x.data = MakeEvalWindows("eval_data");
    x.svae = TrainTiny(x.data, "eval_svae", ModelKind::kSvae);
    x.model1 = TrainTiny(x.data, "eval_model1", ModelKind::kModel1);
    x.model2 = TrainTiny(x.data, "eval_model2", ModelKind::kModel2);
    x.style_clf = TrainTiny(x.data, "eval_style_clf", ModelKind::kClassifier, "style");
    x.content_clf = TrainTiny(x.data, "eval_content_clf", ModelKind::kClassifier, "content");
    return x;
  }();
  return f;
}

style::EvalOptions Small(std::uint64_t seed) {
  style::EvalOptions e;
  e.n_generate = 30;
  e.n_test = 18;
  e.seed = seed;
  e.compute.threads = 2;
  return e;
}

bool FiniteJson(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() && std::isfinite(j[key].get<double>());
}

TEST(Eval, ReportHasEveryNumberFiniteAndInRange) {
  const auto& f = Shared();
  const auto data = style::LoadWindows(f.data);
  const auto ev =
      style::Evaluate(data, {f.svae, f.model1, f.model2}, f.style_clf, f.content_clf, Small(5));
  ASSERT_EQ(ev.models.size(), 3u);
  EXPECT_EQ(ev.likelihood_every, 1);  // T = 10: max(1, T / 10)
  EXPECT_EQ(ev.test_windows, 18);
  EXPECT_EQ(ev.truth_windows, 30);
  const auto j = nlohmann::json::parse(style::EvaluationJson(ev));
  for (const char* k : {"data", "protocol", "style_classifier", "content_classifier", "models"})
    EXPECT_TRUE(j.contains(k)) << k;
  const double st = j["style_classifier"]["true"]["accuracy"];
  EXPECT_GE(st, 0.0);
  EXPECT_LE(st, 1.0);
  for (const auto& m : j["models"]) {
    for (const char* k :
         {"g2t", "t2g", "reconstruction_mse", "style_accuracy_true", "content_accuracy_true"})
      EXPECT_TRUE(FiniteJson(m, k)) << m["kind"] << " " << k;
    EXPECT_TRUE(FiniteJson(m["parzen"], "mean"));
    EXPECT_TRUE(FiniteJson(m["parzen"], "std"));
    EXPECT_GE(m["g2t"].get<double>(), 0.0);
    if (m["kind"] == "svae") {
      EXPECT_TRUE(m["style_accuracy_transfer"].is_null());
      continue;
    }
    for (const char* k : {"style_accuracy_transfer", "content_accuracy_transfer",
                          "style_accuracy_reconstruction", "content_accuracy_reconstruction"}) {
      ASSERT_TRUE(FiniteJson(m, k)) << m["kind"] << " " << k;
      EXPECT_GE(m[k].get<double>(), 0.0);
      EXPECT_LE(m[k].get<double>(), 1.0);
    }
    EXPECT_EQ(m["style_transfer"]["total"], 18);
  }
  EXPECT_EQ(j["models"][2]["style_code"], 2);
  // Files.
  const auto out = mocap_test::TempDir("eval_out");
  const auto files = style::WriteEvaluation(out, ev);
  for (const std::string& name :
       {std::string("eval.json"), std::string("eval.md"), std::string("style_confusion_true.png"),
        std::string("content_confusion_true.png"), ev.models[2].name + "_style_accuracy.png",
        ev.models[1].name + "_content_confusion.png"})
    EXPECT_TRUE(fs::exists(fs::path(out) / name)) << name;
  EXPECT_FALSE(fs::exists(fs::path(out) / (ev.models[0].name + "_style_accuracy.png")));
  EXPECT_NE(style::EvaluationTable(ev).find("model2 (2-dim)"), std::string::npos);
}

// Whole clips: a transfer at strength 0 of the residual is the content clip itself, so the
// clip rows must score exactly what the classifiers say of the content clips: the content kept
// as often as the content classifier reads them right, the style "hit" only where the style
// classifier reads a content clip as the other clip's style.
TEST(Eval, WholeClipRowsOfAnIdentityTransferScoreTheTrueClips) {
  const auto& f = Shared();
  const auto data = style::LoadWindows(f.data);
  auto o = Small(4);
  o.clip_pairs = 30;
  o.clip_mode = "residual";
  o.clip_strength = 0;
  const auto ev = style::Evaluate(data, {f.model1, f.model2}, f.style_clf, f.content_clf, o);
  EXPECT_EQ(ev.clips, 18);
  const auto clips = style::RebuildClips(data, "test");
  ASSERT_EQ(clips.size(), 18u);
  const auto style_clf = style::Model::Load(f.style_clf);
  const auto content_clf = style::Model::Load(f.content_clf);
  double s_true = 0, c_true = 0;
  for (const auto& c : clips) {
    ASSERT_EQ(c.frames, kT);
    s_true += style::ClassifyClip(style_clf, c.values, c.frames) == c.style;
    c_true += style::ClassifyClip(content_clf, c.values, c.frames) == c.content;
  }
  EXPECT_DOUBLE_EQ(ev.style_true_clips, s_true / 18);
  EXPECT_DOUBLE_EQ(ev.content_true_clips, c_true / 18);
  for (const auto& m : ev.models) {
    SCOPED_TRACE(m.name);
    ASSERT_TRUE(m.clips.done);
    EXPECT_EQ(m.clips.pairs, 30);
    EXPECT_EQ(m.clips.mode, "residual");
    double kept = 0, hit = 0;
    int other_activity = 0;
    for (const auto& r : m.clips.results) {
      const auto it = std::find_if(clips.begin(), clips.end(), [&](const style::SplitClip& c) {
        return c.index == r.content_clip;
      });
      ASSERT_NE(it, clips.end());
      const auto st = std::find_if(clips.begin(), clips.end(), [&](const style::SplitClip& c) {
        return c.index == r.style_clip;
      });
      ASSERT_NE(st, clips.end());
      EXPECT_NE(st->style, it->style);  // always another style
      other_activity += st->content != it->content;
      EXPECT_EQ(r.target_style, st->style);
      const int cs = style::ClassifyClip(style_clf, it->values, it->frames);
      const int cc = style::ClassifyClip(content_clf, it->values, it->frames);
      EXPECT_EQ(r.predicted_style, cs);
      EXPECT_EQ(r.predicted_content, cc);
      kept += cc == it->content;
      hit += cs == st->style;
    }
    EXPECT_GE(other_activity, 15);  // at least half the pairs change the activity
    EXPECT_DOUBLE_EQ(m.clips.content_kept, kept / 30);
    EXPECT_DOUBLE_EQ(m.clips.style_hit, hit / 30);
    EXPECT_LE(m.clips.worst.size(), 10u);
  }
  const auto j = nlohmann::json::parse(style::EvaluationJson(ev));
  EXPECT_EQ(j["models"][1]["clips"]["pairs"], 30);
  EXPECT_NE(style::EvaluationMarkdown(ev).find("## Whole clips"), std::string::npos);
  // The same seed gives the same pairs; another seed other pairs.
  const auto again = style::Evaluate(data, {f.model2}, f.style_clf, f.content_clf, o);
  auto o2 = o;
  o2.seed = 9;
  const auto other = style::Evaluate(data, {f.model2}, f.style_clf, f.content_clf, o2);
  int same = 0, differ = 0;
  for (std::size_t i = 0; i < 30; ++i) {
    same += again.models[0].clips.results[i].style_clip == ev.models[1].clips.results[i].style_clip;
    differ +=
        other.models[0].clips.results[i].style_clip != ev.models[1].clips.results[i].style_clip;
  }
  EXPECT_EQ(same, 30);
  EXPECT_GT(differ, 0);
}

TEST(Eval, ResidualRowsScoreTheSamePairsTransferredAsResiduals) {
  const auto& f = Shared();
  const auto data = style::LoadWindows(f.data);
  auto opts = Small(5);
  opts.residual = true;
  const auto ev = style::Evaluate(data, {f.svae, f.model2}, f.style_clf, f.content_clf, opts);
  ASSERT_EQ(ev.models.size(), 3u);  // SVAE has no transfer, so no residual row
  const auto &plain = ev.models[1], &res = ev.models[2];
  EXPECT_EQ(res.name, plain.name + "+residual");
  EXPECT_TRUE(res.residual);
  EXPECT_FALSE(plain.residual);
  // Same model, pairs and prior samples; other transferred windows.
  EXPECT_EQ(res.parzen.mean, plain.parzen.mean);
  EXPECT_EQ(res.reconstruction_mse, plain.reconstruction_mse);
  EXPECT_EQ(res.style_transfer.total, plain.style_transfer.total);
  EXPECT_NE(res.distances.g2t, plain.distances.g2t);
  // Without the flag the plain row is the same.
  const auto base = style::Evaluate(data, {f.model2}, f.style_clf, f.content_clf, Small(5));
  EXPECT_EQ(base.models[0].distances.g2t, plain.distances.g2t);
  EXPECT_EQ(base.models[0].style_accuracy_transfer, plain.style_accuracy_transfer);
  // At strength 0 the residual transfer is the window itself and the plain one its
  // reconstruction: their content scores are those of the true and the reconstructed windows.
  opts.strength = 0;
  const auto zero = style::Evaluate(data, {f.model2}, f.style_clf, f.content_clf, opts);
  ASSERT_EQ(zero.models.size(), 2u);
  EXPECT_EQ(zero.models[1].content_accuracy_transfer, zero.content_true.accuracy);
  EXPECT_EQ(zero.models[0].content_accuracy_transfer,
            zero.models[0].content_accuracy_reconstruction);
  EXPECT_EQ(zero.models[0].reconstruction_mse, plain.reconstruction_mse);
  opts.strength = -1;
  EXPECT_THROW(style::Evaluate(data, {f.model2}, f.style_clf, f.content_clf, opts),
               mocap::UsageError);
  const auto j = nlohmann::json::parse(style::EvaluationJson(ev));
  EXPECT_EQ(j["models"][2]["transfer"], "residual");
  EXPECT_EQ(j["models"][1]["transfer"], "decode");
  EXPECT_FALSE(j["models"][0].contains("transfer"));
}

// The two steps of a whole-clip transfer that the choice of a run's transfer shares among its
// candidates give, for every candidate, exactly what TransferClip (the path of `mocap
// transfer`) gives.
TEST(ChooseTransfer, SharedStepsEqualTransferClipForEveryCandidate) {
  const auto& f = Shared();
  const auto data = style::LoadWindows(f.data);
  const auto clips = style::RebuildClips(data, "val");
  ASSERT_GE(clips.size(), 4u);
  for (const auto& run : {f.model1, f.model2}) {
    SCOPED_TRACE(run);
    const auto m = style::Model::Load(run);
    const auto& c = clips[0];
    const auto& s = clips[1];
    style::ClipTransferOptions base;
    base.content_style = c.style;
    const int label = m.info().traits.style_code ? -1 : s.style;
    const auto parts =
        style::PrepareClipTransfer(m, c.values, c.frames, s.values, s.frames, label, base, true);
    for (bool residual : {false, true})
      for (double a : {0.0, 0.5, 1.0, 1.5}) {
        auto o = base;
        o.residual = residual;
        o.strength = a;
        EXPECT_EQ(style::FinishClipTransfer(m, parts, c.values, c.frames, o),
                  style::TransferClip(m, c.values, c.frames, s.values, s.frames, label, o))
            << residual << " " << a;
      }
  }
}

// `mocap tune` / style::ChooseTransfer on a run trained without a choice: it chooses on whole
// validation clips (the folder has their provenance), stores the choice in both checkpoint files
// without touching the weights, picks the best-scoring candidate, is the same for the same seed,
// and `mocap transfer RUN` then uses it.
TEST(ChooseTransfer, ChoosesOnWholeClipsAndStoresTheBestCandidate) {
  const auto& f = Shared();
  const auto run = mocap_test::TempDir("choose_run");
  fs::remove_all(run);
  fs::copy(f.model2, run, fs::copy_options::recursive);
  const auto before = style::Model::Load(run);
  ASSERT_FALSE(before.info().transfer.chosen);
  const auto data = style::LoadWindows(f.data);
  const auto val = style::RebuildClips(data, "val");
  style::ChooseOptions o;
  o.seconds = 600;  // every pair judged, whatever the machine
  o.seed = 5;
  const auto r = style::ChooseTransfer(run, o);
  ASSERT_TRUE(r.chosen);
  EXPECT_EQ(r.basis, "clips");
  EXPECT_EQ(r.pairs, static_cast<std::int64_t>(style::DrawClipPairs(val, 200, 5).size()));
  ASSERT_EQ(r.candidates.size(), 10u);
  double best = -1;
  for (const auto& c : r.candidates) {
    EXPECT_GE(c.style_hit, 0);
    EXPECT_LE(c.style_hit, 1);
    EXPECT_GE(c.content_kept, 0);
    EXPECT_LE(c.content_kept, 1);
    // The sinusoid layout has no skeleton: no kinematic reading, no skating.
    EXPECT_TRUE(std::isnan(c.activity_kept));
    EXPECT_TRUE(std::isnan(c.skating_ratio));
    // The score is the share of pairs that do both at once: a whole number of pairs, no more
    // than either share and no less than their overlap must be.
    const double n = static_cast<double>(r.pairs);
    EXPECT_DOUBLE_EQ(c.score * n, std::round(c.score * n));
    EXPECT_LE(c.score, std::min(c.style_hit, c.content_kept) + 1e-12);
    EXPECT_GE(c.score, c.style_hit + c.content_kept - 1 - 1e-12);
    best = std::max(best, c.score);
  }
  const auto chosen = std::find_if(r.candidates.begin(), r.candidates.end(), [&](const auto& c) {
    return c.mode == r.mode && c.strength == r.strength;
  });
  ASSERT_NE(chosen, r.candidates.end());
  EXPECT_DOUBLE_EQ(chosen->score, best);
  for (const char* file : {"model.pt", "checkpoint.pt"}) {
    SCOPED_TRACE(file);
    const auto m = style::Model::Load(run + "/" + file);
    EXPECT_TRUE(m.info().transfer.chosen);
    EXPECT_EQ(m.info().transfer.basis, "clips");
    EXPECT_EQ(m.info().transfer.mode, r.mode);
    EXPECT_EQ(m.info().transfer.strength, r.strength);
    EXPECT_EQ(m.info().transfer.candidates.size(), 10u);
  }
  const auto after = style::Model::Load(run);
  EXPECT_EQ(after.Reconstruct(data.val.windows), before.Reconstruct(data.val.windows));
  const auto again = style::ChooseTransfer(run, o);
  EXPECT_EQ(again.mode, r.mode);
  EXPECT_EQ(again.strength, r.strength);
  for (std::size_t k = 0; k < 10; ++k)
    EXPECT_EQ(again.candidates[k].score, r.candidates[k].score) << k;
  // The decode alone: its five candidates score as they did beside the residual ones, and the
  // run keeps that the choice compares the decode only.
  auto decode_only = o;
  decode_only.modes = "decode";
  const auto dec = style::ChooseTransfer(run, decode_only);
  ASSERT_EQ(dec.candidates.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(dec.candidates[k].mode, "decode");
    EXPECT_EQ(dec.candidates[k].score, r.candidates[k].score) << k;
  }
  EXPECT_EQ(dec.mode, "decode");
  EXPECT_EQ(style::ChooseTransfer(run, o).candidates.size(), 5u) << "the run's modes now";
  o.modes = "both";
  EXPECT_EQ(style::ChooseTransfer(run, o).candidates.size(), 10u);
  // The run resumes from its rewritten checkpoint.
  style::ResumeOptions ro;
  ro.epochs = 4;
  EXPECT_EQ(style::Resume(run, ro).epochs_done, 4);
  // A classifier does not transfer; a folder that holds no run is an error.
  EXPECT_THROW(style::ChooseTransfer(f.style_clf, o), mocap::UsageError);
  EXPECT_THROW(style::ChooseTransfer(mocap_test::TempDir("choose_empty"), o), mocap::Error);
  // The CLI: --json says the same choice; the transfer then uses it.
  const auto bin = mocap_test::MocapBinary();
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  std::string out;
  ASSERT_EQ(mocap_test::Run(bin + " tune " + run + " --seed 5 --seconds 600 --json", &out, false),
            0)
      << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("transfer").at("mode"), r.mode);
  EXPECT_EQ(j.at("transfer").at("basis"), "clips");
  EXPECT_EQ(j.at("transfer").at("candidates").size(), 10u);
  ASSERT_EQ(mocap_test::Run(bin + " tune " + run + " --seed 5 --seconds 600", &out), 0) << out;
  EXPECT_NE(out.find("<- stored"), std::string::npos) << out;
  EXPECT_EQ(mocap_test::Run(bin + " tune " + f.style_clf + " -q", &out), 2) << out;
  // `mocap transfer RUN` then uses the stored choice.
  const auto npy = run + "/clip.npy";
  mocap::WriteNpy(npy, mocap::NpyType::Float32, {val[0].frames, kD}, val[0].values.data());
  ASSERT_EQ(mocap_test::Run(bin + " transfer " + run + " --content " + npy + " --style " + npy +
                                " -o " + run + "/out.npy --json",
                            &out, false),
            0)
      << out;
  const auto t = nlohmann::json::parse(out);
  EXPECT_EQ(t.at("transfer"), r.mode);
  EXPECT_DOUBLE_EQ(t.at("strength").get<double>(), r.strength);
  EXPECT_EQ(t.at("transfer_from"), "run (chosen on validation)");
}

TEST(Eval, FittedPriorChangesOnlyTheLikelihood) {
  const auto& f = Shared();
  const auto data = style::LoadWindows(f.data);
  auto opts = Small(5);
  const auto a = style::Evaluate(data, {f.model2}, f.style_clf, f.content_clf, opts);
  opts.prior = "fitted";
  const auto b = style::Evaluate(data, {f.model2}, f.style_clf, f.content_clf, opts);
  EXPECT_NE(a.models[0].parzen.mean, b.models[0].parzen.mean);
  EXPECT_EQ(a.models[0].style_accuracy_transfer, b.models[0].style_accuracy_transfer);
  EXPECT_EQ(a.models[0].distances.g2t, b.models[0].distances.g2t);
  EXPECT_EQ(nlohmann::json::parse(style::EvaluationJson(b))["protocol"]["prior"], "fitted");
  opts.prior = "posterior";
  EXPECT_THROW(style::Evaluate(data, {f.model2}, f.style_clf, f.content_clf, opts),
               mocap::UsageError);
}

TEST(Eval, SameSeedSameNumbers) {
  const auto& f = Shared();
  const auto data = style::LoadWindows(f.data);
  const auto a = style::Evaluate(data, {f.model2, f.model1}, f.style_clf, f.content_clf, Small(9));
  auto opts = Small(9);
  opts.compute.threads = 1;  // the thread count changes nothing either
  const auto b = style::Evaluate(data, {f.model2, f.model1}, f.style_clf, f.content_clf, opts);
  EXPECT_EQ(style::EvaluationJson(a), style::EvaluationJson(b));
}

TEST(Eval, ClearErrors) {
  const auto& f = Shared();
  const auto data = style::LoadWindows(f.data);
  // A generative run as classifier, a content classifier as the style one, a classifier as a
  // model, a missing run.
  EXPECT_THROW(style::Evaluate(data, {f.svae}, f.model1, f.content_clf, Small(1)), mocap::Error);
  EXPECT_THROW(style::Evaluate(data, {f.svae}, f.content_clf, f.content_clf, Small(1)),
               mocap::Error);
  EXPECT_THROW(style::Evaluate(data, {f.style_clf}, f.style_clf, f.content_clf, Small(1)),
               mocap::Error);
  EXPECT_THROW(style::Evaluate(data, {f.svae + "_missing"}, f.style_clf, f.content_clf, Small(1)),
               mocap::Error);
  // A run whose window length differs from the data's.
  auto other = data;
  other.window = kT / 2;
  try {
    style::Evaluate(other, {f.svae}, f.style_clf, f.content_clf, Small(1));
    FAIL();
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("window"), std::string::npos) << e.what();
  }
  auto bad = Small(1);
  bad.n_generate = 2;
  EXPECT_THROW(style::Evaluate(data, {f.svae}, f.style_clf, f.content_clf, bad), mocap::UsageError);
}

TEST(Eval, PerWindowStyleCodesMatchOneSharedCode) {
  const auto& f = Shared();
  const auto m = style::Model::Load(f.model2);
  const auto data = style::LoadWindows(f.data);
  const auto codes = m.StyleCodes(data.test.windows);
  const std::vector<float> one(codes.begin() + 2, codes.begin() + 4);  // window 1's code
  std::vector<float> many;
  for (std::int64_t i = 0; i < data.test.count; ++i)
    many.insert(many.end(), one.begin(), one.end());
  const auto a = m.TransferToCode(data.test.windows, one);
  const auto b = m.TransferToCode(data.test.windows, many);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << i;
  EXPECT_THROW(m.TransferToCode(data.test.windows, std::vector<float>(3, 0.0f)), mocap::UsageError);
}

TEST(EvalCli, TableJsonFilesAndExitCodes) {
  const auto bin = mocap_test::MocapBinary();
  if (!fs::exists(bin)) GTEST_SKIP() << bin << " not built";
  const auto& f = Shared();
  const auto out = mocap_test::TempDir("eval_cli") + "/out";
  const std::string args = " --data " + f.data + " --style-classifier " + f.style_clf +
                           " --content-classifier " + f.content_clf + " --n-generate 20";
  std::string text;
  ASSERT_EQ(mocap_test::Run(bin + " eval " + f.svae + " " + f.model2 + args + " -o " + out + " 2>" +
                                out + ".err",
                            &text, false),
            0)
      << text;
  EXPECT_NE(text.find("model2 (2-dim)"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(out + "/eval.json"));
  EXPECT_NE(mocap::ReadFileToString(out + ".err").find("eval: wrote"), std::string::npos);
  // -q: nothing at all on either stream, the files still written.
  fs::remove_all(out);
  ASSERT_EQ(mocap_test::Run(bin + " eval " + f.svae + args + " -q -o " + out, &text), 0) << text;
  EXPECT_EQ(text, "");
  EXPECT_TRUE(fs::exists(out + "/eval.md"));
  ASSERT_EQ(mocap_test::Run(bin + " eval " + f.model1 + args + " --json", &text, false), 0);
  EXPECT_EQ(nlohmann::json::parse(text)["models"][0]["kind"], "model1");
  // Usage (2), as `transfer` of a run of the wrong kind, in one line: a generative run as the
  // style classifier.
  EXPECT_EQ(mocap_test::Run(bin + " eval " + f.svae + " --data " + f.data + " --style-classifier " +
                                f.svae + " --content-classifier " + f.content_clf + " -q",
                            &text),
            2);
  EXPECT_NE(text.find("not a classifier"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  // Usage (2): a missing classifier, a bad split.
  EXPECT_EQ(mocap_test::Run(bin + " eval " + f.svae + " --data " + f.data, &text), 2);
  EXPECT_EQ(mocap_test::Run(bin + " eval " + f.svae + args + " --split train", &text), 2);
}

TEST(Eval, ParzenOfTheTestSetUnderItselfBeatsNoise) {
  // A "model" that generates the test set itself against one that generates uniform noise.
  const auto dir = MakeEvalWindows("eval_parzen_truth");
  const auto data = style::LoadWindows(dir);
  auto test = data.test.windows;
  data.normalizer.Normalize(test.data(), data.test.count * kT);
  const auto t = style::FlattenWindows(test.data(), data.test.count, kT, kD, 1);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  style::RowMatrixXf noise(t.rows(), t.cols());
  for (Eigen::Index i = 0; i < noise.size(); ++i) noise.data()[i] = u(rng);
  const auto self = style::ParzenEvaluate(t, t);
  const auto rand = style::ParzenEvaluate(noise, t);
  EXPECT_GT(self.mean, rand.mean + 10.0);
  EXPECT_TRUE(std::isfinite(rand.mean));
}

// A clip that `mocap windows --pad-short` padded to one window is rebuilt at its own length:
// whole-clip rows judge the clip, not the frames held to fill the window.
TEST(Eval, RebuiltClipsDropTheFramesPaddingHeld) {
  const std::string dir = mocap_test::TempDir("eval-padded-clips");
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  mocap::SynthOptions so;
  so.frames = 45;
  mocap::WriteBvhFile(
      mocap::FromSkeletonMotion(sk, mocap::SynthesizeClip("walk", "sad", 1, so).motion),
      dir + "/synth_walk_sad_001.bvh");
  so.frames = 20;
  mocap::WriteBvhFile(
      mocap::FromSkeletonMotion(sk, mocap::SynthesizeClip("wave", "proud", 1, so).motion),
      dir + "/synth_wave_proud_001.bvh");
  mocap::DatasetOptions o;
  o.windows.length = 30;
  o.windows.stride = 15;
  o.windows.fps = 30;
  o.windows.pad_short = true;
  o.split.train = 1.0;
  o.split.val = 0.0;
  const mocap::Dataset ds = mocap::BuildDataset({dir}, o);
  ASSERT_EQ(ds.UsedClips(), 2);
  const std::string out = dir + "/windows";
  mocap::WriteWindows(ds, out);
  const auto clips = style::RebuildClips(style::LoadWindows(out), "train");
  ASSERT_EQ(clips.size(), 2u);
  for (const auto& c : clips) {
    const mocap::DatasetClip& own = ds.clips[static_cast<std::size_t>(c.index)];
    SCOPED_TRACE(own.file);
    EXPECT_EQ(c.frames, own.frames);  // 45 (windows at 0 and 15), 20 (padded to 30)
    ASSERT_EQ(c.values.size(), static_cast<std::size_t>(own.frames) * 70);
    for (std::size_t k = 0; k < c.values.size(); ++k)
      ASSERT_NEAR(c.values[k], own.features[k], 1e-6) << k;
  }
  EXPECT_EQ(clips[0].frames + clips[1].frames, 65);
}

// A stride that stops short of a clip's end leaves its last frames out of every window, and so
// out of the clip rebuilt from them; `--end-window` puts them back: the clips judged are whole.
TEST(Eval, RebuiltClipsAreWholeWithAWindowEndingEachClip) {
  const std::string dir = mocap_test::TempDir("eval-end-window");
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  mocap::SynthOptions so;
  so.frames = 52;  // windows of 30 every 15 frames: 0 and 15 reach frame 44
  for (const char* content : {"walk", "wave"})
    mocap::WriteBvhFile(
        mocap::FromSkeletonMotion(sk, mocap::SynthesizeClip(content, "sad", 1, so).motion),
        dir + "/synth_" + content + "_sad_001.bvh");
  mocap::DatasetOptions o;
  o.windows.length = 30;
  o.windows.stride = 15;
  o.windows.fps = 30;
  o.split.train = 1.0;
  o.split.val = 0.0;
  for (bool end : {false, true}) {
    SCOPED_TRACE(end ? "end window" : "stride only");
    o.windows.end_window = end;
    const mocap::Dataset ds = mocap::BuildDataset({dir}, o);
    ASSERT_EQ(ds.UsedClips(), 2);
    const std::string out = dir + (end ? "/end" : "/plain");
    mocap::WriteWindows(ds, out);
    const auto clips = style::RebuildClips(style::LoadWindows(out), "train");
    ASSERT_EQ(clips.size(), 2u);
    for (const auto& c : clips) {
      const mocap::DatasetClip& own = ds.clips[static_cast<std::size_t>(c.index)];
      ASSERT_EQ(own.frames, 52);
      EXPECT_EQ(c.frames, end ? 52 : 45);
      ASSERT_EQ(c.values.size(), static_cast<std::size_t>(c.frames) * 70);
      for (std::size_t k = 0; k < c.values.size(); ++k)
        ASSERT_NEAR(c.values[k], own.features[k], 1e-6) << k;
    }
  }
}

}  // namespace

// Whole-clip rows judge a result as a reader of the written file meets it: WrittenClip decodes,
// writes and reads back as `mocap classify OUT.bvh` does, through the reading pipeline, whose
// retargeting puts the floor found from the feet at y = 0. A result floating 5 cm above the floor
// is read as standing on it, as the BVH written and read back from disk is.
TEST(Eval, WrittenClipsAreReadAsTheWrittenFileIs) {
  const auto synth = mocap::SynthesizeClip("walk", "proud", 1);
  mocap::PipelineOptions po;
  po.features.layout = mocap::Layout::Positions70;
  po.fps = 30;
  const auto clip = mocap::MotionToFeatures(mocap::Mocap21Skeleton(), synth.motion, po);
  const int n = clip.num_frames(), d = static_cast<int>(clip.frames.cols());
  std::vector<float> floating(clip.frames.data(), clip.frames.data() + clip.frames.size());
  for (int f = 0; f < n; ++f)
    for (int j = 0; j < 21; ++j) floating[static_cast<std::size_t>(f * d + 3 * j + 1)] += 0.05f;
  style::ModelInfo info;
  info.layout = mocap::Layout::Positions70;
  info.fps = 30;
  info.dims = d;
  const auto written = style::WrittenClip(floating, n, info, nullptr, nullptr);
  ASSERT_EQ(written.size(), floating.size());
  // The file `mocap transfer` writes, read back from disk.
  mocap::FeatureClip fc;
  fc.layout = info.layout;
  fc.fps = 30;
  fc.frames = Eigen::Map<const mocap::FeatureMatrix>(floating.data(), n, d);
  mocap::FeatureOptions fo;
  fo.pin_max_correction = mocap::kModelPinReach;
  const auto path = mocap_test::TempDir("eval_written") + "/out.bvh";
  mocap::WriteFeatureClip(fc, fo, path);
  const auto read = mocap::BvhToFeatures(path, po);
  ASSERT_EQ(read.num_frames(), n);
  double worst = 0, lift = 0;
  for (int f = 0; f < n; ++f)
    for (int c = 0; c < 63; ++c) {
      worst =
          std::max(worst, std::abs(static_cast<double>(written[f * d + c]) - read.frames(f, c)));
      if (c % 3 == 1) lift += (written[f * d + c] - clip.frames(f, c)) / (n * 21.0);
    }
  EXPECT_LT(worst, 2e-3) << "metres: the text BVH's precision";
  EXPECT_NEAR(lift, 0.0, 0.01) << "the float is gone, as from the file";
}
