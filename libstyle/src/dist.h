// The process group of a distributed training run (c10d with the Gloo backend), private to
// libstyle. A group of one (DistOptions not enabled) does nothing, so the training loop calls
// it unconditionally. Every collective waits at most DistOptions::timeout_s and turns a failure
// (a peer that exited, hung or cannot be reached) into a mocap::Error naming this rank.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <vector>

#include "style/trainer.h"

namespace style {

class Group {
 public:
  explicit Group(const DistOptions& options);  // connects (rendezvous at the master's store)
  ~Group();
  Group(const Group&) = delete;
  Group& operator=(const Group&) = delete;

  int rank() const { return rank_; }
  int world() const { return world_; }
  bool active() const { return world_ > 1; }
  // Wall seconds this rank spent in collectives (waiting for peers included).
  double seconds() const { return seconds_; }

  // In place, over all ranks. Tensors must be contiguous CPU tensors of the same shape on
  // every rank.
  void AllReduceSum(torch::Tensor& t);
  void AllReduceSum(std::vector<double>& v);  // element-wise sums, in place
  void Broadcast(torch::Tensor& t);           // from rank 0
  // Rank 0's value of v, and how many ranks hold another one (the same on every rank).
  struct RootComparison {
    std::int64_t root = 0;
    int differing = 0;
  };
  RootComparison CompareWithRoot(std::int64_t v);
  // Sums every parameter's gradient over the ranks (one flat all-reduce).
  void AllReduceGradients(const std::vector<torch::Tensor>& parameters);
  // Rank 0's values of every tensor, in place on all ranks (one flat broadcast).
  void BroadcastTensors(const std::vector<torch::Tensor>& tensors);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int rank_ = 0, world_ = 1;
  double seconds_ = 0;
};

}  // namespace style
