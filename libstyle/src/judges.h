// The two small judges of the choice of a run's transfer (private to libstyle, select.h): a style
// and a content classifier trained at the end of training on real training windows only.
#pragma once

#include <ATen/core/Generator.h>
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "style/data.h"

namespace style {

// A judge: two convolutions, the mean over time, a linear layer to the classes.
struct JudgeImpl : torch::nn::Module {
  JudgeImpl(int dims, int classes);
  torch::Tensor forward(const torch::Tensor& x);  // n x T x D normalized -> n x classes logits
  torch::nn::Conv1d c0{nullptr}, c1{nullptr};
  torch::nn::Linear out{nullptr};
};
TORCH_MODULE(Judge);

struct Judges {
  Judge style{nullptr}, content{nullptr};
};

// Trained on real training windows only, for at most `seconds` (at least 20 and at most 600
// steps), batches drawn with gen; returned in eval mode.
Judges TrainJudges(const WindowSource& train, const Normalizer& norm, int styles, int contents,
                   std::uint64_t seed, double seconds, at::Generator& gen);

// A judge's reading of a whole clip (frames x D, physical units) as ClassifyClip reads it: the
// mean probability over its windows of T frames every T/2 frames.
std::vector<float> JudgeClip(Judge judge, const std::vector<float>& clip, int frames, int T, int D,
                             const Normalizer& norm);

}  // namespace style
