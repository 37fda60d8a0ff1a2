// libstyle's modules: the fused LSTM and dense kernels against torch's own, gradient reversal,
// the shapes of every model, that each model can overfit a few windows, that the
// discriminators move the way they should, and that a checkpoint round trip is exact.
#include <gtest/gtest.h>

#include <torch/torch.h>
#include <map>

#include <filesystem>

#include "checkpoint.h"
#include "mocap/error.h"
#include "mocap/io.h"
#include "nn.h"
#include "support/test_support.h"

namespace {

using style::CellType;
using style::ModelKind;
using style::ModelOptions;

double MaxDiff(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>();
}

TEST(FusedLstm, MatchesTorchLstmForwardAndGradients) {
  torch::manual_seed(3);
  const int B = 5, T = 7, I = 4, S = 3, H = 6;
  torch::nn::LSTM ref(torch::nn::LSTMOptions(I + S, H).batch_first(true));
  // Same weights: torch's input weight is [w_x | w_s]; its two biases sum to ours.
  const auto w_ih = ref->named_parameters()["weight_ih_l0"];
  const auto w_hh = ref->named_parameters()["weight_hh_l0"];
  const auto b =
      (ref->named_parameters()["bias_ih_l0"] + ref->named_parameters()["bias_hh_l0"]).detach();
  auto w_x = w_ih.slice(1, 0, I).detach().clone().requires_grad_(true);
  auto w_s = w_ih.slice(1, I, I + S).detach().clone().requires_grad_(true);
  auto w_h = w_hh.detach().clone().requires_grad_(true);
  auto bias = b.clone().requires_grad_(true);
  auto x = torch::randn({B, T, I}).requires_grad_(true);
  auto z = torch::randn({B, S}).requires_grad_(true);
  const auto up = torch::randn({B, T, H});  // an arbitrary upstream gradient

  const auto h = style::nn::FusedLstm(x, z, w_x, w_s, w_h, bias);
  (h * up).sum().backward();

  auto x2 = x.detach().clone().requires_grad_(true);
  auto z2 = z.detach().clone().requires_grad_(true);
  const auto in = torch::cat({x2, z2.unsqueeze(1).expand({B, T, S})}, 2);
  const auto h2 = std::get<0>(ref->forward(in));
  (h2 * up).sum().backward();

  EXPECT_LT(MaxDiff(h, h2), 1e-5);
  EXPECT_LT(MaxDiff(x.grad(), x2.grad()), 1e-5);
  EXPECT_LT(MaxDiff(z.grad(), z2.grad()), 1e-5);
  EXPECT_LT(MaxDiff(w_x.grad(), w_ih.grad().slice(1, 0, I)), 1e-5);
  EXPECT_LT(MaxDiff(w_s.grad(), w_ih.grad().slice(1, I, I + S)), 1e-5);
  EXPECT_LT(MaxDiff(w_h.grad(), w_hh.grad()), 1e-5);
  EXPECT_LT(MaxDiff(bias.grad(), ref->named_parameters()["bias_ih_l0"].grad()), 1e-5);
}

TEST(FusedLstm, FixedInputOnlyMatchesExpandedSequence) {
  torch::manual_seed(4);
  const int B = 3, T = 5, S = 4, H = 3;
  auto z = torch::randn({B, S}).requires_grad_(true);
  auto w_s = torch::randn({4 * H, S}).requires_grad_(true);
  auto w_h = torch::randn({4 * H, H}).requires_grad_(true);
  auto bias = torch::randn({4 * H}).requires_grad_(true);
  const auto none = torch::zeros({B, T, 0});
  const auto h = style::nn::FusedLstm(none, z, torch::zeros({4 * H, 0}), w_s, w_h, bias);
  // The same layer with z as a per-step input.
  const auto h2 = style::nn::FusedLstm(z.unsqueeze(1).expand({B, T, S}), torch::zeros({B, 0}), w_s,
                                       torch::zeros({4 * H, 0}), w_h, bias);
  EXPECT_LT(MaxDiff(h, h2), 1e-6);
  ASSERT_EQ(h.sizes(), (std::vector<std::int64_t>{B, T, H}));
}

TEST(FusedLinear, MatchesTorchLinear) {
  torch::manual_seed(5);
  auto x = torch::randn({4, 3, 5}).requires_grad_(true);
  auto w = torch::randn({2, 5}).requires_grad_(true);
  auto b = torch::randn({2}).requires_grad_(true);
  const auto up = torch::randn({4, 3, 2});
  (style::nn::FusedLinear(x, w, b) * up).sum().backward();
  auto x2 = x.detach().clone().requires_grad_(true);
  auto w2 = w.detach().clone().requires_grad_(true);
  auto b2 = b.detach().clone().requires_grad_(true);
  (torch::nn::functional::linear(x2, w2, b2) * up).sum().backward();
  EXPECT_LT(MaxDiff(x.grad(), x2.grad()), 1e-5);
  EXPECT_LT(MaxDiff(w.grad(), w2.grad()), 1e-5);
  EXPECT_LT(MaxDiff(b.grad(), b2.grad()), 1e-5);
}

TEST(GradReverse, FlipsAndScalesTheGradientOnly) {
  auto x = torch::tensor({1.0f, -2.0f, 3.0f}).requires_grad_(true);
  const auto y = style::nn::GradReverse(x, 0.25);
  EXPECT_TRUE(torch::equal(y, x.detach()));  // forward: identity
  // d/dx of sum(w * y) is -0.25 * w; a parallel plain path (3x) is untouched.
  const auto w = torch::tensor({1.0f, 2.0f, -4.0f});
  ((w * y).sum() + (3 * x).sum()).backward();
  EXPECT_TRUE(torch::allclose(x.grad(), torch::tensor({3 - 0.25f, 3 - 0.5f, 3 + 1.0f})));
}

ModelOptions Tiny(ModelKind kind) {
  ModelOptions o;
  o.kind = kind;
  o.hidden = 24;
  o.code = 6;
  o.style_code = 2;
  o.prior_hidden = {16, 8};
  o.style_hidden = {16};
  return o;
}

style::DataShape Shape() {
  style::DataShape s;
  s.dims = 5;
  s.window = 8;
  s.styles = 3;
  s.contents = 2;
  return s;
}

TEST(SequenceModel, ShapesOfEveryKindAndCell) {
  for (auto cell : {CellType::kLstm, CellType::kGru})
    for (auto kind : {ModelKind::kSvae, ModelKind::kSaae, ModelKind::kModel1, ModelKind::kModel2,
                      ModelKind::kClassifier}) {
      auto o = Tiny(kind);
      o.cell = cell;
      style::nn::SequenceModel m(o, Shape());
      const auto x = torch::randn({4, 8, 5});
      auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
      const auto c = m->Encode(x, true, &gen);
      SCOPED_TRACE(style::ToString(kind) + " " + style::ToString(cell));
      if (kind == ModelKind::kClassifier) {
        EXPECT_EQ(c.logits.sizes(), (std::vector<std::int64_t>{4, 3}));
        continue;
      }
      EXPECT_EQ(c.code.sizes(), (std::vector<std::int64_t>{4, 6}));
      torch::Tensor cond;
      if (kind == ModelKind::kModel1) cond = m->OneHot(torch::tensor({0, 1, 2, -1}));
      if (kind == ModelKind::kModel2) {
        EXPECT_EQ(c.style.sizes(), (std::vector<std::int64_t>{4, 2}));
        cond = c.style;
      }
      EXPECT_EQ(m->Decode(c.code, cond, 8).sizes(), (std::vector<std::int64_t>{4, 8, 5}));
      if (m->d_prior) {
        EXPECT_EQ(m->d_prior->forward(c.code).sizes(), (std::vector<std::int64_t>{4, 1}));
      }
      if (m->d_style) {
        EXPECT_EQ(m->d_style->forward(c.code).sizes(), (std::vector<std::int64_t>{4, 3}));
      }
      if (m->c_style) {
        EXPECT_EQ(m->c_style->forward(c.style).sizes(), (std::vector<std::int64_t>{4, 3}));
      }
    }
}

// Eight windows: smooth curves whose frequency depends on the style.
void Batch(torch::Tensor* x, torch::Tensor* style, torch::Tensor* content) {
  const int n = 8, T = 8, D = 5;
  *x = torch::zeros({n, T, D});
  std::vector<std::int64_t> s, c;
  for (int i = 0; i < n; ++i) {
    s.push_back(i % 3);
    c.push_back(i % 2);
    for (int t = 0; t < T; ++t)
      for (int j = 0; j < D; ++j)
        (*x)[i][t][j] = std::sin(0.3 * (1 + i % 3) * t + j + 0.7 * (i % 2));
  }
  *style = torch::tensor(s);
  *content = torch::tensor(c);
}

TEST(SequenceModel, EachKindOverfitsAFewWindows) {
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  for (auto kind : {ModelKind::kSvae, ModelKind::kSaae, ModelKind::kModel1, ModelKind::kModel2,
                    ModelKind::kClassifier}) {
    SCOPED_TRACE(style::ToString(kind));
    torch::manual_seed(11);
    auto o = Tiny(kind);
    o.w_velocity = 1;
    style::nn::SequenceModel m(o, Shape());
    torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-2));
    auto gen = at::make_generator<at::CPUGeneratorImpl>(2);
    double first = 0, last = 0;
    for (int step = 0; step < 300; ++step) {
      auto l = style::nn::ComputeLosses(m, x, s, c, &gen, true);
      opt.zero_grad();
      l.total.backward();
      opt.step();
      const double v = l.terms[0].second.item<double>();  // rec, or the classifier's ce
      if (step == 0) first = v;
      last = v;
    }
    EXPECT_LT(last, first / 10) << "first " << first << " last " << last;
  }
}

