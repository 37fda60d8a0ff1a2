// The network of a model kind (private to libstyle): what the trainer, checkpoints and Model call.
// Each kind's network is one file (net_recurrent.cpp holds the paper's five, which share their
// encoder and decoder; net_adain.cpp the temporal-code model) and one line in registry.cpp.
//
// Tensors are batch-first: windows x are B x T x D (normalized features). A content code is
// B x code_size() (a temporal code is flattened), a condition is what Decode takes besides it:
// Model1's style one-hot, a style code, or undefined.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "meta.h"
#include "style/data.h"
#include "style/kinds.h"
#include "style/options.h"

namespace style::nn {

struct Codes {
  torch::Tensor code;        // the content code (SVAE: sampled in training, the mean otherwise)
  torch::Tensor style;       // the style code (kinds with traits().style_code)
  torch::Tensor mu, logvar;  // SVAE
  torch::Tensor logits;      // classifier
};

// The loss terms of one batch, named as in the CSV log; total is what backward runs on. The
// names come from the code that computes the terms (Add), so the log's columns cannot drift.
struct Losses {
  std::vector<std::pair<std::string, torch::Tensor>> terms;
  torch::Tensor total;
  // Logs `value` as `name` and adds weight * value to the total.
  void Add(const std::string& name, const torch::Tensor& value, double weight = 1.0);
};

// Where a batch's rows sit in the global batch of a distributed step: every random draw is made
// for all `total` rows and sliced at `offset`, so that all ranks consume their generators
// alike and the ranks' draws together equal a single process's. total 0: the batch is whole.
struct Shard {
  std::int64_t offset = 0;
  std::int64_t total = 0;
};

// What real windows of each (activity, style) cell look like, in normalized units: the per-feature
// mean and standard deviation over a window's frames, averaged over the cell's windows (cell =
// content * styles + style). adain's cell term (w_cell) moves each transfer by the difference
// between two cells of one activity. Empty until the trainer measures the training split.
struct CellMoments {
  torch::Tensor mean, spread;  // cells x D
  torch::Tensor parts;         // cells x P x D: the mean over each of P equal stretches (P > 1)
  torch::Tensor course;        // cells x K x D: the mean of frames at each of K phases (K > 0)
  torch::Tensor count;         // cells (int64): the windows behind each row
  std::int64_t styles = 0;
  bool empty() const { return !mean.defined(); }
};

// The moments of the windows of `src` (normalized with `norm`) by cell; windows without both
// labels are left out. parts > 1: also the mean over each of `parts` equal stretches of a window
// (frames [p T / parts, (p + 1) T / parts), rounded down).
// phases (N x T int64, src's rows; optional): each frame's phase in 0..course-1 (FramePhases);
// with it and course > 0, also the cells' course: the mean of each cell's frames at each phase
// (a phase no frame of the cell has takes the cell's whole mean).
CellMoments MomentsOfCells(const WindowSource& src, const Normalizer& norm, int contents,
                           int styles, int parts = 1, const torch::Tensor& phases = {},
                           int course = 0);

// The phase of every frame of a split's windows (N x T int64): frame t of a window that starts
// at frame s of a clip of L frames is in phase floor(K (s + t) / L), held frames past the clip's
// end (--pad-short) in the last, K - 1. From the split's provenance and the manifest's clip
// lengths; throws mocap::Error where either is missing or they disagree.
torch::Tensor FramePhases(const std::string& dir, const std::string& split, std::int64_t count,
                          int window, int course);

// adain's cell term (w_cell, net_adain.cpp): how far the transfer z (B x T x D, normalized) moves
// its source x's per-feature mean and standard deviation over the window from what separates the
// cell (content, style) from the cell (content, to_style) in `m`. Squared, averaged over features
// and over the rows whose labels are known and whose two cells have windows; 0 when none has.
// With m.parts, the mean is matched stretch by stretch (squared misses averaged over the
// stretches) in place of the whole window's; the spread stays the whole window's. With m.course
// and `phases` (B x T int64, each frame's phase) too, a stretch's target is the mean over its
// frames of the two cells' course at each frame's phase.
torch::Tensor CellShift(const torch::Tensor& z, const torch::Tensor& x,
                        const torch::Tensor& content, const torch::Tensor& style,
                        const torch::Tensor& to_style, const CellMoments& m,
                        const torch::Tensor& phases = {});

struct Net : torch::nn::Module {
  Net(const ModelOptions& o, const DataShape& s) : options(o), shape(s) {}
  ~Net() override = default;
  const KindTraits& traits() const { return Traits(options.kind); }

