// Cutting long clips into windows and blending them back.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "mocap/error.h"
#include "mocap/features.h"
#include "stitch.h"
#include "style/model.h"

namespace style {
namespace {

std::vector<int> Starts(int frames, int window, int hop) {
  std::vector<int> s;
  const int last = std::max(0, frames - window);
  for (int t = 0; t < last; t += hop) s.push_back(t);
  s.push_back(last);
  return s;
}

}  // namespace

std::vector<float> CutWindows(const std::vector<float>& clip, int frames, int dims, int window,
                              int hop, int* count) {
  if (frames < 1 || dims < 1 || window < 1 || hop < 1)
    throw mocap::UsageError("CutWindows: frames, dims, window and hop must be >= 1");
  if (static_cast<std::int64_t>(clip.size()) != static_cast<std::int64_t>(frames) * dims)
    throw mocap::UsageError("CutWindows: clip size is not frames x dims");
  const auto starts = Starts(frames, window, hop);
  std::vector<float> out(starts.size() * window * dims);
  for (std::size_t w = 0; w < starts.size(); ++w)
    for (int t = 0; t < window; ++t) {
      const int src = std::min(starts[w] + t, frames - 1);
      std::copy_n(clip.begin() + static_cast<std::ptrdiff_t>(src) * dims, dims,
                  out.begin() + (static_cast<std::ptrdiff_t>(w) * window + t) * dims);
    }
  *count = static_cast<int>(starts.size());
  return out;
}

std::vector<float> BlendWindows(const std::vector<float>& windows, int count, int frames, int dims,
                                int window, int hop) {
  const auto starts = Starts(frames, window, hop);
  if (static_cast<int>(starts.size()) != count ||
      static_cast<std::int64_t>(windows.size()) != static_cast<std::int64_t>(count) * window * dims)
    throw mocap::UsageError("BlendWindows: window count does not match frames and hop");
  std::vector<double> acc(static_cast<std::size_t>(frames) * dims, 0.0), weight(frames, 0.0);
  for (int w = 0; w < count; ++w)
    for (int t = 0; t < window && starts[w] + t < frames; ++t) {
      const double k = std::min(t + 1, window - t);
      const int f = starts[w] + t;
      weight[f] += k;
      for (int j = 0; j < dims; ++j)
        acc[static_cast<std::size_t>(f) * dims + j] +=
            k * windows[(static_cast<std::size_t>(w) * window + t) * dims + j];
    }
  std::vector<float> out(acc.size());
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < dims; ++j)
      out[static_cast<std::size_t>(f) * dims + j] =
          static_cast<float>(acc[static_cast<std::size_t>(f) * dims + j] / weight[f]);
  return out;
}

std::vector<float> ResidualTransfer(const std::vector<float>& windows,
                                    const std::vector<float>& transferred,
                                    const std::vector<float>& own, double strength) {
  if (transferred.size() != windows.size() || own.size() != windows.size())
    throw mocap::UsageError("ResidualTransfer: the three window sets differ in size");
  std::vector<float> out(windows.size());
  const float a = static_cast<float>(strength);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = windows[i] + a * (transferred[i] - own[i]);
  return out;
}

ClipTransferOptions ClipTransferOptions::FromRun(const ModelInfo& info) {
  ClipTransferOptions o;
  o.residual = info.transfer.mode == "residual";
  o.strength = info.transfer.strength;
  o.tempo = info.transfer.tempo && info.tempo_ready;
  return o;
}