TEST(SequenceModel, CycleTermIsOffByDefaultAndFallsWhenTrained) {
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(4);
  auto has_cycle = [](const style::nn::Losses& l) {
    for (const auto& t : l.terms)
      if (t.first == "cycle") return true;
    return false;
  };
  torch::manual_seed(5);
  auto o = Tiny(ModelKind::kModel2);
  style::nn::SequenceModel plain(o, Shape());
  EXPECT_FALSE(has_cycle(style::nn::ComputeLosses(plain, x, s, c, &gen, true)));
  o.w_cycle = 1;
  o.w_velocity = 1;
  style::nn::SequenceModel m(o, Shape());
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-2));
  double first = 0, last = 0;
  for (int step = 0; step < 150; ++step) {
    auto l = style::nn::ComputeLosses(m, x, s, c, &gen, true);
    ASSERT_TRUE(has_cycle(l));
    opt.zero_grad();
    l.total.backward();
    opt.step();
    double v = 0;
    for (const auto& t : l.terms)
      if (t.first == "cycle") v = t.second.item<double>();
    if (step == 0) first = v;
    last = v;
  }
  EXPECT_LT(last, first / 3) << "first " << first << " last " << last;
}

TEST(SequenceModel, ContentClassifierTermsLearnTheActivity) {
  // --w-content-cls: C_c reads the activity from the content code of the windows and of their
  // transfers encoded again. Both cross-entropies start near ln 2 (two activities) and must
  // fall far below it; the model's other terms are unchanged in name and order.
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(6);
  torch::manual_seed(8);
  auto o = Tiny(ModelKind::kModel2);
  o.w_cycle = 1;
  o.w_content_cls = 1;
  o.w_velocity = 1;
  style::nn::SequenceModel m(o, Shape());
  ASSERT_TRUE(m->c_content);
  const auto names = style::nn::LossNames(o);
  EXPECT_EQ(names, (std::vector<std::string>{"rec", "vel", "d_prior", "d_style", "c_style",
                                             "c_content", "cycle", "cycle_content"}));
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(1e-2));
  std::map<std::string, double> first, last;
  for (int step = 0; step < 200; ++step) {
    auto l = style::nn::ComputeLosses(m, x, s, c, &gen, true);
    ASSERT_EQ(l.terms.size(), names.size());
    opt.zero_grad();
    l.total.backward();
    opt.step();
    for (const auto& t : l.terms) {
      if (step == 0) first[t.first] = t.second.item<double>();
      last[t.first] = t.second.item<double>();
    }
  }
  for (const char* term : {"c_content", "cycle_content"}) {
    EXPECT_NEAR(first[term], std::log(2.0), 0.3) << term;
    EXPECT_LT(last[term], 0.1 * std::log(2.0)) << term << " first " << first[term];
  }
}

