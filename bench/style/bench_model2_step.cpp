// One Model2 training step in C++, sized like ../shared/peers/model2_torch.py (LSTM 100-100
// encoder, 50-dim content code, 5-dim style code, decoder fed the codes at every step (first
// layer), MLP discriminators, Adam), on random windows. Two implementations:
//   fused   libstyle's model and loss (nn::ComputeLosses): the LSTM layers and dense layers
//           run the fused Eigen kernels; the decoder's constant input is projected once.
//   torch   the peer's graph with torch::nn::LSTM / Linear (the BLAS Debian's torch links).
// Also times a large SGEMM through torch (BLAS) and through Eigen, for GFLOP/s.
//
//   bench_model2_step [--impl fused|torch] [--threads N] [--steps N] [--batch B] [--T T]
// Prints one line per measurement: "name key=value ...".
#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "kernels.h"
#include "nn.h"
#include "style/trainer.h"

namespace {

struct Args {
  std::string impl = "fused";
  int threads = 1, steps = 6, batch = 200, T = 60, D = 70, hidden = 100, code = 50, style = 5,
      styles = 7;
  bool gemm = false;
};

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The peer's Model2 with torch's own modules.
struct PeerImpl : torch::nn::Module {
  explicit PeerImpl(const Args& a)
      : enc(torch::nn::LSTMOptions(a.D, a.hidden).num_layers(2).batch_first(true)),
        to_c(a.hidden, a.code),
        to_s(a.hidden, a.style),
        dec(torch::nn::LSTMOptions(a.code + a.style, a.hidden).num_layers(2).batch_first(true)),
        out(a.hidden, a.D),
        d_prior(torch::nn::Linear(a.code, 100), torch::nn::ReLU(), torch::nn::Linear(100, 40),
                torch::nn::ReLU(), torch::nn::Linear(40, 1)),
        d_style(torch::nn::Linear(a.code, 100), torch::nn::ReLU(),
                torch::nn::Linear(100, a.styles)),
        c_style(torch::nn::Linear(a.style, 100), torch::nn::ReLU(),
                torch::nn::Linear(100, a.styles)) {
    register_module("enc", enc);
    register_module("to_c", to_c);
    register_module("to_s", to_s);
    register_module("dec", dec);
    register_module("out", out);
    register_module("d_prior", d_prior);
    register_module("d_style", d_style);
    register_module("c_style", c_style);
  }
  torch::nn::LSTM enc;
  torch::nn::Linear to_c, to_s;
  torch::nn::LSTM dec;
  torch::nn::Linear out;
  torch::nn::Sequential d_prior, d_style, c_style;
};
TORCH_MODULE(Peer);

torch::Tensor PeerLoss(Peer& m, const torch::Tensor& x, const torch::Tensor& lab) {
  namespace F = torch::nn::functional;
  const auto h = std::get<0>(m->enc->forward(x));
  const auto last = h.select(1, h.size(1) - 1);
  const auto c = m->to_c->forward(last), st = m->to_s->forward(last);
  const auto z = torch::cat({c, st}, 1).unsqueeze(1).expand({-1, x.size(1), -1});
  const auto r = m->out->forward(std::get<0>(m->dec->forward(z)));
  const auto T = x.size(1);
  const auto rec = (r - x).pow(2).mean();
  const auto vel =
      ((r.slice(1, 1, T) - r.slice(1, 0, T - 1)) - (x.slice(1, 1, T) - x.slice(1, 0, T - 1)))
          .pow(2)
          .mean();
  const auto ones = torch::ones({x.size(0), 1}), zeros = torch::zeros({x.size(0), 1});
  const auto prior =
      F::binary_cross_entropy_with_logits(m->d_prior->forward(c), ones) +
      F::binary_cross_entropy_with_logits(m->d_prior->forward(torch::randn_like(c)), zeros);
  const auto adv = F::cross_entropy(m->d_style->forward(style::nn::GradReverse(c, 1.0)), lab);
  const auto sty = F::cross_entropy(m->c_style->forward(st), lab);
  return rec + 100 * vel + 0.001 * prior + 0.0005 * adv + sty;
}

// Nominal FLOPs of one step (the peer's formulation): forward matmuls, backward twice that.
double StepFlops(const Args& a) {
  const double bt = static_cast<double>(a.batch) * a.T, g = 4.0 * a.hidden;
  auto layer = [&](double in) { return 2 * bt * g * (in + a.hidden); };
  const double fwd = layer(a.D) + layer(a.hidden) + layer(a.code + a.style) + layer(a.hidden) +
                     2 * bt * a.hidden * a.D;
  return 3 * fwd;
}

void Gemm(int threads) {
  const int n = 1024;
  const auto a = torch::randn({n, n}), b = torch::randn({n, n});
  torch::mm(a, b);
  double best = 1e9;
  for (int r = 0; r < 3; ++r) {
    const double t0 = Now();
    torch::mm(a, b);
    best = std::min(best, Now() - t0);
  }
  std::printf("sgemm impl=torch-blas threads=%d n=%d gflops=%.1f\n", threads, n,
              2.0 * n * n * n / best / 1e9);
  auto c = torch::empty({n, n});
  const auto bt = b.t().contiguous();
  best = 1e9;
  for (int r = 0; r < 4; ++r) {
    const double t0 = Now();
    style::kernels::LinearForward(n, n, n, a.data_ptr<float>(), bt.data_ptr<float>(), nullptr,
                                  c.data_ptr<float>());
    if (r) best = std::min(best, Now() - t0);
  }
  std::printf("sgemm impl=eigen threads=1 n=%d gflops=%.1f\n", n, 2.0 * n * n * n / best / 1e9);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (k == "--impl")
      a.impl = next();
    else if (k == "--threads")
      a.threads = std::stoi(next());
    else if (k == "--steps")
      a.steps = std::stoi(next());
    else if (k == "--batch")
      a.batch = std::stoi(next());
    else if (k == "--T")
      a.T = std::stoi(next());
    else if (k == "--gemm")
      a.gemm = true;
    else {
      std::fprintf(stderr,
                   "usage: bench_model2_step [--impl fused|torch] [--threads N] [--steps N] "
                   "[--batch B] [--T T] [--gemm]\n");
      return 2;
    }
  }
  style::SetThreads(a.threads);
  torch::manual_seed(0);
  if (a.gemm) {
    Gemm(a.threads);
    return 0;
  }
  const auto x = torch::randn({a.batch, a.T, a.D});
  const auto lab = torch::randint(0, a.styles, {a.batch}, torch::kLong);
  std::vector<double> times;
  if (a.impl == "torch") {
    Peer m(a);
    torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-3));
    for (int s = 0; s < a.steps; ++s) {
      const double t0 = Now();
      opt.zero_grad();
      PeerLoss(m, x, lab).backward();
      opt.step();
      times.push_back(Now() - t0);
    }
  } else {
    style::ModelOptions o;
    o.kind = style::ModelKind::kModel2;
    o.condition_every_layer = false;  // as the peer: codes into the first decoder layer
    style::DataShape shape;
    shape.dims = a.D;
    shape.window = a.T;
    shape.styles = a.styles;
    style::nn::SequenceModel m(o, shape);
    torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-3));
    auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
    const auto content = torch::full({a.batch}, -1, torch::kLong);
    for (int s = 0; s < a.steps; ++s) {
      const double t0 = Now();
      opt.zero_grad();
      style::nn::ComputeLosses(m, x, lab, content, &gen, true).total.backward();
      opt.step();
      times.push_back(Now() - t0);
    }
  }
  std::vector<double> rest(times.begin() + (times.size() > 1 ? 1 : 0), times.end());
  std::sort(rest.begin(), rest.end());
  const double best = rest.front(), median = rest[rest.size() / 2];
  std::printf(
      "model2 impl=%s threads=%d batch=%d T=%d best_s=%.4f median_s=%.4f nominal_gflops=%.1f\n",
      a.impl.c_str(), a.threads, a.batch, a.T, best, median, StepFlops(a) / best / 1e9);
  return 0;
}