void ApplyCellPosture(std::vector<float>* clip, const std::vector<float>& content, int frames,
                      const CellTable& cells, const std::vector<float>& activity, int from_style,
                      int to_style, double strength) {
  const int d = cells.dims, nc = cells.contents, ns = cells.styles;
  const std::size_t n = static_cast<std::size_t>(std::max(0, frames)) * std::max(0, d);
  if (cells.empty() || d < 63 || frames < 1 || clip->size() != n || content.size() < n ||
      cells.mean.size() != static_cast<std::size_t>(nc) * ns * d ||
      cells.count.size() != static_cast<std::size_t>(nc) * ns ||
      activity.size() != static_cast<std::size_t>(nc))
    throw mocap::UsageError(
        "ApplyCellPosture: the clip, the cells and the activity differ in size");
  if (from_style < 0 || from_style >= ns || to_style < 0 || to_style >= ns)
    throw mocap::UsageError("ApplyCellPosture: a style out of range");
  constexpr int kCols = 63;  // positions70's 21 joint positions
  // The transfer's own mean change, column by column.
  std::vector<double> own(kCols, 0.0);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < kCols; ++j) {
      const std::size_t i = static_cast<std::size_t>(f) * d + j;
      own[j] += (static_cast<double>((*clip)[i]) - content[i]) / frames;
    }
  // The change the cells ask for, activity by activity; a thin cell gives the transfer's own.
  std::vector<double> want(kCols, 0.0);
  for (int c = 0; c < nc; ++c) {
    const double w = activity[static_cast<std::size_t>(c)];
    if (w == 0) continue;
    const std::size_t from = static_cast<std::size_t>(c) * ns + from_style;
    const std::size_t to = static_cast<std::size_t>(c) * ns + to_style;
    const bool known =
        cells.count[from] >= kPostureMinWindows && cells.count[to] >= kPostureMinWindows;
    for (int j = 0; j < kCols; ++j)
      want[j] += w * (known ? strength * (static_cast<double>(cells.mean[to * d + j]) -
                                          cells.mean[from * d + j])
                            : own[j]);
  }
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < kCols; ++j) {
      const std::size_t i = static_cast<std::size_t>(f) * d + j;
      (*clip)[i] = static_cast<float>((*clip)[i] + (want[j] - own[j]));
    }
}

std::vector<float> MeanOfRows(const std::vector<float>& values, std::size_t columns) {
  std::vector<float> m(columns, 0.0f);
  const std::size_t rows = values.size() / std::max<std::size_t>(1, columns);
  for (std::size_t r = 0; r < rows; ++r)
    for (std::size_t k = 0; k < columns; ++k)
      m[k] += values[r * columns + k] / static_cast<float>(rows);
  return m;
}

int ArgMax(const std::vector<float>& values) {
  return static_cast<int>(std::max_element(values.begin(), values.end()) - values.begin());
}

namespace {

// The model's own reading of a transfer: the content windows' activity (the mean over windows of
// its heads' probabilities) and style, and the style clip's style (or the label `style` >= 0).
void HeadReading(const Model& model, const std::vector<float>& content_windows,
                 const std::vector<float>& style_windows, int style, ClipTransferParts* p) {
  const auto& info = model.info();
  const std::size_t styles = info.style_names.size();
  std::vector<float> activity, own_style, other_style;
  model.HeadProbabilities(content_windows, &activity, &own_style);
  p->activity = MeanOfRows(activity, info.content_names.size());
  p->from_style = ArgMax(MeanOfRows(own_style, styles));
  if (style >= 0) {
    p->to_style = style;
  } else {
    model.HeadProbabilities(style_windows, nullptr, &other_style);
    p->to_style = ArgMax(MeanOfRows(other_style, styles));
  }
}

}  // namespace

bool ActivityTravels(const CellTable& cells, int c) {
  const std::size_t n = static_cast<std::size_t>(std::max(0, cells.contents)) *
                        static_cast<std::size_t>(std::max(0, cells.styles));
  if (c < 0 || c >= cells.contents || cells.dims < 70 || cells.count.size() != n ||
      cells.mean.size() != n * static_cast<std::size_t>(cells.dims))
    return true;  // nothing to read it from: keep the timing
  double fastest = -1;
  for (int s = 0; s < cells.styles; ++s) {
    const std::size_t cell = static_cast<std::size_t>(c) * cells.styles + s;
    if (cells.count[cell] < 1) continue;
    const float* m = cells.mean.data() + cell * static_cast<std::size_t>(cells.dims);
    fastest = std::max<double>(
        fastest, std::hypot(m[mocap::positions70::kRootVelX], m[mocap::positions70::kRootVelZ]));
  }
  return fastest < 0 || fastest > kTempoMaxTravel;
}