  // sample: draw stochastic codes with `gen` (training); otherwise their means. noise_total > 0:
  // draw the noise for that many rows and use rows [noise_offset, noise_offset + B) (Shard).
  virtual Codes Encode(const torch::Tensor& x, bool sample, at::Generator* gen,
                       std::int64_t noise_offset = 0, std::int64_t noise_total = 0) = 0;
  // B x steps x D from content codes and a condition.
  virtual torch::Tensor Decode(const torch::Tensor& code, const torch::Tensor& condition,
                               std::int64_t steps) = 0;
  // The condition that reconstructs windows with their own style (from their codes).
  virtual torch::Tensor OwnCondition(const Codes& codes, std::int64_t batch) const;
  // The condition for style labels (B int64, -1 = none): Model1's one-hot; undefined otherwise.
  virtual torch::Tensor LabelCondition(const torch::Tensor& labels) const;
  // The activity and style logits (B x classes) that the network's own heads read from codes;
  // undefined where it has no such head.
  virtual torch::Tensor ContentLogits(const Codes&) { return {}; }
  virtual torch::Tensor StyleLogits(const Codes&) { return {}; }
  // Content codes drawn from the prior, n x code_size() (generation).
  virtual torch::Tensor PriorCodes(std::int64_t n, at::Generator& gen) const;
  virtual std::int64_t code_size() const { return options.code; }
  // x: B x T x D normalized; style, content: B int64 (-1 unknown). sample: training mode.
  virtual Losses ComputeLosses(const torch::Tensor& x, const torch::Tensor& style,
                               const torch::Tensor& content, at::Generator* gen, bool sample,
                               Shard shard) = 0;

  ModelOptions options;
  DataShape shape;
  // The windows' normalization (x = (physical - a) / b), for terms measured in physical units
  // (adain's w_content_kin). Set by the trainer and the checkpoint reader; empty: identity.
  Normalizer features;
  // The training split's cells (adain's w_cell): set by the trainer before the first step.
  CellMoments cells;
  // The phases of the frames of the batch being trained on (B x T int64, FramePhases), for the
  // cells' course (cell_course): set by the trainer before each training step, undefined
  // elsewhere (the stretches then take the cells' stretches, m.parts).
  torch::Tensor batch_phases;
};
using NetPtr = std::shared_ptr<Net>;

// The network of options.kind (registry.cpp). Throws mocap::UsageError for a kind without one.
NetPtr MakeNet(const ModelOptions& options, const DataShape& shape);

// Model-holder or pointer alike (tests hold a SequenceModel, the trainer a NetPtr).
template <typename M>
Losses ComputeLosses(M& model, const torch::Tensor& x, const torch::Tensor& style,
                     const torch::Tensor& content, at::Generator* gen, bool sample,
                     Shard shard = {}) {
  return model->ComputeLosses(x, style, content, gen, sample, shard);
}
// The names of the terms a network's ComputeLosses returns, in order: computed by running it
// once on two labelled windows (no gradients, its own generator).
std::vector<std::string> LossNames(Net& net);
// The same for a kind and options (builds the network once).
std::vector<std::string> LossNames(const ModelOptions& options, const DataShape& shape = {});

// adain's kinematic content term (w_content_kin, net_adain.cpp): how far the transfer z (B x T
// x D, normalized by `n`; identity when n is empty) moves what the hands of its source x do,
// measured in metres on positions70 columns by no learned model. Each hand's height above its
// shoulder (a raise overhead against a bent-elbow wave at head height) and its sideways speed
// against the chest (a wave's swings): within 5 cm and 1 cm a frame of the source's, a style is
// free to change them; beyond, the excess is penalized squared, in units of 10 cm and 2 cm a
// frame, averaged over frames, rows and the two hands.
torch::Tensor KinematicContent(const torch::Tensor& z, const torch::Tensor& x, const Normalizer& n);

// adain's ground term (w_ground, net_adain.cpp): how far the transfer z's lowest foot joint
// (LeftFoot, LeftToes, RightFoot, RightToes: its height is the world height in positions70)
// leaves its source x's, frame by frame, in metres by no learned model. Within 1 cm a style is
// free; beyond, the excess is penalized squared in units of 2 cm, averaged over frames and rows.
// A transfer then stands on the floor where its source does and leaves it only where the source
// leaves it (a run's flight), instead of floating a few centimetres above it.
torch::Tensor GroundContent(const torch::Tensor& z, const torch::Tensor& x, const Normalizer& n);

// Partners for a transfer cycle: row i of the batch takes the style of row perm[i]. A shard
// pairs its own rows (the ranks of its slice of one global permutation).
torch::Tensor CyclePartners(std::int64_t batch, Shard shard, at::Generator* gen);

}  // namespace style::nn
