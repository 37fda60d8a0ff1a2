// A trained model loaded from a run folder: generation, reconstruction, style transfer and
// classification on windows, and the stitching of windows over clips longer than one window.
//
// Every window buffer is n x T x D float32, row-major, in physical units (the windows folder's
// units): the model normalizes with the statistics stored in its checkpoint and maps back.
// Nothing here needs torch; the implementation lives in libstyle.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "style/data.h"
#include "style/kinds.h"
#include "style/options.h"

namespace style {

// What real windows of each (activity, style) cell of the training split hold: the per-feature
// mean over a window's frames, averaged over the cell's windows (physical units; cell = content
// * styles + style), and how many windows each cell rests on. Empty for a run whose windows have
// no activity labels, or one trained before the table existed (`mocap tune RUN` adds it).
struct CellTable {
  int contents = 0, styles = 0, dims = 0;
  std::vector<float> mean;          // contents * styles x dims
  std::vector<std::int64_t> count;  // contents * styles
  // How long a clip of each cell lasts: the median of its clips' frames (at the run's fps) over
  // the training split and the clips too short for a window, which no split holds; and how many
  // clips that median rests on. Empty for runs trained before 2026-12-24 (`mocap tune RUN`
  // adds them) or windows folders whose manifest lacks the short clips' lengths.
  std::vector<float> frames;        // contents * styles
  std::vector<std::int64_t> clips;  // contents * styles
  bool empty() const { return mean.empty(); }
};

struct ModelInfo {
  ModelOptions options;
  mocap::Layout layout = mocap::Layout::Positions70;
  int layout_version = 1;
  double fps = 30;
  int window = 0;  // T
  int dims = 0;    // D
  std::vector<std::string> content_names, style_names;
  Normalizer normalizer;
  int epoch = 0;  // epochs trained
  std::int64_t steps = 0;
  KindTraits traits;        // what this kind can do
  TransferRecipe transfer;  // the run's default transfer (chosen on validation, or decode 1)
  CellTable cells;          // the training split's cells (empty: none stored)
  // The model's own heads read the activity and the style of a window (HeadProbabilities), it
  // writes positions70, and the run holds its cells: a transfer can keep the cells' posture
  // (ClipTransferOptions::posture).
  bool posture_ready = false;
  // The same heads, and the cells' clip lengths: a transfer can take the style's tempo
  // (ClipTransferOptions::tempo, TempoFactor).
  bool tempo_ready = false;
};

class Model {
 public:
  // PATH is a run folder (its model.pt, else checkpoint.pt) or a checkpoint file.
  // Throws mocap::Error for a missing, corrupt or foreign checkpoint.
  static Model Load(const std::string& path);
  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;
  ~Model();

  const ModelInfo& info() const;
  // Index of a style name (or a number); throws mocap::UsageError listing the names.
  int StyleIndex(const std::string& name) const;

  // n windows from the prior: SVAE samples a Gaussian fitted to the training codes, the others
  // N(0, I); Model1 decodes with the one-hot `style`, Model2 with the mean style code of the
  // training windows of `style`. style -1: a random style per window. Deterministic in seed.
  std::vector<float> Generate(int n, int style, std::uint64_t seed) const;
  // From now on Generate samples content codes from a Gaussian (mean, full covariance) fitted
  // to the codes of these windows, usually the training split, instead of the model's prior.
  // SVAE checkpoints hold such a fit from the end of training; SAAE, Model1 and Model2 sample
  // N(0, I), which their prior adversary only approximately enforces. In memory only.
  void FitCodeGaussian(const std::vector<float>& windows);
  std::vector<float> Reconstruct(const std::vector<float>& windows) const;
  // Kinds with a style encoder (Model2, adain): the style codes of n windows (n x style_code).
  std::vector<float> StyleCodes(const std::vector<float>& windows) const;
  // Kinds with a style encoder: decodes each window's content code with the given style code:
  // style_code values for every window, or n x style_code values, one code per window.
  std::vector<float> TransferToCode(const std::vector<float>& windows,
                                    const std::vector<float>& style_code) const;
  // Model1, or a style-code kind with the training mean style code of that style.
  std::vector<float> TransferToStyle(const std::vector<float>& windows, int style) const;
  // Window i transferred to style label styles[i] (one label per window, each in range;
  // grouped by label, so each style is decoded once). Throws mocap::UsageError otherwise.
  std::vector<float> TransferToStyles(const std::vector<float>& windows,
                                      const std::vector<int>& styles) const;
  // Each window decoded with its own style: the reconstruction for a style-code kind; Model1
  // decodes with each window's label (`styles`, one per window). What a residual transfer or a
  // strength below 1 subtracts.
  std::vector<float> OwnDecode(const std::vector<float>& windows,
                               const std::vector<int>& styles = {}) const;
  // Kinds with heads on their codes (adain; Model2 with a content head): the probabilities of
  // each activity (n x contents) and of each style (n x styles) that the model's own heads read
  // in each window, one encoding for both; either pointer may be null. A vector is left empty
  // where the run has no such head.
  void HeadProbabilities(const std::vector<float>& windows, std::vector<float>* activity,
                         std::vector<float>* style) const;
  // Classifier: the predicted class of each window (n x classes probabilities if probs).
  std::vector<int> Classify(const std::vector<float>& windows,
                            std::vector<float>* probs = nullptr) const;

