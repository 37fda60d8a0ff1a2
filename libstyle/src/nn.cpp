// Modules, fused autograd functions and losses of the sequence models.
#include "nn.h"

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

SequenceModelImpl::SequenceModelImpl(const ModelOptions& o, const DataShape& s)
    : options(o), shape(s) {
  encoder = register_module("encoder", Encoder(o.cell, s.dims, o.hidden, o.layers));
  if (o.kind == ModelKind::kClassifier) {
    const int classes = o.target == "content" ? s.contents : s.styles;
    to_class = register_module("to_class", Linear(o.hidden, classes));
    return;
  }
  to_code = register_module("to_code", Linear(o.hidden, o.code));
  int cond = 0;
  if (o.kind == ModelKind::kSvae)
    to_logvar = register_module("to_logvar", Linear(o.hidden, o.code));
  if (o.kind == ModelKind::kModel1) cond = s.styles;
  if (o.kind == ModelKind::kModel2) {
    to_style = register_module("to_style", Linear(o.hidden, o.style_code));
    cond = o.style_code;
  }
  decoder = register_module("decoder", Decoder(o.cell, o.code + cond, o.hidden, o.layers, s.dims,
                                               o.condition_every_layer));
  if (o.kind != ModelKind::kSvae)
    d_prior = register_module("d_prior", Mlp(o.code, o.prior_hidden, 1));
  if (o.kind == ModelKind::kModel1 || o.kind == ModelKind::kModel2)
    d_style = register_module("d_style", Mlp(o.code, o.style_hidden, s.styles));
  if (o.kind == ModelKind::kModel2)
    c_style = register_module("c_style", Mlp(o.style_code, o.style_hidden, s.styles));
  if (o.kind == ModelKind::kModel2 && o.w_content_adv > 0 && s.contents > 0)
    d_content = register_module("d_content", Mlp(o.style_code, o.style_hidden, s.contents));
  if (o.kind == ModelKind::kModel2 && o.w_content_cls > 0 && s.contents > 0)
    c_content = register_module("c_content", Mlp(o.code, o.style_hidden, s.contents));
}

Codes SequenceModelImpl::Encode(const torch::Tensor& x, bool sample, at::Generator* gen,
                                std::int64_t noise_offset, std::int64_t noise_total) {
  Codes out;
  const auto h = encoder->forward(x);
  if (to_class) {
    out.logits = to_class->forward(h);
    return out;
  }
  out.code = to_code->forward(h);
  if (to_logvar) {
    out.mu = out.code;
    out.logvar = to_logvar->forward(h);
    if (sample) {
      const std::int64_t b = out.mu.size(0), c = out.mu.size(1);
      const std::int64_t rows = noise_total > 0 ? noise_total : b;
      const auto eps = (gen ? torch::randn({rows, c}, *gen) : torch::randn({rows, c}))
                           .slice(0, noise_offset, noise_offset + b);
      out.code = out.mu + eps * torch::exp(0.5 * out.logvar);
    }
  }
  if (to_style) out.style = to_style->forward(h);
  return out;
}

torch::Tensor SequenceModelImpl::OneHot(const torch::Tensor& style) const {
  const auto known = style.ge(0);
  auto oh = torch::one_hot(style.clamp_min(0), shape.styles).to(torch::kFloat);
  return oh * known.unsqueeze(1).to(torch::kFloat);
}

torch::Tensor SequenceModelImpl::Decode(const torch::Tensor& code, const torch::Tensor& cond,
                                        std::int64_t steps) {
  const auto z = cond.defined() ? torch::cat({code, cond}, 1) : code;
  return decoder->forward(z, steps);
}

namespace {

namespace F = torch::nn::functional;

// Cross-entropy over the labelled rows (label -1 = unknown); zero when none is labelled.
torch::Tensor LabelledCrossEntropy(const torch::Tensor& logits, const torch::Tensor& labels) {
  if (!labels.ge(0).any().item<bool>()) return torch::zeros({});
  return F::cross_entropy(logits, labels, F::CrossEntropyFuncOptions().ignore_index(-1));
}

}  // namespace

std::vector<std::string> LossNames(const ModelOptions& o) {
  switch (o.kind) {
    case ModelKind::kClassifier:
      return {"ce", "accuracy"};
    case ModelKind::kSvae:
      return {"rec", "vel", "kl"};
    case ModelKind::kSaae:
      return {"rec", "vel", "d_prior"};
    case ModelKind::kModel1:
      return {"rec", "vel", "d_prior", "d_style"};
    case ModelKind::kModel2: {
      std::vector<std::string> names = {"rec", "vel", "d_prior", "d_style", "c_style"};
      if (o.w_content_adv > 0) names.push_back("d_content");
      if (o.w_content_cls > 0) names.push_back("c_content");
      if (o.w_cycle > 0) names.push_back("cycle");
      if (o.w_cycle > 0 && o.w_content_cls > 0) names.push_back("cycle_content");
      return names;
    }
  }
  return {};
}