TEST(SequenceModel, ResidualCycleTransfersResiduallyAndLearns) {
  // Same weights, batch and draws: the flag changes the cycle term only. Trained, it falls.
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  auto o = Tiny(ModelKind::kModel2);
  o.w_cycle = 1;
  o.w_velocity = 1;
  auto r = o;
  r.cycle_residual = true;
  torch::manual_seed(3);
  style::nn::SequenceModel plain(o, Shape());
  torch::manual_seed(3);
  style::nn::SequenceModel res(r, Shape());
  auto g1 = at::make_generator<at::CPUGeneratorImpl>(9),
       g2 = at::make_generator<at::CPUGeneratorImpl>(9);
  const auto a = style::nn::ComputeLosses(plain, x, s, c, &g1, true);
  const auto b = style::nn::ComputeLosses(res, x, s, c, &g2, true);
  ASSERT_EQ(a.terms.size(), b.terms.size());
  for (std::size_t i = 0; i < a.terms.size(); ++i) {
    const double va = a.terms[i].second.item<double>(), vb = b.terms[i].second.item<double>();
    if (a.terms[i].first == "cycle")
      EXPECT_GT(std::abs(va - vb), 1e-6) << "the residual cycle is another term";
    else
      EXPECT_DOUBLE_EQ(va, vb) << a.terms[i].first;
  }
  torch::optim::Adam opt(res->parameters(), torch::optim::AdamOptions(1e-2));
  double first = 0, last = 0;
  for (int step = 0; step < 150; ++step) {
    auto l = style::nn::ComputeLosses(res, x, s, c, &g2, true);
    opt.zero_grad();
    l.total.backward();
    opt.step();
    for (const auto& t : l.terms)
      if (t.first == "cycle") (step == 0 ? first : last) = t.second.item<double>();
  }
  EXPECT_LT(last, first / 3) << "first " << first << " last " << last;
  r.w_cycle = 0;
  EXPECT_THROW(r.Validate(), mocap::UsageError);
}