double TempoFactor(const Model& model, const std::vector<float>& content_clip, int content_frames,
                   const std::vector<float>& style_clip, int style_frames, int style, int hop) {
  const auto& info = model.info();
  if (!info.tempo_ready)
    throw mocap::UsageError(
        "the style's tempo needs a positions70 run with activity and style heads and its "
        "cells' clip lengths (`mocap tune RUN --data W` adds them, W made by `mocap windows` "
        "from 2026-12-24 on)");
  if (style >= static_cast<int>(info.style_names.size()))
    throw mocap::UsageError("tempo: style " + std::to_string(style) + " out of range");
  if (hop <= 0) hop = std::max(1, info.window / 2);
  ClipTransferParts p;
  int n = 0;
  const auto content = CutWindows(content_clip, content_frames, info.dims, info.window, hop, &n);
  std::vector<float> style_windows;
  if (style < 0)
    style_windows = CutWindows(style_clip, style_frames, info.dims, info.window, hop, &n);
  HeadReading(model, content, style_windows, style, &p);
  const auto& cells = info.cells;
  double log_factor = 0;
  for (int c = 0; c < cells.contents; ++c) {
    const double w = p.activity[static_cast<std::size_t>(c)];
    const std::size_t from = static_cast<std::size_t>(c) * cells.styles + p.from_style;
    const std::size_t to = static_cast<std::size_t>(c) * cells.styles + p.to_style;
    if (w <= 0 || cells.clips[from] < kTempoMinClips || cells.clips[to] < kTempoMinClips ||
        !(cells.frames[from] > 0) || !(cells.frames[to] > 0))
      continue;
    // An activity that travels keeps its steps' timing: the decoder sets its stride, and a
    // faster clip would take the style's pace twice (Bandai's walks made lively read as runs).
    if (ActivityTravels(cells, c)) continue;
    log_factor += w * std::log(static_cast<double>(cells.frames[to]) / cells.frames[from]);
  }
  return std::min(1.0, std::exp(log_factor));
}

std::vector<float> TempoRetimed(const Model& model, const std::vector<float>& content_clip,
                                int content_frames, const std::vector<float>& style_clip,
                                int style_frames, int style, int hop, int* frames, double* factor) {
  const double k =
      TempoFactor(model, content_clip, content_frames, style_clip, style_frames, style, hop);
  if (factor) *factor = k;
  *frames = content_frames;
  if (k == 1.0) return {};
  return mocap::RetimePositions70(content_clip, content_frames, k, frames);
}

ClipTransferParts PrepareClipTransfer(const Model& model, const std::vector<float>& content_clip,
                                      int content_frames, const std::vector<float>& style_clip,
                                      int style_frames, int style, const ClipTransferOptions& o,
                                      bool with_own) {
  const auto& info = model.info();
  if (!(o.strength >= 0) || !std::isfinite(o.strength))
    throw mocap::UsageError("transfer strength must be a number >= 0");
  ClipTransferParts p;
  p.hop = o.hop > 0 ? o.hop : std::max(1, info.window / 2);
  p.content = CutWindows(content_clip, content_frames, info.dims, info.window, p.hop, &p.count);
  std::vector<float> style_windows;  // the style clip's, where its style code is the style
  if (info.traits.style_code && style < 0) {
    int m = 0;
    style_windows = CutWindows(style_clip, style_frames, info.dims, info.window, p.hop, &m);
    const auto codes = model.StyleCodes(style_windows);
    const int k = info.options.style_code;
    std::vector<float> mean(k, 0.0f);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < k; ++j) mean[j] += codes[static_cast<std::size_t>(i) * k + j] / m;
    p.transferred = model.TransferToCode(p.content, mean);
  } else {
    p.transferred = model.TransferToStyle(p.content, style);
  }
  if (with_own || o.residual || o.strength != 1.0) {
    if (info.traits.style_label && o.content_style < 0)
      throw mocap::UsageError(
          "a residual or scaled Model1 transfer needs the content clip's own style");
    p.own = model.OwnDecode(p.content, info.traits.style_label
                                           ? std::vector<int>(p.count, o.content_style)
                                           : std::vector<int>());
  }
  if (o.posture && !info.posture_ready)
    throw mocap::UsageError(
        "the cells' posture needs a positions70 run with activity and style heads and the "
        "training split's cells (`mocap tune RUN` stores them)");
  if (o.posture) HeadReading(model, p.content, style_windows, style, &p);
  return p;
}