Losses ComputeLosses(SequenceModel& model, const torch::Tensor& x, const torch::Tensor& style,
                     const torch::Tensor& content, at::Generator* gen, bool sample, Shard shard) {
  const ModelOptions& o = model->options;
  Losses l;
  const std::int64_t rows = shard.total > 0 ? shard.total : x.size(0);
  const auto codes = model->Encode(x, sample, gen, shard.offset, shard.total);
  if (o.kind == ModelKind::kClassifier) {
    const auto& labels = o.target == "content" ? content : style;
    const auto ce = LabelledCrossEntropy(codes.logits, labels);
    const auto known = labels.ge(0);
    const auto hits = codes.logits.argmax(1).eq(labels).logical_and(known).sum().to(torch::kFloat);
    const auto acc = hits / known.sum().clamp_min(1).to(torch::kFloat);
    l.terms = {{"ce", ce}, {"accuracy", acc}};
    l.total = ce;
    return l;
  }
  torch::Tensor cond;
  if (o.kind == ModelKind::kModel1) cond = model->OneHot(style);
  if (o.kind == ModelKind::kModel2) cond = codes.style;
  const auto r = model->Decode(codes.code, cond, x.size(1));
  const auto rec = (r - x).pow(2).mean();
  const auto steps = x.size(1);
  const auto dr = r.slice(1, 1, steps) - r.slice(1, 0, steps - 1);
  const auto dx = x.slice(1, 1, steps) - x.slice(1, 0, steps - 1);
  const auto vel = (dr - dx).pow(2).mean();
  l.terms = {{"rec", rec}, {"vel", vel}};
  l.total = o.w_rec * (rec + o.w_velocity * vel);
  if (o.kind == ModelKind::kSvae) {
    const auto kl =
        (-0.5 * (1 + codes.logvar - codes.mu.pow(2) - codes.logvar.exp())).sum(1).mean();
    l.terms.emplace_back("kl", kl);
    l.total = l.total + o.w_prior * kl;
    return l;
  }
  // D_a: codes are "fake" (0), prior samples "real" (1). It learns at full rate; the encoder
  // gets the reversed gradient scaled by w_prior, pushing the codes towards N(0, I).
  const auto batch = x.size(0);
  const auto noise = (gen ? torch::randn({rows, o.code}, *gen) : torch::randn({rows, o.code}))
                         .slice(0, shard.offset, shard.offset + batch);
  const auto fake = model->d_prior->forward(GradReverse(codes.code, o.w_prior));
  const auto real = model->d_prior->forward(noise);
  const auto d_prior = F::binary_cross_entropy_with_logits(fake, torch::zeros_like(fake)) +
                       F::binary_cross_entropy_with_logits(real, torch::ones_like(real));
  l.terms.emplace_back("d_prior", d_prior);
  l.total = l.total + d_prior;
  if (o.kind == ModelKind::kSaae) return l;
  const auto d_style =
      LabelledCrossEntropy(model->d_style->forward(GradReverse(codes.code, o.w_style_adv)), style);
  l.terms.emplace_back("d_style", d_style);
  l.total = l.total + d_style;
  if (o.kind == ModelKind::kModel1) return l;
  const auto c_style = LabelledCrossEntropy(model->c_style->forward(codes.style), style);
  l.terms.emplace_back("c_style", c_style);
  l.total = l.total + o.w_style_cls * c_style;
  if (model->d_content) {
    // The discriminator learns the content from the style code at full rate; the encoder gets
    // the reversed gradient, scaled by w_content_adv.
    const auto d_content = LabelledCrossEntropy(
        model->d_content->forward(GradReverse(codes.style, o.w_content_adv)), content);
    l.terms.emplace_back("d_content", d_content);
    l.total = l.total + d_content;
  }
  if (model->c_content) {
    const auto c_content = LabelledCrossEntropy(model->c_content->forward(codes.code), content);
    l.terms.emplace_back("c_content", c_content);
    l.total = l.total + o.w_content_cls * c_content;
  }
  if (o.w_cycle > 0) {
    // Transfer consistency: (c_i, s_perm(i)) decoded and encoded again must give back c_i and a
    // style code read as window perm(i)'s style. Without it the decoder can ignore s when c
    // still carries style, and transfer changes nothing.
    auto perm = gen ? torch::randperm(rows, *gen, torch::kLong) : torch::randperm(rows);
    // A shard pairs its own windows: the ranks of its slice of the global permutation.
    if (rows != batch) perm = perm.slice(0, shard.offset, shard.offset + batch).argsort();
    auto y = model->Decode(codes.code, codes.style.index_select(0, perm), x.size(1));
    if (o.cycle_residual) y = x + (y - r);  // the residual transfer (r: the own-style decode)
    const auto again = model->Encode(y, false, gen);
    const auto cycle =
        (again.code - codes.code.detach()).pow(2).mean() +
        LabelledCrossEntropy(model->c_style->forward(again.style), style.index_select(0, perm));
    l.terms.emplace_back("cycle", cycle);
    l.total = l.total + o.w_cycle * cycle;
    if (model->c_content) {
      // The transferred window must still read as its source's activity.
      const auto kept = LabelledCrossEntropy(model->c_content->forward(again.code), content);
      l.terms.emplace_back("cycle_content", kept);
      l.total = l.total + o.w_content_cls * kept;
    }
  }
  return l;
}

}  // namespace style::nn
