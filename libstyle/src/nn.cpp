// Modules, fused autograd functions and losses of the sequence models.
#include "nn.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>

#include "kernels.h"

namespace style::nn {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

const float* Ptr(const torch::Tensor& t) { return t.numel() ? t.data_ptr<float>() : nullptr; }
float* MutPtr(torch::Tensor& t) { return t.numel() ? t.data_ptr<float>() : nullptr; }

struct LstmFunction : torch::autograd::Function<LstmFunction> {
  static variable_list forward(AutogradContext* ctx, torch::Tensor x, torch::Tensor z,
                               torch::Tensor w_x, torch::Tensor w_s, torch::Tensor w_h,
                               torch::Tensor bias) {
    x = x.contiguous();
    z = z.contiguous();
    w_x = w_x.contiguous();
    w_s = w_s.contiguous();
    w_h = w_h.contiguous();
    bias = bias.contiguous();
    kernels::LstmDims d;
    d.batch = x.size(0);
    d.steps = x.size(1);
    d.seq_in = x.size(2);
    d.fixed_in = z.size(1);
    d.hidden = w_h.size(1);
    const auto opts = x.options();
    auto h = torch::empty({d.batch, d.steps, d.hidden}, opts);
    auto c = torch::empty({d.batch, d.steps, d.hidden}, opts);
    auto gates = torch::empty({d.batch, d.steps, 4 * d.hidden}, opts);
    kernels::LstmForward(d, Ptr(x), Ptr(z), Ptr(w_x), Ptr(w_s), Ptr(w_h), Ptr(bias), MutPtr(h),
                         MutPtr(c), MutPtr(gates));
    ctx->save_for_backward({x, z, w_x, w_s, w_h, h, c, gates});
    return {h};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad) {
    const auto s = ctx->get_saved_variables();
    const auto &x = s[0], &z = s[1], &w_x = s[2], &w_s = s[3], &w_h = s[4], &h = s[5], &c = s[6],
               &gates = s[7];
    kernels::LstmDims d;
    d.batch = x.size(0);
    d.steps = x.size(1);
    d.seq_in = x.size(2);
    d.fixed_in = z.size(1);
    d.hidden = w_h.size(1);
    auto dh = grad[0].contiguous();
    auto dx = torch::empty_like(x), dz = torch::empty_like(z), dw_x = torch::empty_like(w_x),
         dw_s = torch::empty_like(w_s), dw_h = torch::empty_like(w_h),
         db = torch::empty({4 * d.hidden}, x.options());
    kernels::LstmBackward(d, Ptr(x), Ptr(z), Ptr(w_x), Ptr(w_s), Ptr(w_h), Ptr(h), Ptr(c),
                          Ptr(gates), Ptr(dh), MutPtr(dx), MutPtr(dz), MutPtr(dw_x), MutPtr(dw_s),
                          MutPtr(dw_h), MutPtr(db));
    return {dx, dz, dw_x, dw_s, dw_h, db};
  }
};

struct LinearFunction : torch::autograd::Function<LinearFunction> {
  static variable_list forward(AutogradContext* ctx, torch::Tensor x, torch::Tensor w,
                               torch::Tensor b) {
    x = x.contiguous();
    w = w.contiguous();
    const std::int64_t n = x.size(0), k = x.size(1), m = w.size(0);
    auto y = torch::empty({n, m}, x.options());
    kernels::LinearForward(n, k, m, Ptr(x), Ptr(w), Ptr(b.contiguous()), MutPtr(y));
    ctx->save_for_backward({x, w});
    return {y};
  }
  static variable_list backward(AutogradContext* ctx, variable_list grad) {
    const auto s = ctx->get_saved_variables();
    const auto &x = s[0], &w = s[1];
    const std::int64_t n = x.size(0), k = x.size(1), m = w.size(0);
    auto dy = grad[0].contiguous();
    auto dx = torch::empty_like(x), dw = torch::empty_like(w), db = torch::empty({m}, x.options());
    kernels::LinearBackward(n, k, m, Ptr(x), Ptr(w), Ptr(dy), MutPtr(dx), MutPtr(dw), MutPtr(db));
    return {dx, dw, db};
  }
};

struct ReverseFunction : torch::autograd::Function<ReverseFunction> {
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, double scale) {
    ctx->saved_data["scale"] = scale;
    return x.clone();
  }
  static variable_list backward(AutogradContext* ctx, variable_list grad) {
    const double scale = ctx->saved_data["scale"].toDouble();
    return {grad[0] * (-scale), torch::Tensor()};
  }
};

