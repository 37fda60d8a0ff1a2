// The paper's recurrent models, SVAE, SAAE, Model1 and Model2 (docs/spec.md section 4), and the
// recurrent classifier: one module whose parts are created for the kind at hand.
#include "nn.h"

namespace style::nn {

SequenceModelImpl::SequenceModelImpl(const ModelOptions& o, const DataShape& s) : Net(o, s) {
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

torch::Tensor SequenceModelImpl::OwnCondition(const Codes& c, std::int64_t batch) const {
  // Model1 reconstructs without its label (a zero one-hot) unless transferred.
  if (options.kind == ModelKind::kModel1) return torch::zeros({batch, shape.styles});
  return c.style;  // Model2's style code; undefined for the others
}

torch::Tensor SequenceModelImpl::LabelCondition(const torch::Tensor& labels) const {
  return options.kind == ModelKind::kModel1 ? OneHot(labels) : torch::Tensor();
}

namespace {
namespace F = torch::nn::functional;
}  // namespace

Losses SequenceModelImpl::ComputeLosses(const torch::Tensor& x, const torch::Tensor& style,
                                        const torch::Tensor& content, at::Generator* gen,
                                        bool sample, Shard shard) {
  const ModelOptions& o = options;
  Losses l;
  const std::int64_t rows = shard.total > 0 ? shard.total : x.size(0);
  const auto codes = Encode(x, sample, gen, shard.offset, shard.total);
  if (o.kind == ModelKind::kClassifier) {
    const auto& labels = o.target == "content" ? content : style;
    const auto ce = LabelledCrossEntropy(codes.logits, labels);
    const auto known = labels.ge(0);
    const auto hits = codes.logits.argmax(1).eq(labels).logical_and(known).sum().to(torch::kFloat);
    const auto acc = hits / known.sum().clamp_min(1).to(torch::kFloat);
    l.Add("ce", ce);
    l.terms.emplace_back("accuracy", acc);  // logged, not trained
    return l;
  }
  torch::Tensor cond;
  if (o.kind == ModelKind::kModel1) cond = OneHot(style);
  if (o.kind == ModelKind::kModel2) cond = codes.style;
  const auto r = Decode(codes.code, cond, x.size(1));
  const auto rec = (r - x).pow(2).mean();
  const auto steps = x.size(1);
  const auto dr = r.slice(1, 1, steps) - r.slice(1, 0, steps - 1);
  const auto dx = x.slice(1, 1, steps) - x.slice(1, 0, steps - 1);
  const auto vel = (dr - dx).pow(2).mean();
  l.Add("rec", rec, o.w_rec);
  l.Add("vel", vel, o.w_rec * o.w_velocity);
  if (o.kind == ModelKind::kSvae) {
    const auto kl =
        (-0.5 * (1 + codes.logvar - codes.mu.pow(2) - codes.logvar.exp())).sum(1).mean();
    l.Add("kl", kl, o.w_prior);
    return l;
  }
  // D_a: codes are "fake" (0), prior samples "real" (1). It learns at full rate; the encoder
  // gets the reversed gradient scaled by w_prior, pushing the codes towards N(0, I).
  const auto batch = x.size(0);
  const auto noise = (gen ? torch::randn({rows, o.code}, *gen) : torch::randn({rows, o.code}))
                         .slice(0, shard.offset, shard.offset + batch);
  const auto fake = d_prior->forward(GradReverse(codes.code, o.w_prior));
  const auto real = d_prior->forward(noise);
  l.Add("d_prior", F::binary_cross_entropy_with_logits(fake, torch::zeros_like(fake)) +
                       F::binary_cross_entropy_with_logits(real, torch::ones_like(real)));
  if (o.kind == ModelKind::kSaae) return l;
  l.Add("d_style",
        LabelledCrossEntropy(d_style->forward(GradReverse(codes.code, o.w_style_adv)), style));
  if (o.kind == ModelKind::kModel1) return l;
  l.Add("c_style", LabelledCrossEntropy(c_style->forward(codes.style), style), o.w_style_cls);
  if (d_content) {
    // The discriminator learns the content from the style code at full rate; the encoder gets
    // the reversed gradient, scaled by w_content_adv.
    l.Add("d_content", LabelledCrossEntropy(
                           d_content->forward(GradReverse(codes.style, o.w_content_adv)), content));
  }
  if (c_content)
    l.Add("c_content", LabelledCrossEntropy(c_content->forward(codes.code), content),
          o.w_content_cls);
  if (o.w_cycle > 0) {
    // Transfer consistency: (c_i, s_perm(i)) decoded and encoded again must give back c_i and a
    // style code read as window perm(i)'s style. Without it the decoder can ignore s when c
    // still carries style, and transfer changes nothing.
    const auto perm = CyclePartners(batch, shard, gen);
    auto y = Decode(codes.code, codes.style.index_select(0, perm), x.size(1));
    if (o.cycle_residual) y = x + (y - r);  // the residual transfer (r: the own-style decode)
    const auto again = Encode(y, false, gen);
    l.Add("cycle",
          (again.code - codes.code.detach()).pow(2).mean() +
              LabelledCrossEntropy(c_style->forward(again.style), style.index_select(0, perm)),
          o.w_cycle);
    // The transferred window must still read as its source's activity.
    if (c_content)
      l.Add("cycle_content", LabelledCrossEntropy(c_content->forward(again.code), content),
            o.w_content_cls);
  }
  return l;
}

}  // namespace style::nn
