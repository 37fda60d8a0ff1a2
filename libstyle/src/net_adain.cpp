// adain (beyond the paper): a temporal content code and a style injected by adaptive instance
// normalization, after Aberman et al. 2020 and GenMoStyle (Guo et al. 2024); our own design.
//
// Model2 squeezes a window into one content vector, which loses fine activity detail (raise
// versus wave, which hand). Here the content encoder keeps time: 1-D convolutions, two of stride
// 2, give `code` channels every 4 frames, instance-normalized over time so that the per-channel
// statistics, which carry much of a style, are taken out. A style encoder pools convolutions
// over the whole window into a `style_code` vector. The decoder upsamples the content code back
// to T frames, and after each convolution replaces the feature statistics with a scale and a
// shift computed from the style code (FiLM / AdaIN).
//
// Losses: reconstruction and velocity (as the paper's), each window decoded from its own content
// code and the style code of another window of its style and another activity (so that the
// activity has to come through the content code), a style classifier on the style code,
// a style discriminator on the content code with a reversed gradient, a content classifier on
// the content code (w_content_cls), an activity discriminator on the style code with a reversed
// gradient (w_content_adv), and the transfer cycle (w_cycle): decode each window's
// content with another window's style, encode again, and ask for the same content code, the
// partner's style from the style classifier and the source's activity from the content head.
// With w_content_judge, a content judge on the motion itself (FeatureJudge below) must also read
// each transferred window as its source's activity. With w_content_kin, each transfer must keep
// what its hands do (KinematicContent below), measured in metres on the motion, by no model.
// With w_realism, a discriminator given the (activity, style) cell (RealismJudge below) tells
// real windows of each cell from the transfers meant to be of it, and each transfer must pass
// for a real window of its source's activity in its partner's style. With w_ground, each transfer
// keeps its source's lowest foot on the floor (GroundContent below), by no model. With w_cell,
// each residual transfer moves its source's per-feature mean and spread as real windows of its
// activity differ between its style and its partner's (CellShift below, from the training
// split's cells); with cell_parts > 1 the mean is matched stretch by stretch along the window.
// With film_time, part of the decoder's scale and shift varies along the window with the content
// code (a convolution over the code beside the style code, SPADE-like), added to the FiLM.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "mocap/error.h"
#include "mocap/npy.h"
#include "mocap/windows.h"
#include "nn.h"

