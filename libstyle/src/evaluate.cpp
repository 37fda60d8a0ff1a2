// The evaluation protocol of docs/spec.md section 5 through style::Model and the metrics.
#include "style/evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "clip_eval.h"
#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/random.h"
#include "style/model.h"

namespace style {
namespace {

namespace fs = std::filesystem;

// Labelled windows of a split, in physical units.
struct Set {
  std::int64_t count = 0;
  std::vector<float> windows;
  std::vector<int> content, style;
};

Set Labelled(const WindowSplit& split, std::size_t frame_values) {
  Set s;
  for (std::int64_t i = 0; i < split.count; ++i) {
    if (split.content[i] < 0 || split.style[i] < 0) continue;
    s.windows.insert(s.windows.end(), split.windows.begin() + i * frame_values,
                     split.windows.begin() + (i + 1) * frame_values);
    s.content.push_back(split.content[i]);
    s.style.push_back(split.style[i]);
    ++s.count;
  }
  return s;
}

std::vector<float> Normalized(std::vector<float> w, const Normalizer& n, int dims) {
  n.Normalize(w.data(), static_cast<std::int64_t>(w.size() / dims));
  return w;
}

void CheckShape(const Model& m, const WindowsData& d, const std::string& run) {
  const auto& i = m.info();
  auto fail = [&](const std::string& what) {
    throw mocap::Error(run + ": " + what + " differs from the data (" + d.dir + ")");
  };
  if (i.layout != d.layout)
    fail("layout '" + std::string(mocap::LayoutName(i.layout)) + "' vs '" +
         std::string(mocap::LayoutName(d.layout)) + "'");
  if (i.window != d.window)
    fail("window " + std::to_string(i.window) + " vs " + std::to_string(d.window));
  if (i.dims != d.dims) fail("dims " + std::to_string(i.dims) + " vs " + std::to_string(d.dims));
}

Model LoadClassifier(const std::string& run, const std::string& target, const WindowsData& d) {
  auto m = Model::Load(run);
  const auto& o = m.info().options;
  if (!m.info().traits.classifier)
    throw mocap::UsageError(run + ": not a classifier (a " + ToString(o.kind) +
                            " run); train one with "
                            "`mocap train --model classifier --target " +
                            target + "`");
  if (o.target != target)
    throw mocap::UsageError(run + ": a " + o.target + " classifier, not a " + target +
                            " classifier");
  CheckShape(m, d, run);
  const auto& names = target == "style" ? m.info().style_names : m.info().content_names;
  const auto& want = target == "style" ? d.style_names : d.content_names;
  if (names != want) throw mocap::Error(run + ": its " + target + " names differ from the data's");
  return m;
}

nlohmann::ordered_json Num(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

nlohmann::ordered_json ReportJson(const ClassificationReport& r,
                                  const std::vector<std::string>& names) {
  nlohmann::ordered_json j;
  j["accuracy"] = Num(r.accuracy);
  j["total"] = r.total;
  nlohmann::ordered_json per = nlohmann::ordered_json::object();
  for (std::size_t c = 0; c < names.size() && c < r.per_class_accuracy.size(); ++c)
    per[names[c]] = Num(r.per_class_accuracy[c]);
  j["per_class"] = per;
  nlohmann::ordered_json conf = nlohmann::ordered_json::array();
  for (int a = 0; a < r.confusion.rows(); ++a) {
    std::vector<int> row(r.confusion.cols());
    for (int b = 0; b < r.confusion.cols(); ++b) row[b] = r.confusion(a, b);
    conf.push_back(row);
  }
  j["confusion"] = conf;
  return j;
}

std::string Fmt(const char* f, double v) {
  if (!std::isfinite(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

nlohmann::ordered_json ClipsJson(const ClipEvaluation& c, const Evaluation& e) {
  nlohmann::ordered_json j;
  j["transfer"] = c.mode;
  j["strength"] = c.strength;
  j["posture"] = c.posture;
  j["tempo"] = c.tempo;
  j["pairs"] = c.pairs;
  j["style_hit"] = Num(c.style_hit);
  j["style_hit_over_true"] = Num(c.style_hit / e.style_true_clips);
  j["content_kept"] = Num(c.content_kept);
  j["content_kept_over_true"] = Num(c.content_kept / e.content_true_clips);
  j["both"] = Num(c.both);
  j["activity_kept"] = Num(c.activity_kept);
  j["both_activity"] = Num(c.both_activity);
  j["skating_result"] = Num(c.skate_result);
  j["skating_content"] = Num(c.skate_content);
  j["skating_ratio"] = Num(c.skate_result / c.skate_content);
  nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
  for (const auto& r : c.results)
    pairs.push_back({{"content_file", r.content_file},
                     {"style_file", r.style_file},
                     {"content", e.content_names[r.content]},
                     {"content_style", e.style_names[r.content_style]},
                     {"target_style", e.style_names[r.target_style]},
                     {"read_style", e.style_names[r.predicted_style]},
                     {"read_content", e.content_names[r.predicted_content]},
                     {"p_target_style", r.p_target_style},
                     {"p_content", r.p_content},
                     {"activity_content", r.activity_content},
                     {"activity_result", r.activity_result},
                     {"skating_content", Num(r.skate_content)},
                     {"skating_result", Num(r.skate_result)},
                     {"tempo", r.tempo}});
  j["pairs_detail"] = pairs;
  j["worst"] = c.worst;
  return j;
}

std::string ClipTable(const Evaluation& e) {
  std::ostringstream s;
  s << "whole " << e.split << " clips (" << e.clips << "): true style "
    << Fmt("%.3f", e.style_true_clips) << ", true content " << Fmt("%.3f", e.content_true_clips)
    << "\n";
  for (const auto& m : e.models) {
    if (!m.clips.done) continue;
    const auto& c = m.clips;
    s << "  " << m.name << " (" << c.mode << " " << Fmt("%.2f", c.strength)
      << (c.posture ? " + posture" : "") << (c.tempo ? " + tempo" : "") << ", " << c.pairs
      << " pairs): style " << Fmt("%.3f", c.style_hit) << " ("
      << Fmt("%.2f", c.style_hit / e.style_true_clips) << "x), content "
      << Fmt("%.3f", c.content_kept) << " (" << Fmt("%.2f", c.content_kept / e.content_true_clips)
      << "x), both " << Fmt("%.3f", c.both) << "; kinematic activity kept "
      << Fmt("%.3f", c.activity_kept) << ", with the style " << Fmt("%.3f", c.both_activity)
      << "; skating " << Fmt("%.3f", c.skate_result) << " vs " << Fmt("%.3f", c.skate_content)
      << "\n";
  }
  return s.str();
}

std::string ModelLabel(const ModelEvaluation& m) {
  return m.style_code > 0 ? m.kind + " (" + std::to_string(m.style_code) + "-dim)" : m.kind;
}

}  // namespace

void EvalOptions::Validate() const {
  if (split != "test" && split != "val") throw mocap::UsageError("--split must be test or val");
  if (n_generate < 3) throw mocap::UsageError("--n-generate must be >= 3 (3-fold CV)");
  if (n_test < 1) throw mocap::UsageError("--n-test must be >= 1");
  if (likelihood_every < 0 || distance_every < 1)
    throw mocap::UsageError("frame steps must be positive");
  if (clip_pairs < 0) throw mocap::UsageError("--clip-pairs must be >= 0");
  if (clip_mode != "run" && clip_mode != "decode" && clip_mode != "residual")
    throw mocap::UsageError("--clip-mode must be run, decode or residual");
  if (clip_tempo != "run" && clip_tempo != "on" && clip_tempo != "off")
    throw mocap::UsageError("--clip-tempo must be run, on or off");
  if (std::isfinite(clip_strength) && clip_strength < 0)
    throw mocap::UsageError("--clip-strength must be >= 0");
  if (prior != "model" && prior != "fitted")
    throw mocap::UsageError("--prior must be model or fitted");
  if (!(strength >= 0) || !std::isfinite(strength))
    throw mocap::UsageError("--strength must be a number >= 0");
  compute.Validate();
}

Evaluation Evaluate(const WindowsData& data, const std::vector<std::string>& runs,
                    const std::string& style_classifier, const std::string& content_classifier,
                    const EvalOptions& options) {
  options.Validate();
  if (runs.empty()) throw mocap::UsageError("no model runs to evaluate");
  auto progress = [&](const std::string& s) {
    if (options.progress) options.progress(s);
  };
  const int T = data.window, D = data.dims;
  const std::size_t fv = static_cast<std::size_t>(T) * D;
  Evaluation ev;
  ev.data_dir = data.dir;
  ev.layout = mocap::LayoutName(data.layout);
  ev.split = options.split;
  ev.fps = data.fps;
  ev.window = T;
  ev.stride = data.stride;
  ev.dims = D;
  ev.seed = options.seed;
  ev.n_generate = options.n_generate;
  ev.style_names = data.style_names;
  ev.content_names = data.content_names;
  ev.style_classifier = style_classifier;
  ev.content_classifier = content_classifier;
  ev.likelihood_every =
      options.likelihood_every > 0 ? options.likelihood_every : std::max(1, T / 10);
  ev.distance_every = options.distance_every;
  ev.strength = options.strength;
  ev.prior = options.prior;

  const Set test = Labelled(options.split == "test" ? data.test : data.val, fv);
  if (test.count == 0) throw mocap::Error(data.dir + ": no labelled " + options.split + " windows");
  ev.test_windows = test.count;
  const int styles = static_cast<int>(data.style_names.size());
  const int contents = static_cast<int>(data.content_names.size());
  const auto partners = TransferPartners(test.style, options.seed);

  // Reference set (validation + test) and the likelihood's test subset, normalized.
  std::vector<float> truth = data.val.windows;
  truth.insert(truth.end(), data.test.windows.begin(), data.test.windows.end());
  ev.truth_windows = data.val.count + data.test.count;
  const auto truth_flat = FlattenWindows(Normalized(std::move(truth), data.normalizer, D).data(),
                                         ev.truth_windows, T, D, ev.distance_every);
  std::vector<float> sub;
  ev.parzen_test = std::min<std::int64_t>(options.n_test, test.count);
  for (std::int64_t k = 0; k < ev.parzen_test; ++k) {
    const std::int64_t i = k * test.count / ev.parzen_test;
    sub.insert(sub.end(), test.windows.begin() + i * fv, test.windows.begin() + (i + 1) * fv);
  }
  const auto parzen_test = FlattenWindows(Normalized(std::move(sub), data.normalizer, D).data(),
                                          ev.parzen_test, T, D, ev.likelihood_every);

  // Styles of the generated windows drawn like the training set's.
  std::vector<int> train_styles;
  for (std::int64_t i = 0; i < data.train.count; ++i)
    if (data.train.style[i] >= 0) train_styles.push_back(data.train.style[i]);

  progress("classifiers: loading");
  const auto style_clf = LoadClassifier(style_classifier, "style", data);
  const auto content_clf = LoadClassifier(content_classifier, "content", data);
  progress("classifiers: true " + options.split + " windows");
  ev.style_true = EvaluateClassification(test.style, style_clf.Classify(test.windows), styles);
  ev.content_true =
      EvaluateClassification(test.content, content_clf.Classify(test.windows), contents);

  // Whole clips of the split and the classifiers on them.
  std::vector<SplitClip> clips;
  if (options.clip_pairs > 0) {
    progress("classifiers: true " + options.split + " clips");
    clips = RebuildClips(data, options.split);
    ev.clips = static_cast<std::int64_t>(clips.size());
    if (!clips.empty()) {
      double s_ok = 0, c_ok = 0;
      for (const auto& c : clips) {
        s_ok += ClassifyClip(style_clf, c.values, c.frames) == c.style;
        c_ok += ClassifyClip(content_clf, c.values, c.frames) == c.content;
      }
      ev.style_true_clips = s_ok / clips.size();
      ev.content_true_clips = c_ok / clips.size();
    }
  }

  ParzenOptions po;
  po.compute = options.compute;
  for (const auto& run : runs) {
    ModelEvaluation me;
    me.run = run;
    me.name = fs::path(run).filename().string();
    if (me.name.empty() || me.name == "." || me.name == "model.pt" || me.name == "checkpoint.pt")
      me.name = fs::path(run).parent_path().filename().string();
    auto model = Model::Load(run);
    const auto& info = model.info();
    if (info.traits.classifier)
      throw mocap::UsageError(run +
                              ": a classifier, not a generative model (pass it with "
                              "--style-classifier / --content-classifier)");
    CheckShape(model, data, run);
    me.kind = ToString(info.options.kind);
    me.transfers = info.traits.transfers();
    if (info.traits.style_code) me.style_code = info.options.style_code;
    if (me.transfers && info.style_names != data.style_names)
      throw mocap::Error(run + ": its style names differ from the data's");
    me.epochs = info.epoch;
    me.steps = info.steps;

    // Table 1a: generated from the prior (kinds that generate; NaN for the others).
    const int n = options.n_generate;
    std::vector<float> gen;
    if (info.traits.generates) {
      if (options.prior == "fitted") {
        progress(me.name + ": fitting the code distribution to the training windows");
        model.FitCodeGaussian(data.train.windows);
      }
      progress(me.name + ": generating " + std::to_string(options.n_generate) + " windows");
      gen.assign(static_cast<std::size_t>(n) * fv, 0.0f);
      if (me.transfers) {
        if (train_styles.empty()) throw mocap::Error(data.dir + ": no labelled training windows");
        std::uint64_t state = options.seed ^ 0x5EEDull;
        std::vector<int> drawn(n);
        std::vector<std::vector<int>> slots(styles);
        for (int i = 0; i < n; ++i) {
          drawn[i] = train_styles[mocap::SplitMix(state) % train_styles.size()];
          slots[drawn[i]].push_back(i);
        }
        for (int s = 0; s < styles; ++s) {
          if (slots[s].empty()) continue;
          const auto g = model.Generate(static_cast<int>(slots[s].size()), s,
                                        options.seed + 1000003ull * static_cast<std::uint64_t>(s));
          for (std::size_t k = 0; k < slots[s].size(); ++k)
            std::copy(g.begin() + k * fv, g.begin() + (k + 1) * fv, gen.begin() + slots[s][k] * fv);
        }
      } else {
        gen = model.Generate(n, -1, options.seed);
      }
      gen = Normalized(std::move(gen), data.normalizer, D);
      progress(me.name + ": Parzen likelihood");
      me.parzen =
          ParzenEvaluate(FlattenWindows(gen.data(), n, T, D, ev.likelihood_every), parzen_test, po);
    } else {
      me.parzen.width = me.parzen.mean = me.parzen.stddev = NAN;
    }

    // Transfer.
    std::vector<float> transferred;
    std::vector<int> target(test.count);
    for (std::int64_t i = 0; i < test.count; ++i) target[i] = test.style[partners[i]];
    if (me.transfers) {
      progress(me.name + ": transferring " + std::to_string(test.count) + " windows");
      if (info.traits.style_code) {
        const auto codes = model.StyleCodes(test.windows);
        const int sc = info.options.style_code;
        std::vector<float> code(static_cast<std::size_t>(test.count) * sc);
        for (std::int64_t i = 0; i < test.count; ++i)
          std::copy(codes.begin() + partners[i] * sc, codes.begin() + (partners[i] + 1) * sc,
                    code.begin() + i * sc);
        transferred = model.TransferToCode(test.windows, code);
      } else {
        transferred = model.TransferToStyles(test.windows, target);
      }
    }

    // Reconstruction, physical units.
    progress(me.name + ": reconstruction");
    const auto rec = model.Reconstruct(test.windows);
    double se = 0;
    for (std::size_t i = 0; i < rec.size(); ++i) {
      const double d = static_cast<double>(rec[i]) - test.windows[i];
      se += d * d;
    }
    me.reconstruction_mse = se / static_cast<double>(rec.size());
    me.style_accuracy_reconstruction =
        EvaluateClassification(test.style, style_clf.Classify(rec), styles).accuracy;
    me.content_accuracy_reconstruction =
        EvaluateClassification(test.content, content_clf.Classify(rec), contents).accuracy;

    // Scores of a set of transferred windows (Table 2, content) and Table 1b.
    auto score = [&](ModelEvaluation& e, const std::vector<float>& windows) {
      progress(e.name + ": classifying transferred windows");
      e.style_transfer = EvaluateClassification(target, style_clf.Classify(windows), styles);
      e.content_transfer =
          EvaluateClassification(test.content, content_clf.Classify(windows), contents);
      e.style_accuracy_transfer = e.style_transfer.accuracy;
      e.content_accuracy_transfer = e.content_transfer.accuracy;
      progress(e.name + ": G2T / T2G");
      const auto g = Normalized(windows, data.normalizer, D);
      e.distances = G2tT2g(FlattenWindows(g.data(), test.count, T, D, ev.distance_every),
                           truth_flat, options.compute);
    };
    if (!me.transfers) {
      progress(me.name + ": G2T / T2G");
      me.distances = G2tT2g(FlattenWindows(gen.data(), n, T, D, ev.distance_every), truth_flat,
                            options.compute);
      ev.models.push_back(std::move(me));
      continue;
    }
    if (!clips.empty()) {
      progress(me.name + ": whole clips, " + std::to_string(options.clip_pairs) + " pairs");
      me.clips = EvaluateClips(model, clips, style_clf, content_clf, options);
    }
    // Model2's own decode is the reconstruction; Model1's the decode with the window's label.
    // The plain row: the decode at options.strength, or, with run_transfer, the run's own
    // stored mode and strength (what `mocap transfer RUN` does).
    const bool run_residual = options.run_transfer && info.transfer.mode == "residual";
    const double strength = options.run_transfer ? info.transfer.strength : options.strength;
    me.strength = strength;
    std::vector<float> own;
    if (options.residual || strength != 1.0 || run_residual)
      own = info.traits.style_label ? model.OwnDecode(test.windows, test.style) : rec;
    me.residual = run_residual;
    score(me, run_residual      ? ResidualTransfer(test.windows, transferred, own, strength)
              : strength != 1.0 ? ResidualTransfer(own, transferred, own, strength)
                                : transferred);
    if (options.residual && !run_residual) {
      // The same pairs, transferred as x + strength * (d(c, s_partner) - d(c, s_own)).
      ModelEvaluation mr = me;
      mr.name += "+residual";
      mr.residual = true;
      mr.clips = ClipEvaluation{};
      score(mr, ResidualTransfer(test.windows, transferred, own, strength));
      ev.models.push_back(std::move(me));
      ev.models.push_back(std::move(mr));
    } else {
      ev.models.push_back(std::move(me));
    }
  }
  return ev;
}

std::string EvaluationJson(const Evaluation& e) {
  nlohmann::ordered_json j;
  j["data"] = {{"dir", e.data_dir},
               {"layout", e.layout},
               {"split", e.split},
               {"fps", e.fps},
               {"window", e.window},
               {"stride", e.stride},
               {"dims", e.dims},
               {"test_windows", e.test_windows},
               {"truth_windows", e.truth_windows}};
  j["protocol"] = {{"seed", e.seed},
                   {"n_generate", e.n_generate},
                   {"n_test", e.parzen_test},
                   {"likelihood_every", e.likelihood_every},
                   {"likelihood_frames", (e.window + e.likelihood_every - 1) / e.likelihood_every},
                   {"distance_every", e.distance_every},
                   {"transfer_strength", e.strength},
                   {"prior", e.prior},
                   {"units",
                    "likelihood and distances on normalized windows; reconstruction "
                    "MSE in physical units"}};
  j["style_classifier"] = {{"run", e.style_classifier},
                           {"true", ReportJson(e.style_true, e.style_names)}};
  j["content_classifier"] = {{"run", e.content_classifier},
                             {"true", ReportJson(e.content_true, e.content_names)}};
  nlohmann::ordered_json models = nlohmann::ordered_json::array();
  for (const auto& m : e.models) {
    nlohmann::ordered_json o;
    o["name"] = m.name;
    o["run"] = m.run;
    o["kind"] = m.kind;
    o["style_code"] = m.style_code;
    o["epochs"] = m.epochs;
    o["steps"] = m.steps;
    o["parzen"] = {{"mean", Num(m.parzen.mean)},
                   {"std", Num(m.parzen.stddev)},
                   {"width", Num(m.parzen.width)}};
    o["g2t"] = Num(m.distances.g2t);
    o["t2g"] = Num(m.distances.t2g);
    o["generated_set"] = m.transfers ? "transferred test windows" : "prior samples";
    if (m.transfers) {
      o["transfer"] = m.residual ? "residual" : "decode";
      o["transfer_strength"] = m.strength;
    }
    o["style_accuracy_true"] = Num(e.style_true.accuracy);
    o["style_accuracy_transfer"] = Num(m.style_accuracy_transfer);
    o["content_accuracy_true"] = Num(e.content_true.accuracy);
    o["content_accuracy_transfer"] = Num(m.content_accuracy_transfer);
    o["reconstruction_mse"] = Num(m.reconstruction_mse);
    o["style_accuracy_reconstruction"] = Num(m.style_accuracy_reconstruction);
    o["content_accuracy_reconstruction"] = Num(m.content_accuracy_reconstruction);
    if (m.transfers) {
      o["style_transfer"] = ReportJson(m.style_transfer, e.style_names);
      o["content_transfer"] = ReportJson(m.content_transfer, e.content_names);
    }
    if (m.clips.done) o["clips"] = ClipsJson(m.clips, e);
    models.push_back(o);
  }
  j["models"] = models;
  if (e.clips > 0)
    j["clips"] = {{"clips", e.clips},
                  {"style_accuracy_true", Num(e.style_true_clips)},
                  {"content_accuracy_true", Num(e.content_true_clips)},
                  {"judged", "classifier's highest mean probability over windows every T/2"},
                  {"skating",
                   "share of contact frame pairs (foot within 5 cm of its lowest "
                   "point) moving faster than 0.75 m/s, on the decoded, pinned BVH"}};
  return j.dump(2) + "\n";
}

std::string EvaluationTable(const Evaluation& e) {
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line, "%-18s %-16s %20s %8s %8s %9s %9s %10s\n", "run", "model",
                "Parzen LL", "G2T", "T2G", "style acc", "cont acc", "rec MSE");
  s << line;
  for (const auto& m : e.models) {
    const std::string ll = Fmt("%.1f", m.parzen.mean) + " +- " + Fmt("%.1f", m.parzen.stddev);
    std::snprintf(line, sizeof line, "%-18s %-16s %20s %8.3f %8.3f %9s %9s %10.4g\n",
                  m.name.substr(0, 18).c_str(), ModelLabel(m).c_str(), ll.c_str(), m.distances.g2t,
                  m.distances.t2g, Fmt("%.3f", m.style_accuracy_transfer).c_str(),
                  Fmt("%.3f", m.content_accuracy_transfer).c_str(), m.reconstruction_mse);
    s << line;
  }
  s << "true " << e.split << " windows: style accuracy " << Fmt("%.3f", e.style_true.accuracy)
    << ", content accuracy " << Fmt("%.3f", e.content_true.accuracy) << "\n";
  if (e.clips > 0) {
    s << ClipTable(e);
  }
  return s.str();
}

std::string EvaluationMarkdown(const Evaluation& e) {
  std::ostringstream s;
  const int frames = (e.window + e.likelihood_every - 1) / e.likelihood_every;
  s << "# Evaluation\n\n"
    << "Data: `" << e.data_dir << "` (layout " << e.layout << ", " << e.fps << " fps, window "
    << e.window << ", stride " << e.stride << "), split " << e.split << ": " << e.test_windows
    << " labelled windows; reference set (val + test) " << e.truth_windows << " windows.\n\n"
    << "Protocol: seed " << e.seed << "; " << e.n_generate << " windows generated from "
    << (e.prior == "fitted" ? "a Gaussian fitted to the training codes" : "the models' priors")
    << "; Parzen log-likelihood of " << e.parzen_test
    << " test windows, keeping every k-th frame with k = " << e.likelihood_every << " (" << frames
    << " frames x " << e.dims
    << "), width by 3-fold CV over logspace(-1, 0, 10); G2T / T2G with k = " << e.distance_every
    << " (Model1 / Model2: style-transferred test windows; SVAE / SAAE: prior samples). "
       "Likelihood and distances on normalized windows; reconstruction MSE in physical units.\n\n"
    << "| run | model | epochs | Parzen LL (mean +- std) | width | G2T | T2G | style acc "
       "(transferred) | content acc (transferred) | rec. MSE | content acc (reconstructed) |\n"
    << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : e.models)
    s << "| " << m.name << " | " << ModelLabel(m) << " | " << m.epochs << " | "
      << Fmt("%.1f", m.parzen.mean) << " +- " << Fmt("%.1f", m.parzen.stddev) << " | "
      << Fmt("%.3f", m.parzen.width) << " | " << Fmt("%.3f", m.distances.g2t) << " | "
      << Fmt("%.3f", m.distances.t2g) << " | " << Fmt("%.3f", m.style_accuracy_transfer) << " | "
      << Fmt("%.3f", m.content_accuracy_transfer) << " | " << Fmt("%.4g", m.reconstruction_mse)
      << " | " << Fmt("%.3f", m.content_accuracy_reconstruction) << " |\n";
  s << "\nTrue " << e.split << " windows: style classifier (`" << e.style_classifier
    << "`) accuracy " << Fmt("%.3f", e.style_true.accuracy) << "; content classifier (`"
    << e.content_classifier << "`) accuracy " << Fmt("%.3f", e.content_true.accuracy) << ".\n";
  if (e.clips > 0) {
    s << "\n## Whole clips\n\n"
      << e.clips << " labelled " << e.split
      << " clips rebuilt from the windows; each pair transferred with TransferClip (what `mocap "
         "transfer` runs) and judged on the whole clip. True clips: style "
      << Fmt("%.3f", e.style_true_clips) << ", content " << Fmt("%.3f", e.content_true_clips)
      << ". Skating: share of contact frame pairs moving faster than 0.75 m/s (contact: the foot "
         "within 5 cm of its lowest point), on the decoded BVH with feet pinned. Kinematic: the "
         "result read by its speed, turn, raised hands and hand swings (mocap/activity.h, no "
         "learned model) as its content clip is read; 'with style' also needs the style hit.\n\n"
      << "| run | transfer | pairs | style hit | / true | content kept | / true | both | "
         "kinematic kept | with style | skating (result / content) |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& m : e.models) {
      if (!m.clips.done) continue;
      const auto& c = m.clips;
      s << "| " << m.name << " | " << c.mode << " " << Fmt("%.2f", c.strength)
        << (c.posture ? " + posture" : "") << (c.tempo ? " + tempo" : "") << " | " << c.pairs
        << " | " << Fmt("%.3f", c.style_hit) << " | "
        << Fmt("%.2f", c.style_hit / e.style_true_clips) << " | " << Fmt("%.3f", c.content_kept)
        << " | " << Fmt("%.2f", c.content_kept / e.content_true_clips) << " | "
        << Fmt("%.3f", c.both) << " | " << Fmt("%.3f", c.activity_kept) << " | "
        << Fmt("%.3f", c.both_activity) << " | " << Fmt("%.3f", c.skate_result) << " / "
        << Fmt("%.3f", c.skate_content) << " |\n";
    }
    for (const auto& m : e.models) {
      if (!m.clips.done) continue;
      s << "\nWorst pairs of " << m.name << " (lowest p(target style) + p(own activity)):\n\n"
        << "| content clip | style clip | target | read as | activity read as | p style | p "
           "activity | kinematic: content / result |\n|---|---|---|---|---|---|---|---|\n";
      for (int i : m.clips.worst) {
        const auto& r = m.clips.results[i];
        s << "| " << r.content_file << " | " << r.style_file << " | "
          << e.style_names[r.target_style] << " | " << e.style_names[r.predicted_style] << " | "
          << e.content_names[r.predicted_content] << " | " << Fmt("%.2f", r.p_target_style) << " | "
          << Fmt("%.2f", r.p_content) << " | " << r.activity_content << " / " << r.activity_result
          << " |\n";
      }
    }
  }
  return s.str();
}

std::vector<std::string> WriteEvaluation(const std::string& out_dir, const Evaluation& e) {
  fs::create_directories(out_dir);
  std::vector<std::string> files;
  auto path = [&](const std::string& name) {
    files.push_back((fs::path(out_dir) / name).string());
    return files.back();
  };
  mocap::WriteFileAtomic(path("eval.json"), EvaluationJson(e));
  mocap::WriteFileAtomic(path("eval.md"), EvaluationMarkdown(e));
  PlotOptions p;
  p.title = "style, true " + e.split + " windows";
  WriteConfusionPng(path("style_confusion_true.png"), e.style_true, e.style_names, p);
  p.title = "content, true " + e.split + " windows";
  WriteConfusionPng(path("content_confusion_true.png"), e.content_true, e.content_names, p);
  for (const auto& m : e.models) {
    if (!m.transfers) continue;
    p.title = m.name + ": style, transferred";
    WriteConfusionPng(path(m.name + "_style_confusion.png"), m.style_transfer, e.style_names, p);
    p.title = m.name + ": content, transferred";
    WriteConfusionPng(path(m.name + "_content_confusion.png"), m.content_transfer, e.content_names,
                      p);
    p.title = m.name + ": per-style accuracy";
    WriteBarChartPng(path(m.name + "_style_accuracy.png"), e.style_names,
                     {{"true windows", e.style_true.per_class_accuracy},
                      {"transferred", m.style_transfer.per_class_accuracy}},
                     p);
  }
  return files;
}

}  // namespace style
