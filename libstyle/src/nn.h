// LibTorch modules of the sequence models (private to libstyle: the only header with torch).
//
// Tensors are batch-first: windows x are B x T x D (normalized features), codes B x C. The
// LSTM layers run the fused kernels of kernels.h through custom autograd functions; GRU
// layers use torch::nn::GRU. Every linear layer runs on the Eigen kernel as well.
#pragma once

#include <torch/torch.h>

#include <string>
#include <utility>
#include <vector>

#include "net.h"

namespace style::nn {

// Autograd-aware wrappers of the kernels. x: B x T x I (I may be 0), z: B x S (S may be 0).
torch::Tensor FusedLstm(const torch::Tensor& x, const torch::Tensor& z, const torch::Tensor& w_x,
                        const torch::Tensor& w_s, const torch::Tensor& w_h,
                        const torch::Tensor& bias);
// x: ... x K, w: M x K, b: M.
torch::Tensor FusedLinear(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b);
// Identity forward; backward multiplies the gradient by -scale (Ganin and Lempitsky 2015).
torch::Tensor GradReverse(const torch::Tensor& x, double scale);

struct LinearImpl : torch::nn::Module {
  LinearImpl(int in, int out);
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor weight, bias;
};
TORCH_MODULE(Linear);

// One recurrent layer fed a per-step input (seq_in features, may be 0) and an input that is
// the same at every step (fixed_in features, may be 0): the decoder's code.
struct RecurrentImpl : torch::nn::Module {
  RecurrentImpl(CellType cell, int seq_in, int fixed_in, int hidden);
  // x: B x T x seq_in (undefined when seq_in = 0), z: B x fixed_in (undefined when 0).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& z, std::int64_t steps);
  CellType cell;
  int seq_in, fixed_in, hidden;
  torch::Tensor w_x, w_s, w_h, bias;  // LSTM
  torch::nn::GRU gru{nullptr};        // GRU
};
TORCH_MODULE(Recurrent);

struct MlpImpl : torch::nn::Module {
  MlpImpl(int in, const std::vector<int>& hidden, int out);
  torch::Tensor forward(torch::Tensor x);
  std::vector<Linear> layers;
};
TORCH_MODULE(Mlp);

// Stacked recurrent layers; returns the top layer's last state, B x hidden.
struct EncoderImpl : torch::nn::Module {
  EncoderImpl(CellType cell, int in, int hidden, int layers);
  torch::Tensor forward(const torch::Tensor& x);
  std::vector<Recurrent> rnn;
};
TORCH_MODULE(Encoder);

// Stacked recurrent layers fed the code z (B x C) at every step (first layer, or every layer),
// then a linear map to out features: B x steps x out.
struct DecoderImpl : torch::nn::Module {
  DecoderImpl(CellType cell, int code, int hidden, int layers, int out, bool every_layer);
  torch::Tensor forward(const torch::Tensor& z, std::int64_t steps);
  std::vector<Recurrent> rnn;
  Linear out{nullptr};
};
TORCH_MODULE(Decoder);

// Cross-entropy over the labelled rows (label -1 = unknown); zero when none is labelled.
torch::Tensor LabelledCrossEntropy(const torch::Tensor& logits, const torch::Tensor& labels);

// The paper's recurrent models (SVAE, SAAE, Model1, Model2) and the recurrent classifier: they
// share the encoder and decoder, and only the parts a kind uses are created and registered
// (net_recurrent.cpp).
struct SequenceModelImpl : Net {
  SequenceModelImpl(const ModelOptions& options, const DataShape& shape);
  Codes Encode(const torch::Tensor& x, bool sample, at::Generator* gen,
               std::int64_t noise_offset = 0, std::int64_t noise_total = 0) override;
  // condition: Model1 style one-hot (B x styles), Model2 style code; undefined otherwise.
  torch::Tensor Decode(const torch::Tensor& code, const torch::Tensor& condition,
                       std::int64_t steps) override;
  torch::Tensor OwnCondition(const Codes& codes, std::int64_t batch) const override;
  torch::Tensor LabelCondition(const torch::Tensor& labels) const override;
  torch::Tensor ContentLogits(const Codes& c) override {
    return c_content ? c_content->forward(c.code) : torch::Tensor();
  }
  torch::Tensor StyleLogits(const Codes& c) override {
    return c_style ? c_style->forward(c.style) : torch::Tensor();
  }
  Losses ComputeLosses(const torch::Tensor& x, const torch::Tensor& style,
                       const torch::Tensor& content, at::Generator* gen, bool sample,
                       Shard shard) override;
  torch::Tensor OneHot(const torch::Tensor& style) const;  // -1 gives a zero row
  Encoder encoder{nullptr};
  Linear to_code{nullptr}, to_logvar{nullptr}, to_style{nullptr}, to_class{nullptr};
  Decoder decoder{nullptr};
  Mlp d_prior{nullptr}, d_style{nullptr}, c_style{nullptr};
  Mlp d_content{nullptr};  // Model2 with w_content_adv > 0: content from the style code
  Mlp c_content{nullptr};  // Model2 with w_content_cls > 0: content from the content code
};
TORCH_MODULE(SequenceModel);

}  // namespace style::nn