namespace style::nn {
namespace {

namespace F = torch::nn::functional;

torch::nn::Conv1d Conv(int in, int out, int k, int stride = 1) {
  // Padding keeps the length at stride 1 (odd k) and halves it at stride 2 (k = 4).
  const int pad = stride == 1 ? k / 2 : (k - stride) / 2;
  return torch::nn::Conv1d(torch::nn::Conv1dOptions(in, out, k).stride(stride).padding(pad));
}

torch::Tensor Act(const torch::Tensor& x) {
  return F::leaky_relu(x, F::LeakyReLUFuncOptions().negative_slope(0.2));
}

// Instance normalization over time (B x C x T), no affine part.
torch::Tensor InstanceNorm(const torch::Tensor& h) {
  const auto mean = h.mean(2, true);
  const auto var = (h - mean).pow(2).mean(2, true);
  return (h - mean) / torch::sqrt(var + 1e-5);
}

std::int64_t Half(std::int64_t t) { return (t + 2 - 4) / 2 + 1; }  // a stride-2 conv, k 4, pad 1

// A classifier on a temporal code (B x C x T'): a convolution, then the mean over time.
struct TemporalHeadImpl : torch::nn::Module {
  TemporalHeadImpl(int in, int hidden, int classes) {
    conv = register_module("conv", Conv(in, hidden, 3));
    out = register_module("out", Linear(hidden, classes));
  }
  torch::Tensor forward(const torch::Tensor& c) {
    return out->forward(Act(conv->forward(c)).mean(2));
  }
  torch::nn::Conv1d conv{nullptr};
  Linear out{nullptr};
};
TORCH_MODULE(TemporalHead);

// A content judge on feature windows (B x T x D): two convolutions, the mean over time, a linear
// layer. It learns from real windows (forward); Frozen gives the same logits through detached
// weights, so that a loss on a generated window moves the generator and never the judge.
struct FeatureJudgeImpl : torch::nn::Module {
  FeatureJudgeImpl(int dims, int hidden, int classes) {
    c0 = register_module("c0", Conv(dims, hidden, 5));
    c1 = register_module("c1", Conv(hidden, hidden, 4, 2));
    out = register_module("out", Linear(hidden, classes));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    const auto h = Act(c1->forward(Act(c0->forward(x.transpose(1, 2)))));
    return out->forward(h.mean(2));
  }
  torch::Tensor Frozen(const torch::Tensor& x) {
    // The padding Conv gives: 2 for c0 (k 5, stride 1), 1 for c1 (k 4, stride 2).
    auto conv = [](const torch::nn::Conv1d& c, const torch::Tensor& h, int stride, int pad) {
      return F::conv1d(h, c->weight.detach(),
                       F::Conv1dFuncOptions().bias(c->bias.detach()).stride(stride).padding(pad));
    };
    const auto h = Act(conv(c1, Act(conv(c0, x.transpose(1, 2), 1, 2)), 2, 1));
    return F::linear(h.mean(2), out->weight.detach(), out->bias.detach());
  }
  torch::nn::Conv1d c0{nullptr}, c1{nullptr};
  Linear out{nullptr};
};
TORCH_MODULE(FeatureJudge);

// A discriminator of real windows against transfers, given the cell each should belong to:
// three convolutions (two of stride 2; 22 frames seen at once, about 0.7 s at 30 fps), the mean
// over time, one logit per (activity, style) cell. With frozen, the same logits through detached
// weights, so that the model's loss on a transfer moves the model and never the discriminator.
struct RealismJudgeImpl : torch::nn::Module {
  RealismJudgeImpl(int dims, int hidden, int cells) {
    c0 = register_module("c0", Conv(dims, hidden, 5));
    c1 = register_module("c1", Conv(hidden, hidden, 4, 2));
    c2 = register_module("c2", Conv(hidden, hidden, 4, 2));
    c3 = register_module("c3", Conv(hidden, hidden, 3));
    out = register_module("out", Linear(hidden, cells));
  }
  torch::Tensor forward(const torch::Tensor& x, bool frozen) {
    auto weight = [&](const torch::Tensor& w) { return frozen ? w.detach() : w; };
    // The padding Conv gives: k / 2 at stride 1, (k - 2) / 2 at stride 2.
    auto conv = [&](const torch::nn::Conv1d& c, const torch::Tensor& h, int stride) {
      const auto k = c->weight.size(2);
      return Act(F::conv1d(h, weight(c->weight),
                           F::Conv1dFuncOptions()
                               .bias(weight(c->bias))
                               .stride(stride)
                               .padding(stride == 1 ? k / 2 : (k - stride) / 2)));
    };
    auto h = conv(c0, x.transpose(1, 2), 1);
    h = conv(c3, conv(c2, conv(c1, h, 2), 2), 1);
    return F::linear(h.mean(2), weight(out->weight), weight(out->bias));
  }
  torch::nn::Conv1d c0{nullptr}, c1{nullptr}, c2{nullptr}, c3{nullptr};
  Linear out{nullptr};
};
TORCH_MODULE(RealismJudge);

// The cell of each row, content * styles + style; -1 where either label is unknown.
torch::Tensor Cells(const torch::Tensor& content, const torch::Tensor& style, std::int64_t styles) {
  const auto known = (content >= 0).logical_and(style >= 0);
  return torch::where(known, content * styles + style, torch::full_like(content, -1));
}

// The non-saturating GAN loss of the cell's logit, over the rows of a known cell: softplus(-z)
// for "real", softplus(z) for "transfer"; zero when no row has one.
torch::Tensor RealismLoss(const torch::Tensor& logits, const torch::Tensor& cells, bool real) {
  const auto known = cells >= 0;
  const auto n = known.sum();
  if (n.item<std::int64_t>() == 0) return logits.sum() * 0;
  const auto z = logits.gather(1, cells.clamp_min(0).unsqueeze(1)).squeeze(1);
  const auto per_row = F::softplus(real ? -z : z);
  return (per_row * known.to(per_row.dtype())).sum() / n.to(per_row.dtype());
}

// For each row, a row of the same style and another activity (else the same style, else itself),
// drawn with `gen` for all rows of the global batch so that distributed ranks stay in step.
torch::Tensor StylePeers(const torch::Tensor& style, const torch::Tensor& content, Shard shard,
                         at::Generator* gen) {
  const std::int64_t b = style.size(0);
  const std::int64_t rows = shard.total > 0 ? shard.total : b;
  const auto u = (gen ? torch::rand({rows}, *gen) : torch::rand({rows}))
                     .slice(0, shard.offset, shard.offset + b)
                     .contiguous();
  const auto st = style.contiguous(), ct = content.contiguous();
  const auto* s = st.data_ptr<std::int64_t>();
  const auto* c = ct.data_ptr<std::int64_t>();
  const auto* r = u.data_ptr<float>();
  std::vector<std::int64_t> out(b);
  std::vector<std::int64_t> other, same;
  for (std::int64_t i = 0; i < b; ++i) {
    other.clear();
    same.clear();
    for (std::int64_t j = 0; j < b; ++j) {
      if (j == i || s[i] < 0 || s[j] != s[i]) continue;
      same.push_back(j);
      if (c[i] < 0 || c[j] != c[i]) other.push_back(j);
    }
    const auto& pick = !other.empty() ? other : same;
    out[i] = pick.empty() ? i
                          : pick[std::min<std::size_t>(
                                pick.size() - 1, static_cast<std::size_t>(r[i] * pick.size()))];
  }
  return torch::tensor(out, torch::kLong);
}

struct AdainNet : Net {
  AdainNet(const ModelOptions& o, const DataShape& s) : Net(o, s) {
    const int h = o.hidden, d = s.dims;
    t1 = Half(s.window);
    t2 = Half(t1);
    if (t2 < 1) throw mocap::UsageError("adain needs windows of at least 4 frames");
    for (const auto& [flag, weight] :
         {std::pair<const char*, double>{"--w-content-kin", o.w_content_kin},
          std::pair<const char*, double>{"--w-ground", o.w_ground}})
      if (weight > 0 && d < 63)
        throw mocap::UsageError(
            std::string(flag) +
            " reads joint positions: it needs positions70 windows (these have " +
            std::to_string(d) + " numbers a frame)");
    e0 = register_module("e0", Conv(d, h, 5));
    e1 = register_module("e1", Conv(h, h, 4, 2));
    e2 = register_module("e2", Conv(h, o.code, 4, 2));
    s0 = register_module("s0", Conv(d, h, 5));
    s1 = register_module("s1", Conv(h, h, 4, 2));
    s2 = register_module("s2", Conv(h, h, 4, 2));
    s_out = register_module("s_out", Linear(h, o.style_code));
    d0 = register_module("d0", Conv(o.code, h, 3));
    d1 = register_module("d1", Conv(h, h, 5));
    d2 = register_module("d2", Conv(h, h, 5));
    d_out = register_module("d_out", Conv(h, d, 5));
    film = register_module("film", Linear(o.style_code + (o.film_content ? o.code : 0), 6 * h));
    if (o.film_content) summary = register_module("summary", Conv(o.code, o.code, 3));
    if (o.film_time) {
      // The part of the scale and shift that varies along the window: zero at the start, so that
      // training begins from the window-constant FiLM and moves away from it only as it pays.
      along0 = register_module("along0", Conv(o.code + o.style_code, h, 3));
      along1 = register_module("along1", Conv(h, 6 * h, 3));
      torch::NoGradGuard no_grad;
      along1->weight.zero_();
      along1->bias.zero_();
    }
    c_style = register_module("c_style", Mlp(o.style_code, o.style_hidden, s.styles));
    d_style = register_module("d_style", TemporalHead(o.code, h, s.styles));
    if (o.w_content_cls > 0 && s.contents > 0)
      c_content = register_module("c_content", TemporalHead(o.code, h, s.contents));
    if (o.w_content_judge > 0 && s.contents > 0)
      j_content = register_module("j_content", FeatureJudge(d, h, s.contents));
    if (o.w_content_adv > 0 && s.contents > 0)
      d_content = register_module("d_content", Mlp(o.style_code, o.style_hidden, s.contents));
    if (o.w_realism > 0 && s.contents > 0)
      r_judge = register_module("r_judge", RealismJudge(d, h, s.contents * s.styles));
  }

