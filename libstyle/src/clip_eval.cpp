// Whole-clip evaluation (clip_eval.h).
#include "clip_eval.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "mocap/activity.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "mocap/random.h"
#include "mocap/retarget.h"
#include "mocap/windows.h"
#include "stitch.h"

namespace style {
namespace {

namespace fs = std::filesystem;

const WindowSplit& SplitOf(const WindowsData& d, const std::string& split) {
  if (split == "train") return d.train;
  if (split == "val") return d.val;
  return d.test;
}

// The clips of a split from its labels and windows (window(r, out) copies window r's T x D
// physical values to out).
template <typename WindowFn>
std::vector<SplitClip> Rebuild(const std::string& dir, const std::string& split, int T, int D,
                               std::int64_t count, const std::vector<std::int32_t>& content,
                               const std::vector<std::int32_t>& style, WindowFn window) {
  const fs::path prov = fs::path(dir) / split / "provenance.npy";
  if (!fs::exists(prov))
    throw mocap::Error(prov.string() + ": missing; whole-clip rows need the windows' provenance");
  const auto p = mocap::ReadNpy(prov.string());
  if (p.type != mocap::NpyType::Int32 || p.shape.size() != 2 || p.shape[1] != 2 ||
      p.shape[0] != count)
    throw mocap::Error(prov.string() + ": want int32 " + std::to_string(count) + " x 2");
  // The clips' names and own frames (without the ones --pad-short held), by the manifest
  // reader every windows folder goes through.
  const mocap::WindowsManifest manifest = mocap::ReadWindowsManifest(dir);
  const std::vector<std::string>& files = manifest.clip_files;
  const std::vector<int>& own_frames = manifest.clip_frames;
  std::map<int, std::vector<std::int64_t>> by_clip;
  for (std::int64_t i = 0; i < count; ++i) by_clip[p.i32()[2 * i]].push_back(i);
  std::vector<SplitClip> out;
  for (auto& [clip, rows] : by_clip) {
    SplitClip c;
    c.index = clip;
    c.file = clip >= 0 && clip < static_cast<int>(files.size()) ? files[clip] : "";
    c.content = content[rows[0]];
    c.style = style[rows[0]];
    if (c.content < 0 || c.style < 0) continue;
    int frames = 0;
    for (auto r : rows) frames = std::max(frames, p.i32()[2 * r + 1] + T);
    c.values.assign(static_cast<std::size_t>(frames) * D, 0.0f);
    for (auto r : rows) {
      const int start = p.i32()[2 * r + 1];
      window(r, c.values.data() + static_cast<std::ptrdiff_t>(start) * D);
    }
    // A padded clip is itself again: its held frames were not in the file. (The windows of
    // any other clip lie inside its own frames.)
    const int own = clip >= 0 && clip < static_cast<int>(own_frames.size()) ? own_frames[clip] : 0;
    if (own > 0 && own < frames) {
      frames = own;
      c.values.resize(static_cast<std::size_t>(frames) * D);
    }
    c.frames = frames;
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

std::vector<SplitClip> RebuildClips(const WindowsData& data, const std::string& split) {
  const auto& s = SplitOf(data, split);
  const std::size_t fv = static_cast<std::size_t>(data.window) * data.dims;
  return Rebuild(data.dir, split, data.window, data.dims, s.count, s.content, s.style,
                 [&](std::int64_t r, float* out) {
                   std::copy(s.windows.begin() + r * fv, s.windows.begin() + (r + 1) * fv, out);
                 });
}

std::vector<SplitClip> RebuildClips(const std::string& dir, const std::string& split,
                                    const WindowSource& src) {
  Normalizer identity;  // (x - 0) / 1
  identity.a.assign(src.dims(), 0.0f);
  identity.b.assign(src.dims(), 1.0f);
  return Rebuild(dir, split, src.window(), src.dims(), src.count(), src.content(), src.style(),
                 [&](std::int64_t r, float* out) { src.Gather(&r, 1, identity, out); });
}

std::vector<ClipPair> DrawClipPairs(const std::vector<SplitClip>& clips, int pairs,
                                    std::uint64_t seed) {
  std::vector<ClipPair> out;
  if (clips.size() < 2) return out;
  std::uint64_t state = seed * 0x2545F4914F6CDD1Dull + 0xC11Bull;
  std::vector<int> order(clips.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  for (std::size_t i = order.size() - 1; i > 0; --i)
    std::swap(order[i], order[mocap::SplitMix(state) % (i + 1)]);
  for (int k = 0; k < pairs; ++k) {
    const int ci = order[static_cast<std::size_t>(k) % order.size()];
    const auto& c = clips[ci];
    std::vector<int> cands, other_style;
    for (std::size_t j = 0; j < clips.size(); ++j) {
      if (clips[j].style == c.style) continue;
      other_style.push_back(static_cast<int>(j));
      if (clips[j].content != c.content) cands.push_back(static_cast<int>(j));
    }
    if (other_style.empty()) continue;
    if (k % 2 == 1 || cands.empty()) cands = other_style;
    out.push_back({ci, cands[mocap::SplitMix(state) % cands.size()]});
  }
  return out;
}

int ClassifyClip(const Model& classifier, const std::vector<float>& clip, int frames,
                 std::vector<float>* probs) {
  const auto& info = classifier.info();
  int n = 0;
  const auto w = CutWindows(clip, frames, info.dims, info.window, std::max(1, info.window / 2), &n);
  std::vector<float> p;
  classifier.Classify(w, &p);
  auto mean = MeanOfRows(p, p.size() / static_cast<std::size_t>(n));
  const int best = ArgMax(mean);
  if (probs) *probs = std::move(mean);
  return best;
}

std::vector<float> WrittenClip(const std::vector<float>& clip, int frames, const ModelInfo& info,
                               double* skating, std::string* activity,
                               const std::vector<float>* residual_of) {
  if (info.layout != mocap::Layout::Positions70) {
    if (skating) *skating = NAN;
    if (activity) activity->clear();
    return clip;
  }
  const auto layout = mocap::Layout::Positions70;
  mocap::FeatureClip fc;
  fc.layout = layout;
  fc.fps = info.fps > 0 ? info.fps : 30.0;
  fc.frames = Eigen::Map<const mocap::FeatureMatrix>(clip.data(), frames, info.dims);
  mocap::FeatureOptions fo;
  fo.layout = layout;
  fo.pin_feet = true;
  fo.pin_max_correction = mocap::kModelPinReach;
  mocap::FeatureMatrix reference;
  if (residual_of) {
    if (residual_of->size() != clip.size())
      throw mocap::UsageError("WrittenClip: the residual's content clip differs in size");
    reference = Eigen::Map<const mocap::FeatureMatrix>(residual_of->data(), frames, info.dims);
    fo.pin_reference = &reference;
  }
  const auto motion = mocap::FeaturesToMotion(fc, fo);
  const auto sk = mocap::TargetSkeleton(mocap::LayoutTarget(layout));
  if (skating) *skating = mocap::FootSkating(sk, motion).share();
  if (activity) *activity = mocap::ReadActivity(sk, motion).Label();
  // The written motion read back as features, as `mocap classify OUT.bvh` reads a file: through
  // the reading pipeline (BvhToFeatures), whose retargeting also puts the floor found from the
  // feet at y = 0. Without it a result floating above the floor was judged with its float,
  // which no reader of the file sees.
  mocap::PipelineOptions po;
  po.features.layout = layout;
  po.fps = fc.fps;
  const auto back = mocap::MotionToFeatures(sk, motion, po);
  return std::vector<float>(back.frames.data(), back.frames.data() + back.frames.size());
}

ClipEvaluation EvaluateClips(const Model& model, const std::vector<SplitClip>& clips,
                             const Model& style_clf, const Model& content_clf,
                             const EvalOptions& o) {
  ClipEvaluation ev;
  const auto& info = model.info();
  if (!info.traits.transfers() || o.clip_pairs <= 0 || clips.size() < 2) return ev;
  auto to = ClipTransferOptions::FromRun(info);
  if (o.clip_mode == "decode") to.residual = false;
  if (o.clip_mode == "residual") to.residual = true;
  if (std::isfinite(o.clip_strength)) to.strength = o.clip_strength;
  if (o.clip_posture) {
    if (!info.posture_ready)
      throw mocap::UsageError(
          "--clip-posture needs a positions70 run with activity and style heads and its "
          "training split's cells (`mocap tune RUN` adds the cells)");
    to.posture = true;
  }
  if (o.clip_tempo == "off") to.tempo = false;
  if (o.clip_tempo == "on") {
    if (!info.tempo_ready)
      throw mocap::UsageError(
          "--clip-tempo needs a positions70 run with activity and style heads and its cells' "
          "clip lengths (`mocap tune RUN --data W` adds them)");
    to.tempo = true;
  }
  ev.tempo = to.tempo;
  ev.mode = to.residual ? "residual" : "decode";
  ev.strength = to.strength;
  ev.posture = to.posture;

  ev.clips = static_cast<std::int64_t>(clips.size());

  struct Own {
    double skating = NAN;
    std::string activity;
  };
  std::map<int, Own> own_cache;  // content clip -> its own skating and reading, as written
  double hits = 0, kept = 0, both = 0, sk_c = 0, sk_r = 0, act_kept = 0, act_both = 0;
  int sk_n = 0, act_n = 0;
  const auto pairs = DrawClipPairs(clips, o.clip_pairs, o.seed);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto& c = clips[pairs[k].content];
    const auto& s = clips[pairs[k].style];
    ClipPairResult r;
    r.content_clip = c.index;
    r.style_clip = s.index;
    r.content_file = c.file;
    r.style_file = s.file;
    r.content = c.content;
    r.content_style = c.style;
    r.target_style = s.style;
    auto pair_to = to;
    pair_to.content_style = c.style;
    const int style_label = info.traits.style_code ? -1 : s.style;
    // With the style's tempo, the content clip as `mocap transfer --tempo` retimes it.
    std::vector<float> retimed;
    int frames = c.frames;
    if (to.tempo)
      retimed = TempoRetimed(model, c.values, c.frames, s.values, s.frames, style_label, to.hop,
                             &frames, &r.tempo);
    const auto& content_values = retimed.empty() ? c.values : retimed;
    const auto y =
        TransferClip(model, content_values, frames, s.values, s.frames, style_label, pair_to);
    // Judged as written: decoded to the skeleton with the feet pinned (the BVH `mocap
    // transfer` writes), skating measured there, and read back as features.
    double skate = NAN;
    const auto written = WrittenClip(y, frames, info, &skate, &r.activity_result,
                                     pair_to.residual ? &content_values : nullptr);
    std::vector<float> ps, pc;
    r.predicted_style = ClassifyClip(style_clf, written, frames, &ps);
    r.predicted_content = ClassifyClip(content_clf, written, frames, &pc);
    r.p_target_style = ps[r.target_style];
    r.p_content = pc[r.content];
    r.style_hit = r.predicted_style == r.target_style;
    r.content_kept = r.predicted_content == r.content;
    auto it = own_cache.find(c.index);
    if (it == own_cache.end()) {
      Own own;
      WrittenClip(c.values, c.frames, info, &own.skating, &own.activity);
      it = own_cache.emplace(c.index, own).first;
    }
    r.skate_content = it->second.skating;
    r.skate_result = skate;
    r.activity_content = it->second.activity;
    r.activity_kept = !r.activity_content.empty() && r.activity_result == r.activity_content;
    hits += r.style_hit;
    kept += r.content_kept;
    both += r.style_hit && r.content_kept;
    if (!r.activity_content.empty()) {
      ++act_n;
      act_kept += r.activity_kept;
      act_both += r.activity_kept && r.style_hit;
    }
    if (std::isfinite(r.skate_content) && std::isfinite(r.skate_result)) {
      sk_c += r.skate_content;
      sk_r += r.skate_result;
      ++sk_n;
    }
    ev.results.push_back(std::move(r));
    if (o.progress && (k + 1) % 50 == 0)
      o.progress(info.traits.name + ": whole clips, " + std::to_string(k + 1) + " of " +
                 std::to_string(pairs.size()) + " pairs");
  }
  ev.pairs = static_cast<std::int64_t>(ev.results.size());
  if (ev.pairs == 0) return ev;
  ev.done = true;
  ev.style_hit = hits / ev.pairs;
  ev.content_kept = kept / ev.pairs;
  ev.both = both / ev.pairs;
  if (act_n > 0) {
    ev.activity_kept = act_kept / act_n;
    ev.both_activity = act_both / act_n;
  }
  if (sk_n > 0) {
    ev.skate_content = sk_c / sk_n;
    ev.skate_result = sk_r / sk_n;
  }
  std::vector<int> idx(ev.results.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<int>(i);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
    return ev.results[a].p_target_style + ev.results[a].p_content <
           ev.results[b].p_target_style + ev.results[b].p_content;
  });
  idx.resize(std::min<std::size_t>(10, idx.size()));
  ev.worst = idx;
  return ev;
}

}  // namespace style