torch::Tensor Uniform(std::vector<std::int64_t> shape, double bound) {
  return torch::empty(shape).uniform_(-bound, bound);
}

}  // namespace

torch::Tensor FusedLstm(const torch::Tensor& x, const torch::Tensor& z, const torch::Tensor& w_x,
                        const torch::Tensor& w_s, const torch::Tensor& w_h,
                        const torch::Tensor& bias) {
  return LstmFunction::apply(x, z, w_x, w_s, w_h, bias)[0];
}

torch::Tensor FusedLinear(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b) {
  auto shape = x.sizes().vec();
  const auto flat = x.reshape({-1, x.size(-1)});
  auto y = LinearFunction::apply(flat, w, b)[0];
  shape.back() = w.size(0);
  return y.view(shape);
}

torch::Tensor GradReverse(const torch::Tensor& x, double scale) {
  return ReverseFunction::apply(x, scale);
}

LinearImpl::LinearImpl(int in, int out) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in));
  weight = register_parameter("weight", Uniform({out, in}, bound));
  bias = register_parameter("bias", Uniform({out}, bound));
}

torch::Tensor LinearImpl::forward(const torch::Tensor& x) { return FusedLinear(x, weight, bias); }

RecurrentImpl::RecurrentImpl(CellType cell_, int seq_in_, int fixed_in_, int hidden_)
    : cell(cell_), seq_in(seq_in_), fixed_in(fixed_in_), hidden(hidden_) {
  if (cell == CellType::kGru) {
    gru = register_module(
        "gru", torch::nn::GRU(torch::nn::GRUOptions(seq_in + fixed_in, hidden).batch_first(true)));
    return;
  }
  // torch's LSTM initialization: every weight and bias uniform in +-1/sqrt(hidden).
  const double bound = 1.0 / std::sqrt(static_cast<double>(hidden));
  w_x = seq_in ? register_parameter("w_x", Uniform({4 * hidden, seq_in}, bound))
               : torch::zeros({4 * hidden, 0});
  w_s = fixed_in ? register_parameter("w_s", Uniform({4 * hidden, fixed_in}, bound))
                 : torch::zeros({4 * hidden, 0});
  w_h = register_parameter("w_h", Uniform({4 * hidden, hidden}, bound));
  // One bias stands for torch's b_ih + b_hh; the sum of two uniforms, as torch initializes it.
  bias = register_parameter("bias", Uniform({4 * hidden}, bound) + Uniform({4 * hidden}, bound));
}

torch::Tensor RecurrentImpl::forward(const torch::Tensor& x, const torch::Tensor& z,
                                     std::int64_t steps) {
  const std::int64_t batch = x.defined() ? x.size(0) : z.size(0);
  if (cell == CellType::kGru) {
    torch::Tensor in;
    if (x.defined() && z.defined()) {
      in = torch::cat({x, z.unsqueeze(1).expand({batch, steps, z.size(1)})}, 2);
    } else if (x.defined()) {
      in = x;
    } else {
      in = z.unsqueeze(1).expand({batch, steps, z.size(1)});
    }
    return std::get<0>(gru->forward(in));
  }
  const auto xs = x.defined() ? x : torch::zeros({batch, steps, 0});
  const auto zs = z.defined() ? z : torch::zeros({batch, 0});
  return FusedLstm(xs, zs, w_x, w_s, w_h, bias);
}

