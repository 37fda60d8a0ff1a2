// Checkpoint files (private to libstyle): a torch archive holding "meta" (RunMeta as JSON),
// "model" and "optimizer" (sub-archives), "rng" (the training generator's state) and
// "codebook" (what generation samples from: SVAE code mean and Cholesky factor, Model2 mean
// style code per style; and the training split's cells, for the cells' posture).
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>

#include "meta.h"
#include "net.h"

namespace style {

struct Codebook {
  torch::Tensor code_mean;    // SVAE: C
  torch::Tensor code_chol;    // SVAE: C x C
  torch::Tensor style_means;  // kinds with a style code: styles x style_code
  torch::Tensor style_seen;   // the same: styles (1 where the style had training windows)
  // Runs with activity labels: the training split's cells (style::CellTable, physical units):
  // cells x D float means and cells int64 window counts.
  torch::Tensor cell_mean, cell_count;
  // The same cells' clip lengths (style::CellTable::frames): cells float median frames and
  // cells int64 clip counts, over the training split and the clips too short for a window.
  torch::Tensor cell_frames, cell_clips;
};

struct Checkpoint {
  RunMeta meta;
  nn::NetPtr model;
  std::unique_ptr<torch::optim::Adam> optimizer;  // only when loaded with_optimizer
  torch::Tensor rng_state;
  Codebook codebook;
};

// The checkpoint file a RUN argument names: a run folder's model.pt (else its checkpoint.pt, for
// a run that has not finished an epoch), or the path itself.
std::string CheckpointFile(const std::string& path);

// Mean and Cholesky factor of the covariance of codes z (N x C), with a small jitter on the
// diagonal: the Gaussian that Generate samples content codes from when the codebook holds one.
void FitGaussian(const torch::Tensor& z, Codebook* book);

std::unique_ptr<torch::optim::Adam> MakeOptimizer(nn::Net& model, double lr);
// Writes atomically.
void SaveCheckpoint(const std::string& path, const RunMeta& meta, nn::Net& model,
                    torch::optim::Adam* optimizer, const at::Generator* gen,
                    const Codebook& codebook);
// Throws mocap::Error: missing file, not a torch archive, truncated, foreign metadata, or
// tensors that do not match the metadata.
Checkpoint LoadCheckpoint(const std::string& path, bool with_optimizer);

}  // namespace style
