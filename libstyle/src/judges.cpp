// The transfer's judges (judges.h).
#include "judges.h"

#include <algorithm>
#include <chrono>

#include "nn.h"
#include "style/model.h"

namespace style {

JudgeImpl::JudgeImpl(int dims, int classes) {
  c0 = register_module("c0", torch::nn::Conv1d(torch::nn::Conv1dOptions(dims, 64, 5).padding(2)));
  c1 = register_module("c1",
                       torch::nn::Conv1d(torch::nn::Conv1dOptions(64, 64, 4).stride(2).padding(1)));
  out = register_module("out", torch::nn::Linear(64, classes));
}

torch::Tensor JudgeImpl::forward(const torch::Tensor& x) {
  auto h = torch::relu(c0->forward(x.transpose(1, 2)));
  h = torch::relu(c1->forward(h));
  return out->forward(h.mean(2));
}

Judges TrainJudges(const WindowSource& train, const Normalizer& norm, int styles, int contents,
                   std::uint64_t seed, double seconds, at::Generator& gen) {
  const auto start = std::chrono::steady_clock::now();
  const int T = train.window(), D = train.dims();
  torch::manual_seed(seed);
  Judges j{Judge(D, styles), Judge(D, std::max(1, contents))};
  torch::optim::Adam opt(
      [&] {
        auto p = j.style->parameters();
        for (const auto& q : j.content->parameters()) p.push_back(q);
        return p;
      }(),
      torch::optim::AdamOptions(1e-3));
  auto labels = [](const std::vector<std::int32_t>& v) {
    return torch::tensor(std::vector<std::int64_t>(v.begin(), v.end()), torch::kLong);
  };
  const auto ts = labels(train.style()), tc = labels(train.content());
  const std::int64_t batch = std::min<std::int64_t>(200, train.count());
  for (int step = 0; step < 600; ++step) {
    const double used =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (step >= 20 && used > seconds) break;
    const auto idx = torch::randint(train.count(), {batch}, gen, torch::kLong);
    std::vector<std::int64_t> rows(idx.data_ptr<std::int64_t>(),
                                   idx.data_ptr<std::int64_t>() + batch);
    auto x = torch::empty({batch, T, D});
    train.Gather(rows.data(), batch, norm, x.data_ptr<float>());
    const auto loss = nn::LabelledCrossEntropy(j.style->forward(x), ts.index_select(0, idx)) +
                      nn::LabelledCrossEntropy(j.content->forward(x), tc.index_select(0, idx));
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  j.style->eval();
  j.content->eval();
  return j;
}

std::vector<float> JudgeClip(Judge judge, const std::vector<float>& clip, int frames, int T, int D,
                             const Normalizer& norm) {
  torch::NoGradGuard guard;
  int n = 0;
  auto w = CutWindows(clip, frames, D, T, std::max(1, T / 2), &n);
  norm.Normalize(w.data(), static_cast<std::int64_t>(n) * T);
  const auto x = torch::from_blob(w.data(), {n, T, D}, torch::kFloat);
  const auto p = torch::softmax(judge->forward(x), 1).mean(0).contiguous();
  return std::vector<float>(p.data_ptr<float>(), p.data_ptr<float>() + p.numel());
}

}  // namespace style