MlpImpl::MlpImpl(int in, const std::vector<int>& hidden, int out) {
  int prev = in;
  for (std::size_t i = 0; i <= hidden.size(); ++i) {
    const int next = i < hidden.size() ? hidden[i] : out;
    layers.push_back(register_module("fc" + std::to_string(i), Linear(prev, next)));
    prev = next;
  }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  for (std::size_t i = 0; i < layers.size(); ++i) {
    x = layers[i]->forward(x);
    if (i + 1 < layers.size()) x = torch::relu(x);
  }
  return x;
}

EncoderImpl::EncoderImpl(CellType cell, int in, int hidden, int layers) {
  for (int i = 0; i < layers; ++i)
    rnn.push_back(register_module("rnn" + std::to_string(i),
                                  Recurrent(cell, i == 0 ? in : hidden, 0, hidden)));
}

torch::Tensor EncoderImpl::forward(const torch::Tensor& x) {
  torch::Tensor h = x;
  for (auto& r : rnn) h = r->forward(h, torch::Tensor(), x.size(1));
  return h.select(1, h.size(1) - 1);
}

DecoderImpl::DecoderImpl(CellType cell, int code, int hidden, int layers, int out_dims,
                         bool every_layer) {
  for (int i = 0; i < layers; ++i)
    rnn.push_back(register_module(
        "rnn" + std::to_string(i),
        Recurrent(cell, i == 0 ? 0 : hidden, (i == 0 || every_layer) ? code : 0, hidden)));
  out = register_module("out", Linear(hidden, out_dims));
}

torch::Tensor DecoderImpl::forward(const torch::Tensor& z, std::int64_t steps) {
  torch::Tensor h;
  for (auto& r : rnn) h = r->forward(h, r->fixed_in ? z : torch::Tensor(), steps);
  return out->forward(h);
}

torch::Tensor LabelledCrossEntropy(const torch::Tensor& logits, const torch::Tensor& labels) {
  namespace F = torch::nn::functional;
  if (!labels.ge(0).any().item<bool>()) return torch::zeros({});
  return F::cross_entropy(logits, labels, F::CrossEntropyFuncOptions().ignore_index(-1));
}

void Losses::Add(const std::string& name, const torch::Tensor& value, double weight) {
  terms.emplace_back(name, value);
  const auto w = weight == 1.0 ? value : weight * value;
  total = total.defined() ? total + w : w;
}

torch::Tensor Net::OwnCondition(const Codes&, std::int64_t) const { return {}; }
torch::Tensor Net::LabelCondition(const torch::Tensor&) const { return {}; }
torch::Tensor Net::PriorCodes(std::int64_t n, at::Generator& gen) const {
  return torch::randn({n, code_size()}, gen);
}

torch::Tensor CyclePartners(std::int64_t batch, Shard shard, at::Generator* gen) {
  const std::int64_t rows = shard.total > 0 ? shard.total : batch;
  auto perm = gen ? torch::randperm(rows, *gen, torch::kLong) : torch::randperm(rows);
  if (rows != batch) perm = perm.slice(0, shard.offset, shard.offset + batch).argsort();
  return perm;
}

std::vector<std::string> LossNames(Net& net) {
  torch::NoGradGuard guard;
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  const auto x = torch::zeros({2, net.shape.window, net.shape.dims});
  const auto style = torch::tensor({0, std::min(1, net.shape.styles - 1)}, torch::kLong);
  const auto content = torch::tensor({0, std::min(1, net.shape.contents - 1)}, torch::kLong);
  const bool was_training = net.is_training();
  net.eval();
  const auto l = net.ComputeLosses(x, style, content, &gen, false, {});
  net.train(was_training);
  std::vector<std::string> names;
  for (const auto& t : l.terms) names.push_back(t.first);
  return names;
}

std::vector<std::string> LossNames(const ModelOptions& options, const DataShape& shape) {
  DataShape s = shape;
  s.styles = std::max(2, s.styles);
  s.contents = std::max(2, s.contents);
  auto net = MakeNet(options, s);
  return LossNames(*net);
}

}  // namespace style::nn