  torch::Tensor NormalizeCode(const torch::Tensor& h) const {
    if (options.content_norm == "none") return h;
    if (options.content_norm == "mean") return h - h.mean(2, true);
    return InstanceNorm(h);
  }

  std::int64_t code_size() const override { return static_cast<std::int64_t>(options.code) * t2; }

  Codes Encode(const torch::Tensor& x, bool, at::Generator*, std::int64_t, std::int64_t) override {
    const auto xt = x.transpose(1, 2);  // B x D x T
    auto h = Act(e0->forward(xt));
    h = Act(InstanceNorm(e1->forward(h)));
    Codes c;
    c.code = NormalizeCode(e2->forward(h)).flatten(1);
    auto g = Act(s0->forward(xt));
    g = Act(s1->forward(g));
    g = Act(s2->forward(g));
    c.style = s_out->forward(g.mean(2));
    return c;
  }

  torch::Tensor Temporal(const torch::Tensor& code) const {
    return code.view({code.size(0), options.code, t2});
  }

  torch::Tensor Decode(const torch::Tensor& code, const torch::Tensor& style,
                       std::int64_t steps) override {
    // With film_content, the scale and shift also see what the content does: a summary of its
    // code (a convolution, then the mean over time), so that one style can stand differently in
    // a raise and in a wave.
    const auto c = Temporal(code);
    const auto condition =
        summary ? torch::cat({style, Act(summary->forward(c)).mean(2)}, 1) : style;
    const auto p = film->forward(condition).chunk(6, 1);
    auto up = [](const torch::Tensor& h, std::int64_t t) {
      if (h.size(2) == t) return h;
      return F::interpolate(h, F::InterpolateFuncOptions()
                                   .size(std::vector<std::int64_t>{t})
                                   .mode(torch::kLinear)
                                   .align_corners(false));
    };
    // With film_time, a scale and shift every 4 frames as well, from the content code at that
    // time beside the style code (SPADE-like), stretched to each stage's length: a style can
    // then hold the arms one way while a wave swings and another while it rests.
    std::vector<torch::Tensor> q;
    if (along0) {
      const auto s = style.unsqueeze(2).expand({c.size(0), style.size(1), c.size(2)});
      q = along1->forward(Act(along0->forward(torch::cat({c, s}, 1)))).chunk(6, 1);
    }
    auto mod = [&](const torch::Tensor& h, int i) {
      auto gamma = p[2 * i].unsqueeze(2), beta = p[2 * i + 1].unsqueeze(2);
      if (!q.empty()) {
        gamma = gamma + up(q[2 * i], h.size(2));
        beta = beta + up(q[2 * i + 1], h.size(2));
      }
      return Act(InstanceNorm(h) * (1 + gamma) + beta);
    };
    auto h = mod(d0->forward(c), 0);
    h = mod(d1->forward(up(h, t1)), 1);
    h = mod(d2->forward(up(h, steps)), 2);
    return d_out->forward(h).transpose(1, 2);
  }