TEST(Discriminators, LearnWhileTheEncoderGetsTheReversedGradient) {
  // One SGD step on D_a alone lowers its loss on the same batch; one on the encoder alone
  // raises it (the encoder moves its codes towards what D_a calls "prior").
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  for (auto kind : {ModelKind::kSaae, ModelKind::kModel2}) {
    SCOPED_TRACE(style::ToString(kind));
    torch::manual_seed(12);
    auto o = Tiny(kind);
    o.w_prior = 1;
    o.w_style_adv = 1;
    style::nn::SequenceModel m(o, Shape());
    auto term = [&](const std::string& name) {
      auto gen = at::make_generator<at::CPUGeneratorImpl>(5);
      auto l = style::nn::ComputeLosses(m, x, s, c, &gen, true);
      for (auto& t : l.terms)
        if (t.first == name) return std::make_pair(l, t.second);
      ADD_FAILURE() << "no term " << name;
      return std::make_pair(l, torch::Tensor());
    };
    std::vector<std::pair<std::string, torch::nn::Module*>> discs = {
        {"d_prior", m->d_prior.ptr().get()}};
    if (kind == ModelKind::kModel2) discs.push_back({"d_style", m->d_style.ptr().get()});
    for (auto& [name, disc] : discs) {
      SCOPED_TRACE(name);
      for (bool move_disc : {true, false}) {
        auto [l, v] = term(name);
        const double before = v.item<double>();
        m->zero_grad();
        v.backward();
        std::vector<torch::Tensor> params =
            move_disc ? disc->parameters() : m->encoder->parameters();
        for (auto& p : m->to_code->parameters())
          if (!move_disc) params.push_back(p);
        std::vector<torch::Tensor> saved;
        {
          torch::NoGradGuard g;
          for (auto& p : params) {
            saved.push_back(p.clone());
            p -= 0.05 * p.grad();
          }
        }
        const double after = term(name).second.item<double>();
        if (move_disc) {
          EXPECT_LT(after, before);
        } else {
          EXPECT_GT(after, before);
        }
        torch::NoGradGuard g;
        for (std::size_t i = 0; i < params.size(); ++i) params[i].copy_(saved[i]);
      }
    }
  }
}

TEST(Checkpoint, SaveLoadGivesIdenticalOutputs) {
  torch::manual_seed(13);
  auto o = Tiny(ModelKind::kModel2);
  style::RunMeta meta;
  meta.model = o;
  meta.shape = Shape();
  meta.layout = mocap::Layout::Custom;
  meta.style_names = {"a", "b", "c"};
  meta.content_names = {"x", "y"};
  meta.normalizer.a.assign(5, 0.0f);
  meta.normalizer.b.assign(5, 1.0f);
  style::nn::SequenceModel m(o, meta.shape);
  auto opt = style::MakeOptimizer(*m, 1e-3);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(3);
  const auto dir = mocap_test::TempDir("style_ckpt");
  const auto path = dir + "/c.pt";
  style::SaveCheckpoint(path, meta, *m, opt.get(), &gen, {});
  auto ck = style::LoadCheckpoint(path, true);
  const auto x = torch::randn({3, 8, 5});
  m->eval();
  ck.model->eval();
  torch::NoGradGuard g;
  const auto a = m->Encode(x, false, nullptr), b = ck.model->Encode(x, false, nullptr);
  EXPECT_TRUE(torch::equal(a.code, b.code));
  EXPECT_TRUE(torch::equal(m->Decode(a.code, a.style, 8), ck.model->Decode(b.code, b.style, 8)));
  EXPECT_TRUE(torch::equal(ck.rng_state, gen.get_state()));
}

TEST(Checkpoint, ForeignOrCorruptFilesGiveClearErrors) {
  const auto dir = mocap_test::TempDir("style_ckpt_bad");
  // A torch archive without our metadata.
  torch::serialize::OutputArchive a;
  a.write("weights", torch::ones({2}));
  a.save_to(dir + "/foreign.pt");
  try {
    style::LoadCheckpoint(dir + "/foreign.pt", false);
    FAIL();
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a mocap-style checkpoint"), std::string::npos)
        << e.what();
  }
  mocap::WriteFileAtomic(dir + "/junk.pt", "this is not a checkpoint");
  try {
    style::LoadCheckpoint(dir + "/junk.pt", false);
    FAIL();
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not a readable checkpoint"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(style::LoadCheckpoint(dir + "/missing.pt", false), mocap::IoError);
}

}  // namespace
