// Choosing a run's transfer mode and strength on the validation split (select.h).
#include "select.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <thread>

#include "clip_eval.h"
#include "judges.h"
#include "nn.h"
#include "stitch.h"

namespace style {
namespace {

namespace F = torch::nn::functional;

double Accuracy(const torch::Tensor& logits, const torch::Tensor& labels) {
  const auto known = labels.ge(0);
  const auto n = known.sum().item<double>();
  if (n == 0) return 0;
  return logits.argmax(1).eq(labels).logical_and(known).sum().item<double>() / n;
}

// Whether candidate (score, strength) beats the best so far: a higher score, or the same score
// at a strength nearer 1 (the earlier candidate, the decode, wins a full tie).
bool Better(double score, double strength, double best, double best_strength) {
  return score > best + 1e-9 || (std::abs(score - best) <= 1e-9 &&
                                 std::abs(strength - 1.0) < std::abs(best_strength - 1.0));
}

constexpr double kStrengths[] = {0.5, 0.75, 1.0, 1.25, 1.5};

// Makes r the best of its candidates (Better), leaving out those whose feet skate more than
// 1.2 times the content clips' (issue 14's bar) unless all do; window candidates have no
// skating figure and are all in.
void AdoptBest(TransferRecipe* r) {
  constexpr double kMaxSkating = 1.2;
  const bool any_ok = std::any_of(r->candidates.begin(), r->candidates.end(),
                                  [](const auto& c) { return !(c.skating_ratio > kMaxSkating); });
  double best = -1;
  for (const auto& c : r->candidates) {
    if (any_ok && c.skating_ratio > kMaxSkating) continue;
    if (Better(c.score, c.strength, best, r->strength)) {
      best = c.score;
      r->mode = c.mode;
      r->strength = c.strength;
      r->style_hit = c.style_hit;
      r->content_kept = c.content_kept;
      r->activity_kept = c.activity_kept;
      r->skating_ratio = c.skating_ratio;
    }
  }
  r->chosen = true;
}

}  // namespace

TransferRecipe SelectTransfer(nn::Net& net, const WindowSource& train, const WindowSource& val,
                              const Normalizer& norm, std::uint64_t seed, double seconds) {
  TransferRecipe r;
  const auto& traits = net.traits();
  if (!traits.transfers() || val.count() < 4 || train.count() < 4) return r;
  const int T = train.window(), D = train.dims();
  const int styles = net.shape.styles, contents = net.shape.contents;
  if (styles < 2 || contents < 1) return r;

  // The judges, on real training windows only.
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  auto judges = TrainJudges(train, norm, styles, contents, seed, seconds * 0.7, gen);
  auto& js = judges.style;
  auto& jc = judges.content;

  // Validation pairs: up to 1,000 labelled windows, evenly spaced, each with a partner of
  // another style.
  torch::NoGradGuard guard;
  std::vector<std::int64_t> pick;
  const auto& vs = val.style();
  const auto& vc = val.content();
  for (std::int64_t i = 0; i < val.count(); ++i)
    if (vs[i] >= 0 && vc[i] >= 0) pick.push_back(i);
  if (pick.size() > 1000) {
    std::vector<std::int64_t> even;
    for (int k = 0; k < 1000; ++k)
      even.push_back(pick[static_cast<std::size_t>(k) * pick.size() / 1000]);
    pick = even;
  }
  const auto n = static_cast<std::int64_t>(pick.size());
  std::vector<std::int64_t> partner(n, -1);
  for (std::int64_t i = 0; i < n; ++i)
    for (int tries = 0; tries < 64 && partner[i] < 0; ++tries) {
      const auto j = torch::randint(n, {1}, gen, torch::kLong).item<std::int64_t>();
      if (vs[pick[j]] != vs[pick[i]]) partner[i] = j;
    }
  std::vector<std::int64_t> kept;
  for (std::int64_t i = 0; i < n; ++i)
    if (partner[i] >= 0) kept.push_back(i);
  if (kept.size() < 4) return r;

  auto x = torch::empty({n, T, D});
  val.Gather(pick.data(), n, norm, x.data_ptr<float>());
  std::vector<std::int64_t> own_style(n), own_content(n);
  for (std::int64_t i = 0; i < n; ++i) {
    own_style[i] = vs[pick[i]];
    own_content[i] = vc[pick[i]];
  }
  const auto sl = torch::tensor(own_style), cl = torch::tensor(own_content);
  const auto keep = torch::tensor(kept);
  const auto perm = torch::tensor(partner).index_select(0, keep);
  // Decode in batches of 250.
  std::vector<torch::Tensor> xs, trans, own;
  net.eval();
  for (std::int64_t b = 0; b < static_cast<std::int64_t>(kept.size()); b += 250) {
    const auto rows = keep.slice(0, b, std::min<std::int64_t>(keep.size(0), b + 250));
    const auto prow = perm.slice(0, b, std::min<std::int64_t>(perm.size(0), b + 250));
    const auto xb = x.index_select(0, rows);
    const auto c = net.Encode(xb, false, nullptr);
    torch::Tensor cond, self;
    if (traits.style_code) {
      cond = net.Encode(x.index_select(0, prow), false, nullptr).style;
      self = net.OwnCondition(c, xb.size(0));
    } else {
      cond = net.LabelCondition(sl.index_select(0, prow));
      self = net.LabelCondition(sl.index_select(0, rows));
    }
    xs.push_back(xb);
    trans.push_back(net.Decode(c.code, cond, T));
    own.push_back(net.Decode(c.code, self, T));
  }
  const auto X = torch::cat(xs), Y = torch::cat(trans), O = torch::cat(own);
  const auto target = sl.index_select(0, perm);
  const auto source_content = cl.index_select(0, keep);
  r.judge_style_true = Accuracy(js->forward(X), sl.index_select(0, keep));
  r.judge_content_true = Accuracy(jc->forward(X), source_content);
  r.pairs = static_cast<std::int64_t>(kept.size());
  if (r.judge_style_true <= 0 || r.judge_content_true <= 0) return r;
  for (const char* mode : {"decode", "residual"})
    for (double a : kStrengths) {
      const auto base = std::string(mode) == "residual" ? X : O;
      const auto y = base + a * (Y - O);
      TransferCandidate k;
      k.mode = mode;
      k.strength = a;
      k.style_hit = Accuracy(js->forward(y), target);
      k.content_kept = Accuracy(jc->forward(y), source_content);
      k.score = std::min(k.style_hit / r.judge_style_true, k.content_kept / r.judge_content_true);
      r.candidates.push_back(k);
    }
  AdoptBest(&r);
  return r;
}

TransferRecipe SelectTransferOnClips(const Model& model, const std::vector<SplitClip>& val,
                                     const WindowSource& train, const Normalizer& norm,
                                     const ClipChoiceOptions& o) {
  TransferRecipe r;
  r.basis = "clips";
  const auto& info = model.info();
  const int styles = static_cast<int>(info.style_names.size());
  const int contents = static_cast<int>(info.content_names.size());
  if (!info.traits.transfers() || train.count() < 4 || styles < 2 || contents < 1) return r;
  const auto start = std::chrono::steady_clock::now();
  auto used = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const auto pairs = DrawClipPairs(val, o.pairs, o.seed);
  if (pairs.size() < 4) return r;
  const int T = info.window, D = info.dims;
  auto gen = at::make_generator<at::CPUGeneratorImpl>(o.seed);
  auto judges = TrainJudges(train, norm, styles, contents, o.seed, o.seconds * 0.35, gen);
  torch::NoGradGuard guard;

  // The judges on the true validation clips, as they are (the evaluation's reference).
  double st_true = 0, ct_true = 0;
  for (const auto& c : val) {
    st_true += ArgMax(JudgeClip(judges.style, c.values, c.frames, T, D, norm)) == c.style;
    ct_true += ArgMax(JudgeClip(judges.content, c.values, c.frames, T, D, norm)) == c.content;
  }
  r.judge_style_true = st_true / static_cast<double>(val.size());
  r.judge_content_true = ct_true / static_cast<double>(val.size());
  if (r.judge_style_true <= 0 || r.judge_content_true <= 0) return r;

  // Every candidate on the same pairs, as `mocap transfer` writes it (WrittenClip): the judges'
  // reading, the kinematic reading and the foot skating, against the content clip's own.
  struct Tally {
    double style = 0, content = 0, activity = 0, joint = 0, skate = 0, own_skate = 0;
    int activity_n = 0, skate_n = 0;
  };
  // The cells' posture is not a candidate: on Bandai it moved "both" by +0.01 by the positions70
  // judges and by -0.02 by the euler70 ones (docs/RESULTS.md), so it stays a flag.
  std::vector<ClipTransferOptions> cands;
  for (bool residual : {false, true}) {
    if (o.modes != "both" && o.modes != (residual ? "residual" : "decode")) continue;
    for (double a : kStrengths) {
      ClipTransferOptions c;
      c.residual = residual;
      c.strength = a;
      cands.push_back(c);
    }
  }
  const bool tempo = o.tempo && info.tempo_ready;
  r.tempo = tempo;
  std::vector<Tally> tally(cands.size());
  std::map<int, std::pair<double, std::string>> own;  // content clip -> skating, reading
  const int threads = std::max(1, o.threads);
  std::int64_t done = 0;
  for (const auto& pr : pairs) {
    if (done >= o.min_pairs && used() > o.seconds) break;
    const auto& c = val[pr.content];
    const auto& s = val[pr.style];
    const int style_label = info.traits.style_code ? -1 : s.style;
    ClipTransferOptions base;
    base.content_style = c.style;
    // With the style's tempo, the content clip as `mocap transfer` retimes it; its own skating
    // and reading stay the clip's as it is.
    std::vector<float> retimed;
    int frames = c.frames;
    if (tempo)
      retimed =
          TempoRetimed(model, c.values, c.frames, s.values, s.frames, style_label, 0, &frames);
    const auto& cv = retimed.empty() ? c.values : retimed;
    const auto parts =
        PrepareClipTransfer(model, cv, frames, s.values, s.frames, style_label, base, true);
    if (!own.count(pr.content)) {
      double sk = NAN;
      std::string act;
      WrittenClip(c.values, c.frames, info, &sk, &act);
      own[pr.content] = {sk, act};
    }
    const auto& [own_skate, own_activity] = own[pr.content];
    // The candidates' written clips on the run's threads (no torch in there), then the judges.
    std::vector<std::vector<float>> written(cands.size());
    std::vector<double> skate(cands.size(), NAN);
    std::vector<std::string> activity(cands.size());
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        for (std::size_t k = static_cast<std::size_t>(t); k < cands.size();
             k += static_cast<std::size_t>(threads)) {
          auto co = cands[k];
          co.content_style = c.style;
          const auto y = FinishClipTransfer(model, parts, cv, frames, co);
          written[k] =
              WrittenClip(y, frames, info, &skate[k], &activity[k], co.residual ? &cv : nullptr);
        }
      });
    for (auto& th : pool) th.join();
    for (std::size_t k = 0; k < cands.size(); ++k) {
      auto& t = tally[k];
      const bool hit = ArgMax(JudgeClip(judges.style, written[k], frames, T, D, norm)) == s.style;
      const bool kept =
          ArgMax(JudgeClip(judges.content, written[k], frames, T, D, norm)) == c.content;
      const bool reads = own_activity.empty() || activity[k] == own_activity;
      t.style += hit;
      t.content += kept;
      t.joint += hit && kept && reads;
      if (!own_activity.empty()) {
        t.activity += activity[k] == own_activity;
        ++t.activity_n;
      }
      if (std::isfinite(skate[k]) && std::isfinite(own_skate)) {
        t.skate += skate[k];
        t.own_skate += own_skate;
        ++t.skate_n;
      }
    }
    ++done;
  }
  r.pairs = done;

  // The score: the share of pairs that take the target style and keep the activity, by both
  // judges and the kinematic reading at once.
  for (std::size_t k = 0; k < cands.size(); ++k) {
    const auto& t = tally[k];
    TransferCandidate c;
    c.mode = cands[k].residual ? "residual" : "decode";
    c.strength = cands[k].strength;
    c.style_hit = t.style / static_cast<double>(done);
    c.content_kept = t.content / static_cast<double>(done);
    if (t.activity_n > 0) c.activity_kept = t.activity / t.activity_n;
    if (t.skate_n > 0 && t.own_skate > 0) c.skating_ratio = t.skate / t.own_skate;
    c.score = t.joint / static_cast<double>(done);
    r.candidates.push_back(c);
  }
  AdoptBest(&r);
  return r;
}

}  // namespace style