  torch::Tensor OwnCondition(const Codes& c, std::int64_t) const override { return c.style; }

  torch::Tensor ContentLogits(const Codes& c) override {
    return c_content ? c_content->forward(Temporal(c.code)) : torch::Tensor();
  }
  torch::Tensor StyleLogits(const Codes& c) override { return c_style->forward(c.style); }

  torch::Tensor PriorCodes(std::int64_t, at::Generator&) const override {
    throw mocap::UsageError("adain has no prior over content codes: it transfers, not generates");
  }

  Losses ComputeLosses(const torch::Tensor& x, const torch::Tensor& style,
                       const torch::Tensor& content, at::Generator* gen, bool,
                       Shard shard) override {
    const auto& o = options;
    Losses l;
    const auto codes = Encode(x, false, gen, 0, 0);
    // Each window is rebuilt from its own content code and the style code of a peer: another
    // window of the same style and, where the batch has one, another activity. The style code
    // can then carry only what windows of one style share, and the activity must come through
    // the content code, which is what a transfer keeps.
    const auto peers = StylePeers(style, content, shard, gen);
    const auto r = Decode(codes.code, codes.style.index_select(0, peers), x.size(1));
    const auto steps = x.size(1);
    const auto dr = r.slice(1, 1, steps) - r.slice(1, 0, steps - 1);
    const auto dx = x.slice(1, 1, steps) - x.slice(1, 0, steps - 1);
    l.Add("rec", (r - x).pow(2).mean(), o.w_rec);
    l.Add("vel", (dr - dx).pow(2).mean(), o.w_rec * o.w_velocity);
    l.Add("c_style", LabelledCrossEntropy(c_style->forward(codes.style), style), o.w_style_cls);
    // The discriminator reads the style from the content code at full rate; the encoder gets
    // the reversed gradient, scaled by w_style_adv.
    l.Add("d_style",
          LabelledCrossEntropy(d_style->forward(GradReverse(Temporal(codes.code), o.w_style_adv)),
                               style));
    if (c_content)
      l.Add("c_content", LabelledCrossEntropy(c_content->forward(Temporal(codes.code)), content),
            o.w_content_cls);
    // The activity discriminator reads the activity from the style code; the style encoder gets
    // the reversed gradient, scaled by w_content_adv, so that a wave's style clip cannot hand
    // its raised, bent arm to the content it is applied to.
    if (d_content)
      l.Add("d_content",
            LabelledCrossEntropy(d_content->forward(GradReverse(codes.style, o.w_content_adv)),
                                 content));
    if (o.w_cycle > 0) {
      const auto perm = CyclePartners(x.size(0), shard, gen);
      const auto y = Decode(codes.code, codes.style.index_select(0, perm), steps);
      const auto again = Encode(y, false, gen, 0, 0);
      l.Add("cycle",
            (again.code - codes.code.detach()).pow(2).mean() +
                LabelledCrossEntropy(c_style->forward(again.style), style.index_select(0, perm)),
            o.w_cycle);
      if (c_content)
        l.Add("cycle_content",
              LabelledCrossEntropy(c_content->forward(Temporal(again.code)), content),
              o.w_content_cls);
      // What the hands do, kept in both forms a transfer takes: the decode y and the residual x + y
      // - r.
      if (o.w_content_kin > 0)
        l.Add("kin_content",
              KinematicContent(y, x, features) + KinematicContent(x + y - r, x, features),
              o.w_content_kin);
      if (o.w_ground > 0)
        l.Add("ground", GroundContent(y, x, features) + GroundContent(x + y - r, x, features),
              o.w_ground);
      // The judge learns the activity from the real windows at full rate, and reads the
      // transfer as `transfer --residual` makes it: x + d(c, s_partner) - d(c, s_same style),
      // the decode with a peer of the window's own style standing in for its own style code.
      if (j_content) {
        l.Add("j_content", LabelledCrossEntropy(j_content->forward(x), content));
        l.Add("judged_transfer", LabelledCrossEntropy(j_content->Frozen(x + y - r), content),
              o.w_content_judge);
      }
      // The discriminator learns, at full rate, real windows of each cell against the residual
      // transfers (detached) meant to be of that cell: the source's activity, the partner's
      // style. The model is asked, through the detached weights, for transfers that it takes
      // for real windows of their cell: a raise made feminine must look like a real feminine
      // raise, not like a wave.
      if (r_judge) {
        const auto fake = x + y - r;
        const auto styles = static_cast<std::int64_t>(shape.styles);
        const auto real_cells = Cells(content, style, styles);
        const auto fake_cells = Cells(content, style.index_select(0, perm), styles);
        l.Add("d_real", RealismLoss(r_judge->forward(x, false), real_cells, true) +
                            RealismLoss(r_judge->forward(fake.detach(), false), fake_cells, false));
        l.Add("realism", RealismLoss(r_judge->forward(fake, true), fake_cells, true), o.w_realism);
      }
      // The residual transfer, as `transfer --residual` makes it, moved as real windows of the
      // source's activity move from the source's style to the partner's: the one supervision of
      // a transfer that the data hold, since every activity was recorded in every style.
      if (o.w_cell > 0)
        l.Add("cell",
              CellShift(x + y - r, x, content, style, style.index_select(0, perm), cells,
                        batch_phases),
              o.w_cell);
    }
    return l;
  }