std::vector<float> FinishClipTransfer(const Model& model, const ClipTransferParts& p,
                                      const std::vector<float>& content_clip, int content_frames,
                                      const ClipTransferOptions& o) {
  const auto& info = model.info();
  if (!(o.strength >= 0) || !std::isfinite(o.strength))
    throw mocap::UsageError("transfer strength must be a number >= 0");
  std::vector<float> out = p.transferred;
  if (o.residual || o.strength != 1.0) {
    if (p.own.size() != p.transferred.size())
      throw mocap::UsageError("FinishClipTransfer: the parts lack the own decode");
    // The plain decode at a strength: own + strength * (out - own).
    out = ResidualTransfer(o.residual ? p.content : p.own, p.transferred, p.own, o.strength);
  }
  auto clip = BlendWindows(out, p.count, content_frames, info.dims, info.window, p.hop);
  if (o.posture) {
    if (p.activity.empty())
      throw mocap::UsageError("FinishClipTransfer: the parts lack the model's reading");
    ApplyCellPosture(&clip, content_clip, content_frames, info.cells, p.activity, p.from_style,
                     p.to_style, o.strength);
  }
  if (info.layout == mocap::Layout::Positions70) {
    // Where the content turns, and by how much, is what it does: a transfer keeps its turn
    // rate. The demo's model added about 33 degrees of turn to anything made proud, and its
    // straight sad walk made proud was read as a turn.
    for (int f = 0; f < content_frames; ++f) {
      const std::size_t i = static_cast<std::size_t>(f) * info.dims + mocap::positions70::kTurn;
      clip[i] = content_clip[i];
    }
  }
  if (o.stance_root && info.layout == mocap::Layout::Positions70) {
    const double fps = info.fps > 0 ? info.fps : 30.0;
    if (o.residual) {
      // Residually too: the content's own root velocity plus the change the stance makes, the
      // result's stance less the content's. The content's true root path is not replaced by
      // one rebuilt from estimated contacts (which drifts: 4.7 cm on average over a Bandai
      // walk), and at strength 0 the content comes back exactly.
      std::vector<float> own_stance(
          content_clip.begin(),
          content_clip.begin() + static_cast<std::ptrdiff_t>(content_frames) * info.dims);
      mocap::RootFromStance(own_stance.data(), content_frames, fps);
      mocap::RootFromStance(clip.data(), content_frames, fps);
      for (int f = 0; f < content_frames; ++f)
        for (int c : {mocap::positions70::kRootVelX, mocap::positions70::kRootVelZ}) {
          const std::size_t i = static_cast<std::size_t>(f) * info.dims + c;
          clip[i] = content_clip[i] + (clip[i] - own_stance[i]);
        }
    } else {
      mocap::RootFromStance(clip.data(), content_frames, fps);
    }
  }
  return clip;
}

std::vector<float> TransferClip(const Model& model, const std::vector<float>& content_clip,
                                int content_frames, const std::vector<float>& style_clip,
                                int style_frames, int style, const ClipTransferOptions& o) {
  const auto parts = PrepareClipTransfer(model, content_clip, content_frames, style_clip,
                                         style_frames, style, o, false);
  return FinishClipTransfer(model, parts, content_clip, content_frames, o);
}

}  // namespace style