 private:
  struct Impl;
  explicit Model(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Windows of `window` frames every `hop` frames over a clip of `frames` x dims values; the last
// window ends at the last frame; a clip shorter than a window is padded with its last frame.
std::vector<float> CutWindows(const std::vector<float>& clip, int frames, int dims, int window,
                              int hop, int* count);
// The inverse of CutWindows: overlapping windows blended with triangular weights (largest in a
// window's middle), back to `frames` x dims.
std::vector<float> BlendWindows(const std::vector<float>& windows, int count, int frames, int dims,
                                int window, int hop);

// Residual transfer (beyond the paper): windows + strength * (transferred - own), where `own` is
// the same windows decoded with their own style (Model2: Reconstruct; Model1: TransferToStyle to
// their label). The decoder supplies only what the style changes; the detail that the
// autoencoder does not reproduce is kept from the content window, and a window transferred to
// its own style (or at strength 0) is itself. All three are n x T x D, physical units; throws
// mocap::UsageError on sizes.
std::vector<float> ResidualTransfer(const std::vector<float>& windows,
                                    const std::vector<float>& transferred,
                                    const std::vector<float>& own, double strength = 1.0);

struct ClipTransferOptions {
  int hop = 0;             // frames between window starts; 0 = half a window
  bool residual = false;   // ResidualTransfer instead of the plain decode
  int content_style = -1;  // Model1 with residual or strength != 1: the content clip's own label
  // How much of the style change to apply: 1 = the model's transfer, 0 = none (the plain
  // decode then gives the reconstruction, the residual the clip itself), above 1 exaggerates.
  double strength = 1.0;
  // positions70: the root velocity of the result rebuilt from its feet in contact
  // (mocap::RootFromStance), so that the decoder's root speed cannot make planted feet slide.
  bool stance_root = true;
  // The cells' posture (ApplyCellPosture; positions70 runs with ModelInfo::posture_ready): the
  // model's heads read the content clip's activity and both clips' styles, and the clip's mean
  // change is set to the shift the training split's cells hold for that activity between the two
  // styles. The model's change keeps its course in time; only its mean over the clip moves.
  bool posture = false;
  // The style's tempo (TempoFactor). TransferClip keeps the content clip's length, so the
  // callers that honour this (`mocap transfer`, Run.transfer, `mocap eval --clip-tempo`)
  // retime the content clip by the factor first (mocap::Retime, RetimePositions70).
  bool tempo = false;
  // The run's own default: the mode and strength stored in it (ModelInfo::transfer).
  static ClipTransferOptions FromRun(const ModelInfo& info);
};

// The fewest windows a cell needs for ApplyCellPosture to take its mean.
inline constexpr std::int64_t kPostureMinWindows = 8;

// The cells' posture: moves `clip` (frames x cells.dims, a transfer of `content`, physical units)
// so that its mean change over the clip, column by column, is `strength` times the shift from
// the cell (activity, from_style) to the cell (activity, to_style), averaged over the
// activities with the weights `activity` (one per activity, summing to 1). An activity whose
// two cells do not both hold kPostureMinWindows windows keeps the transfer's own mean change for
// its share. Only the joint-position columns of positions70 (0 to 62) move; a column's course
// in time is the transfer's. Throws mocap::UsageError on sizes or styles out of range.
void ApplyCellPosture(std::vector<float>* clip, const std::vector<float>& content, int frames,
                      const CellTable& cells, const std::vector<float>& activity, int from_style,
                      int to_style, double strength);

// The fewest clips a cell's median length needs for TempoFactor to use it.
inline constexpr std::int64_t kTempoMinClips = 5;
// The root speed (m/s, of a cell's mean root velocity) above which an activity travels, and
// TempoFactor keeps its timing. Bandai's walks and runs: 0.65 to 3.5; its raises and waves: 0.01
// at most.
inline constexpr double kTempoMaxTravel = 0.25;

// The style's tempo: how long the transfer of `content_clip` into the style of `style_clip` (or
// the label `style` >= 0) should last, as a factor on the content clip's length, at most 1 (a
// transfer is made faster, never slower: slowed, a raise's hold reads as a wave's). The model's
// heads read the content clip's activity (probabilities, the mean over its windows) and the two
// clips' styles; for each activity the factor is the ratio of the cells' median clip lengths,
// (activity, target style) over (activity, content style), averaged in the log with the
// activity's probability (1 for an activity whose two cells rest on fewer than kTempoMinClips
// clips, or whose cells that hold windows travel faster than kTempoMaxTravel: a walk keeps its
// steps' timing, as the decoder gives it the style's stride; a cell of clips all too short for
// a window, such as Bandai's active one-hand raises, takes its activity's), then capped at 1. Needs
// ModelInfo::tempo_ready; throws mocap::UsageError otherwise.
double TempoFactor(const Model& model, const std::vector<float>& content_clip, int content_frames,
                   const std::vector<float>& style_clip, int style_frames, int style, int hop = 0);

// Whole-clip transfer (clips are frames x D, physical units). A style-code kind with style < 0:
// the style code is the mean over the style clip's windows; otherwise `style` is the label
// (style_clip unused).
// Throws mocap::UsageError on bad options.
std::vector<float> TransferClip(const Model& model, const std::vector<float>& content_clip,
                                int content_frames, const std::vector<float>& style_clip,
                                int style_frames, int style, const ClipTransferOptions& options);

}  // namespace style