  std::int64_t t1 = 0, t2 = 0;  // lengths after the first and second stride-2 convolution
  torch::nn::Conv1d e0{nullptr}, e1{nullptr}, e2{nullptr};  // content encoder
  torch::nn::Conv1d s0{nullptr}, s1{nullptr}, s2{nullptr};  // style encoder
  Linear s_out{nullptr};
  torch::nn::Conv1d d0{nullptr}, d1{nullptr}, d2{nullptr}, d_out{nullptr};  // decoder
  Linear film{nullptr};  // style code (and content summary) -> scale and shift of the decoder
  torch::nn::Conv1d summary{nullptr};  // film_content: the content code's summary for FiLM
  torch::nn::Conv1d along0{nullptr}, along1{nullptr};  // film_time: FiLM along the window
  Mlp c_style{nullptr}, d_content{nullptr};
  TemporalHead d_style{nullptr}, c_content{nullptr};
  FeatureJudge j_content{nullptr};  // w_content_judge > 0: the activity read from the motion
  RealismJudge r_judge{nullptr};    // w_realism > 0: real windows of a cell against transfers
};

// Column c of windows w (B x T x D) in physical units: normalized by `n` when it has the windows'
// dims, else taken as physical already (the kinematic terms' "identity when n is empty").
torch::Tensor PhysicalColumn(const torch::Tensor& w, int c, const Normalizer& n) {
  const auto v = w.select(2, c);
  if (n.dims() != w.size(2)) return v;
  return v * n.b[static_cast<std::size_t>(c)] + n.a[static_cast<std::size_t>(c)];
}

}  // namespace

torch::Tensor KinematicContent(const torch::Tensor& z, const torch::Tensor& x,
                               const Normalizer& n) {
  auto column = [&](const torch::Tensor& w, int c) { return PhysicalColumn(w, c, n); };
  constexpr int kChest = 2;
  constexpr int kHands[2][2] = {{8, 6}, {12, 10}};  // LeftHand, LeftUpperArm; RightHand, ...
  auto excess = [](const torch::Tensor& d, double free, double unit) {
    return (F::relu(d.abs() - free) / unit).pow(2).mean();
  };
  torch::Tensor loss = torch::zeros({}, x.options());
  for (const auto& hs : kHands) {
    auto height = [&](const torch::Tensor& w) {
      return column(w, 3 * hs[0] + 1) - column(w, 3 * hs[1] + 1);
    };
    auto swing = [&](const torch::Tensor& w) {
      const auto side = column(w, 3 * hs[0]) - column(w, 3 * kChest);
      const auto t = side.size(1);
      return side.slice(1, 1, t) - side.slice(1, 0, t - 1);
    };
    loss =
        loss + excess(height(z) - height(x), 0.05, 0.10) + excess(swing(z) - swing(x), 0.01, 0.02);
  }
  return loss / 2;
}

torch::Tensor GroundContent(const torch::Tensor& z, const torch::Tensor& x, const Normalizer& n) {
  constexpr int kFeet[4] = {15, 16, 19, 20};  // LeftFoot, LeftToes, RightFoot, RightToes
  auto lowest = [&](const torch::Tensor& w) {
    std::vector<torch::Tensor> heights;
    for (int j : kFeet) heights.push_back(PhysicalColumn(w, 3 * j + 1, n));
    return std::get<0>(torch::stack(heights, 2).min(2));
  };
  return (F::relu((lowest(z) - lowest(x)).abs() - 0.01) / 0.02).pow(2).mean();
}

namespace {
// The mean and standard deviation over time of windows w (B x T x D): two B x D tensors.
std::pair<torch::Tensor, torch::Tensor> WindowMoments(const torch::Tensor& w) {
  const auto mean = w.mean(1);
  const auto var = (w - mean.unsqueeze(1)).pow(2).mean(1);
  return {mean, torch::sqrt(var + 1e-8)};
}

// The mean over each of `parts` equal stretches of windows w (B x T x D), frames
// [p T / parts, (p + 1) T / parts): B x parts x D.
torch::Tensor PartMeans(const torch::Tensor& w, std::int64_t parts) {
  const auto t = w.size(1);
  std::vector<torch::Tensor> means;
  for (std::int64_t p = 0; p < parts; ++p) {
    const auto b = p * t / parts, e = std::max(b + 1, (p + 1) * t / parts);
    means.push_back(w.slice(1, b, e).mean(1));
  }
  return torch::stack(means, 1);
}
}  // namespace

CellMoments MomentsOfCells(const WindowSource& src, const Normalizer& norm, int contents,
                           int styles, int parts, const torch::Tensor& phases, int course) {
  const std::int64_t cells = static_cast<std::int64_t>(contents) * styles;
  const std::int64_t d = src.dims();
  CellMoments m;
  m.styles = styles;
  m.mean = torch::zeros({cells, d});
  m.spread = torch::zeros({cells, d});
  m.count = torch::zeros({cells}, torch::kLong);
  const std::int64_t p = std::min<std::int64_t>(parts, src.window());
  if (p > 1) m.parts = torch::zeros({cells, p, d});
  const std::int64_t k = phases.defined() ? course : 0;
  if (k > 0 &&
      (phases.dim() != 2 || phases.size(0) != src.count() || phases.size(1) != src.window()))
    throw mocap::Error("the cells' course: " + std::to_string(src.count()) + " x " +
                       std::to_string(src.window()) + " frame phases wanted");
  torch::Tensor course_count;
  if (k > 0) {
    m.course = torch::zeros({cells * k, d});
    course_count = torch::zeros({cells * k});
  }
  if (cells == 0) {
    if (k > 0) m.course = m.course.view({0, k, d});
    return m;
  }
  torch::NoGradGuard no_grad;
  const auto& ct = src.content();
  const auto& st = src.style();
  constexpr std::int64_t kChunk = 512;
  for (std::int64_t b = 0; b < src.count(); b += kChunk) {
    const std::int64_t e = std::min(src.count(), b + kChunk);
    auto x = torch::empty({e - b, src.window(), d});
    src.GatherRange(b, e, norm, x.data_ptr<float>());
    std::vector<std::int64_t> rows, cell;
    for (std::int64_t i = b; i < e; ++i) {
      const auto c = ct[static_cast<std::size_t>(i)], s = st[static_cast<std::size_t>(i)];
      if (c < 0 || s < 0 || c >= contents || s >= styles) continue;
      rows.push_back(i - b);
      cell.push_back(static_cast<std::int64_t>(c) * styles + s);
    }
    if (rows.empty()) continue;
    const auto idx = torch::tensor(cell, torch::kLong);
    const auto labelled = x.index_select(0, torch::tensor(rows, torch::kLong));
    const auto [mean, sd] = WindowMoments(labelled);
    if (p > 1) m.parts.index_add_(0, idx, PartMeans(labelled, p));
    if (k > 0) {
      // Each frame to its cell's row of its phase.
      const auto ph = phases.slice(0, b, e).index_select(0, torch::tensor(rows, torch::kLong));
      const auto slot = (idx.unsqueeze(1) * k + ph.clamp(0, k - 1)).reshape({-1});
      m.course.index_add_(0, slot, labelled.reshape({-1, d}));
      course_count.index_add_(0, slot, torch::ones({slot.size(0)}));
    }
    m.mean.index_add_(0, idx, mean);
    m.spread.index_add_(0, idx, sd);
    m.count.index_add_(0, idx, torch::ones({idx.size(0)}, torch::kLong));
  }
  const auto n = m.count.clamp_min(1).to(torch::kFloat).unsqueeze(1);
  m.mean /= n;
  m.spread /= n;
  if (p > 1) m.parts /= n.unsqueeze(2);
  if (k > 0) {
    // A phase that no frame of its cell reached takes the cell's whole mean.
    const auto seen = (course_count > 0).unsqueeze(1);
    const auto whole = m.mean.repeat_interleave(k, 0);
    m.course = torch::where(seen, m.course / course_count.clamp_min(1).unsqueeze(1), whole)
                   .view({cells, k, d});
  }
  return m;
}

torch::Tensor FramePhases(const std::string& dir, const std::string& split, std::int64_t count,
                          int window, int course) {
  const std::string prov = dir + "/" + split + "/provenance.npy";
  const auto p = mocap::ReadNpy(prov);
  if (p.type != mocap::NpyType::Int32 || p.shape.size() != 2 || p.shape[1] != 2 ||
      p.shape[0] != count)
    throw mocap::Error(prov + ": want int32 " + std::to_string(count) + " x 2 (clip, start)");
  const mocap::WindowsManifest manifest = mocap::ReadWindowsManifest(dir);
  auto out = torch::empty({count, window}, torch::kLong);
  auto* o = out.data_ptr<std::int64_t>();
  for (std::int64_t i = 0; i < count; ++i) {
    const int clip = p.i32()[2 * i], start = p.i32()[2 * i + 1];
    const int frames = clip >= 0 && clip < static_cast<int>(manifest.clip_frames.size())
                           ? manifest.clip_frames[static_cast<std::size_t>(clip)]
                           : 0;
    if (frames <= 0 || start < 0 || start >= frames)
      throw mocap::Error(prov + ": window " + std::to_string(i) + " (clip " + std::to_string(clip) +
                         ", frame " + std::to_string(start) + ") has no clip length in " +
                         manifest.path);
    for (int t = 0; t < window; ++t) {
      const std::int64_t f = start + t;
      o[i * window + t] = f >= frames ? course - 1 : f * course / frames;
    }
  }
  return out;
}

torch::Tensor CellShift(const torch::Tensor& z, const torch::Tensor& x,
                        const torch::Tensor& content, const torch::Tensor& style,
                        const torch::Tensor& to_style, const CellMoments& m,
                        const torch::Tensor& phases) {
  // No cells (windows without activity labels): nothing to ask.
  if (m.empty() || m.styles < 1 || m.count.size(0) == 0) return z.sum() * 0;
  const auto cells = m.count.size(0);
  const auto known = (content >= 0)
                         .logical_and(style >= 0)
                         .logical_and(to_style >= 0)
                         .logical_and(style < m.styles)
                         .logical_and(to_style < m.styles)
                         .logical_and(content * m.styles < cells);
  const auto from = (content * m.styles + style).clamp(0, cells - 1);
  const auto to = (content * m.styles + to_style).clamp(0, cells - 1);
  const auto valid = known.logical_and(m.count.index_select(0, from) > 0)
                         .logical_and(m.count.index_select(0, to) > 0);
  const auto n = valid.sum();
  if (n.item<std::int64_t>() == 0) return z.sum() * 0;
  const auto [zm, zs] = WindowMoments(z);
  const auto [xm, xs] = WindowMoments(x);
  const auto want_m = m.mean.index_select(0, to) - m.mean.index_select(0, from);
  const auto want_s = m.spread.index_select(0, to) - m.spread.index_select(0, from);
  // The mean over the whole window, or stretch by stretch along it (m.parts).
  auto mean_miss = (zm - xm - want_m).pow(2);
  if (m.parts.defined() && m.parts.size(1) > 1) {
    const auto parts = m.parts.size(1);
    auto want_p = m.parts.index_select(0, to) - m.parts.index_select(0, from);
    if (m.course.defined() && phases.defined() && m.course.size(1) > 0) {
      // Each frame's target from the two cells' course at its phase, then by stretch.
      const auto k = m.course.size(1), d = m.course.size(2);
      const auto flat = m.course.reshape({-1, d});
      const auto ph = phases.clamp(0, k - 1);
      auto at = [&](const torch::Tensor& cell) {
        return flat.index_select(0, (cell.unsqueeze(1) * k + ph).reshape({-1}))
            .view({z.size(0), z.size(1), d});
      };
      want_p = PartMeans(at(to) - at(from), parts);
    }
    mean_miss = (PartMeans(z, parts) - PartMeans(x, parts) - want_p).pow(2).mean(1);
  }
  const auto per_row = (mean_miss + (zs - xs - want_s).pow(2)).mean(1);
  return (per_row * valid.to(per_row.dtype())).sum() / n.to(per_row.dtype());
}

NetPtr MakeAdainNet(const ModelOptions& options, const DataShape& shape) {
  return std::make_shared<AdainNet>(options, shape);
}

}  // namespace style::nn
