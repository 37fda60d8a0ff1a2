// Choosing a run's transfer mode and strength on the validation split (select.h).
#include "select.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "nn.h"

namespace style {
namespace {

namespace F = torch::nn::functional;

// A judge: two convolutions, the mean over time, a linear layer to the classes.
struct JudgeImpl : torch::nn::Module {
  JudgeImpl(int dims, int classes) {
    c0 = register_module("c0", torch::nn::Conv1d(torch::nn::Conv1dOptions(dims, 64, 5).padding(2)));
    c1 = register_module(
        "c1", torch::nn::Conv1d(torch::nn::Conv1dOptions(64, 64, 4).stride(2).padding(1)));
    out = register_module("out", torch::nn::Linear(64, classes));
  }
  torch::Tensor forward(const torch::Tensor& x) {
    auto h = torch::relu(c0->forward(x.transpose(1, 2)));
    h = torch::relu(c1->forward(h));
    return out->forward(h.mean(2));
  }
  torch::nn::Conv1d c0{nullptr}, c1{nullptr};
  torch::nn::Linear out{nullptr};
};
TORCH_MODULE(Judge);

torch::Tensor Labels(const std::vector<std::int32_t>& v) {
  return torch::tensor(std::vector<std::int64_t>(v.begin(), v.end()), torch::kLong);
}

double Accuracy(const torch::Tensor& logits, const torch::Tensor& labels) {
  const auto known = labels.ge(0);
  const auto n = known.sum().item<double>();
  if (n == 0) return 0;
  return logits.argmax(1).eq(labels).logical_and(known).sum().item<double>() / n;
}

}  // namespace

TransferRecipe SelectTransfer(nn::Net& net, const WindowSource& train, const WindowSource& val,
                              const Normalizer& norm, std::uint64_t seed, double seconds) {
  TransferRecipe r;
  const auto& traits = net.traits();
  if (!traits.transfers() || val.count() < 4 || train.count() < 4) return r;
  const auto start = std::chrono::steady_clock::now();
  const int T = train.window(), D = train.dims();
  const int styles = net.shape.styles, contents = net.shape.contents;
  if (styles < 2 || contents < 1) return r;

  // The judges, on real training windows only.
  torch::manual_seed(seed);
  Judge js(D, styles), jc(D, std::max(1, contents));
  torch::optim::Adam opt(
      [&] {
        auto p = js->parameters();
        for (const auto& q : jc->parameters()) p.push_back(q);
        return p;
      }(),
      torch::optim::AdamOptions(1e-3));
  const auto ts = Labels(train.style()), tc = Labels(train.content());
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  const std::int64_t batch = std::min<std::int64_t>(200, train.count());
  for (int step = 0; step < 600; ++step) {
    const double used =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (step >= 20 && used > seconds * 0.7) break;
    const auto idx = torch::randint(train.count(), {batch}, gen, torch::kLong);
    std::vector<std::int64_t> rows(idx.data_ptr<std::int64_t>(),
                                   idx.data_ptr<std::int64_t>() + batch);
    auto x = torch::empty({batch, T, D});
    train.Gather(rows.data(), batch, norm, x.data_ptr<float>());
    const auto loss = nn::LabelledCrossEntropy(js->forward(x), ts.index_select(0, idx)) +
                      nn::LabelledCrossEntropy(jc->forward(x), tc.index_select(0, idx));
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  js->eval();
  jc->eval();

  // Validation pairs: up to 1,000 labelled windows, evenly spaced, each with a partner of
  // another style.
  torch::NoGradGuard guard;
  std::vector<std::int64_t> pick;
  const auto& vs = val.style();
  const auto& vc = val.content();
  for (std::int64_t i = 0; i < val.count(); ++i)
    if (vs[i] >= 0 && vc[i] >= 0) pick.push_back(i);
  if (pick.size() > 1000) {
    std::vector<std::int64_t> even;
    for (int k = 0; k < 1000; ++k)
      even.push_back(pick[static_cast<std::size_t>(k) * pick.size() / 1000]);
    pick = even;
  }
  const auto n = static_cast<std::int64_t>(pick.size());
  std::vector<std::int64_t> partner(n, -1);
  for (std::int64_t i = 0; i < n; ++i)
    for (int tries = 0; tries < 64 && partner[i] < 0; ++tries) {
      const auto j = torch::randint(n, {1}, gen, torch::kLong).item<std::int64_t>();
      if (vs[pick[j]] != vs[pick[i]]) partner[i] = j;
    }
  std::vector<std::int64_t> kept;
  for (std::int64_t i = 0; i < n; ++i)
    if (partner[i] >= 0) kept.push_back(i);
  if (kept.size() < 4) return r;

  auto x = torch::empty({n, T, D});
  val.Gather(pick.data(), n, norm, x.data_ptr<float>());
  std::vector<std::int64_t> own_style(n), own_content(n);
  for (std::int64_t i = 0; i < n; ++i) {
    own_style[i] = vs[pick[i]];
    own_content[i] = vc[pick[i]];
  }
  const auto sl = torch::tensor(own_style), cl = torch::tensor(own_content);
  const auto keep = torch::tensor(kept);
  const auto perm = torch::tensor(partner).index_select(0, keep);
  // Decode in batches of 250.
  std::vector<torch::Tensor> xs, trans, own;
  net.eval();
  for (std::int64_t b = 0; b < static_cast<std::int64_t>(kept.size()); b += 250) {
    const auto rows = keep.slice(0, b, std::min<std::int64_t>(keep.size(0), b + 250));
    const auto prow = perm.slice(0, b, std::min<std::int64_t>(perm.size(0), b + 250));
    const auto xb = x.index_select(0, rows);
    const auto c = net.Encode(xb, false, nullptr);
    torch::Tensor cond, self;
    if (traits.style_code) {
      cond = net.Encode(x.index_select(0, prow), false, nullptr).style;
      self = net.OwnCondition(c, xb.size(0));
    } else {
      cond = net.LabelCondition(sl.index_select(0, prow));
      self = net.LabelCondition(sl.index_select(0, rows));
    }
    xs.push_back(xb);
    trans.push_back(net.Decode(c.code, cond, T));
    own.push_back(net.Decode(c.code, self, T));
  }
  const auto X = torch::cat(xs), Y = torch::cat(trans), O = torch::cat(own);
  const auto target = sl.index_select(0, perm);
  const auto source_content = cl.index_select(0, keep);
  r.judge_style_true = Accuracy(js->forward(X), sl.index_select(0, keep));
  r.judge_content_true = Accuracy(jc->forward(X), source_content);
  r.pairs = static_cast<std::int64_t>(kept.size());
  if (r.judge_style_true <= 0 || r.judge_content_true <= 0) return r;
  double best = -1;
  for (const char* mode : {"decode", "residual"})
    for (double a : {0.5, 0.75, 1.0, 1.25, 1.5}) {
      const auto base = std::string(mode) == "residual" ? X : O;
      const auto y = base + a * (Y - O);
      const double st = Accuracy(js->forward(y), target);
      const double ct = Accuracy(jc->forward(y), source_content);
      const double score = std::min(st / r.judge_style_true, ct / r.judge_content_true);
      const bool better = score > best + 1e-9 || (std::abs(score - best) <= 1e-9 &&
                                                  std::abs(a - 1.0) < std::abs(r.strength - 1.0));
      if (better) {
        best = score;
        r.mode = mode;
        r.strength = a;
        r.style_hit = st;
        r.content_kept = ct;
      }
    }
  r.chosen = true;
  return r;
}

}  // namespace style
