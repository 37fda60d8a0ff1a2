// The adain network (libstyle/src/net_adain.cpp): shapes of its temporal code, what its losses
// are called, that training lowers them, that the style code changes the decode, and a
// save/load round trip through the checkpoint format.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>

#include "checkpoint.h"
#include "meta.h"
#include "mocap/error.h"
#include "net.h"
#include "support/test_support.h"

namespace {

using style::ModelKind;

style::ModelOptions Tiny() {
  style::ModelOptions o;
  o.kind = ModelKind::kAdain;
  o.hidden = 16;
  o.code = 4;
  o.style_code = 3;
  o.style_hidden = {8};
  o.w_cycle = 1;
  o.w_content_cls = 1;
  o.w_velocity = 1;
  return o;
}

style::DataShape Shape(int window = 12) {
  style::DataShape s;
  s.dims = 5;
  s.window = window;
  s.styles = 3;
  s.contents = 2;
  return s;
}

void Batch(torch::Tensor* x, torch::Tensor* style, torch::Tensor* content, int T = 12) {
  const int n = 12, D = 5;
  *x = torch::zeros({n, T, D});
  std::vector<std::int64_t> s, c;
  for (int i = 0; i < n; ++i) {
    s.push_back(i % 3);
    c.push_back((i / 3) % 2);
    for (int t = 0; t < T; ++t)
      for (int j = 0; j < D; ++j)
        (*x)[i][t][j] = std::sin(0.3 * (1 + i % 3) * t + j + 1.1 * ((i / 3) % 2));
  }
  *style = torch::tensor(s);
  *content = torch::tensor(c);
}

TEST(Adain, ATemporalCodeEveryFourFramesAndAStyleVector) {
  for (int window : {12, 13, 60}) {
    SCOPED_TRACE(window);
    auto net = style::nn::MakeNet(Tiny(), Shape(window));
    const auto x = torch::randn({2, window, 5});
    const auto c = net->Encode(x, false, nullptr);
    const std::int64_t t2 = ((window - 2) / 2 + 1 - 2) / 2 + 1;  // two stride-2 convolutions
    EXPECT_EQ(net->code_size(), 4 * t2);
    EXPECT_EQ(c.code.sizes(), (std::vector<std::int64_t>{2, 4 * t2}));
    EXPECT_EQ(c.style.sizes(), (std::vector<std::int64_t>{2, 3}));
    EXPECT_EQ(net->Decode(c.code, c.style, window).sizes(),
              (std::vector<std::int64_t>{2, window, 5}));
    // Instance-normalized over time: every channel of the code has mean 0.
    const auto per = c.code.view({2, 4, t2});
    if (t2 > 1) {
      EXPECT_LT(per.mean(2).abs().max().item<double>(), 1e-4);
    }
  }
  auto net = style::nn::MakeNet(Tiny(), Shape());
  EXPECT_FALSE(net->traits().generates);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(1);
  EXPECT_THROW(net->PriorCodes(2, gen), mocap::UsageError);
}

// --content-norm: with the same weights, "none" is the encoder's raw code, "mean" that code less
// its mean over time, and "instance" that code less its mean, divided by its standard deviation
// over time; the choice is stored in the run and a wrong name is refused.
TEST(Adain, ContentNormTakesOutWhatItSaysAndIsStored) {
  const int window = 60;
  const std::int64_t t2 = 15;
  const auto x = torch::randn({2, window, 5});
  std::map<std::string, torch::Tensor> code;
  for (const std::string norm : {"instance", "mean", "none"}) {
    SCOPED_TRACE(norm);
    torch::manual_seed(3);  // the same weights for every choice
    auto o = Tiny();
    o.content_norm = norm;
    auto net = style::nn::MakeNet(o, Shape(window));
    code[norm] = net->Encode(x, false, nullptr).code.view({2, 4, t2});
    style::RunMeta meta;
    meta.model = o;
    meta.shape = Shape(window);
    meta.layout = mocap::Layout::Custom;
    meta.style_names = {"a", "b", "c"};
    meta.content_names = {"x", "y"};
    meta.normalizer.a.assign(5, 0.0f);
    meta.normalizer.b.assign(5, 1.0f);
    const auto back = style::RunMetaFromJson(style::ToJson(meta), "test");
    EXPECT_EQ(back.model.content_norm, norm);
  }
  const auto raw = code["none"];
  const auto centred = raw - raw.mean(2, true);
  EXPECT_GT(raw.mean(2).abs().max().item<double>(), 1e-3) << "the raw code has a mean";
  EXPECT_LT((code["mean"] - centred).abs().max().item<double>(), 1e-5);
  const auto scaled = centred / torch::sqrt(centred.pow(2).mean(2, true) + 1e-5);
  EXPECT_LT((code["instance"] - scaled).abs().max().item<double>(), 1e-4);
  auto o = Tiny();
  o.content_norm = "layer";
  EXPECT_THROW(o.Validate(), mocap::UsageError);
}

TEST(Adain, LossNamesComeFromTheLossesAndTrainingLowersThem) {
  torch::manual_seed(5);
  auto net = style::nn::MakeNet(Tiny(), Shape());
  EXPECT_EQ(style::nn::LossNames(*net),
            (std::vector<std::string>{"rec", "vel", "c_style", "d_style", "c_content", "cycle",
                                      "cycle_content"}));
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(5e-3));
  auto gen = at::make_generator<at::CPUGeneratorImpl>(2);
  double first_rec = 0, last_rec = 0, first_cls = 0, last_cls = 0;
  for (int step = 0; step < 250; ++step) {
    auto l = style::nn::ComputeLosses(net, x, s, c, &gen, true);
    ASSERT_EQ(l.terms.size(), 7u);
    opt.zero_grad();
    l.total.backward();
    opt.step();
    const double rec = l.terms[0].second.item<double>();
    const double cls = l.terms[2].second.item<double>();
    if (step == 0) first_rec = rec, first_cls = cls;
    last_rec = rec;
    last_cls = cls;
  }
  EXPECT_LT(last_rec, first_rec / 4) << first_rec << " -> " << last_rec;
  EXPECT_LT(last_cls, first_cls / 4) << first_cls << " -> " << last_cls;
  // Every parameter that a loss reaches got a gradient.
  for (const auto& p : net->named_parameters()) {
    SCOPED_TRACE(p.key());
    ASSERT_TRUE(p.value().grad().defined());
  }
  // The decode depends on the style code: another window's style gives another output.
  torch::NoGradGuard g;
  net->eval();
  const auto codes = net->Encode(x, false, nullptr);
  const auto own = net->Decode(codes.code, codes.style, 12);
  const auto other = net->Decode(codes.code, codes.style.roll(1, 0), 12);
  EXPECT_GT((own - other).abs().mean().item<double>(), 1e-3);
}

// --w-content-adv: an activity discriminator on the style code, whose reversed gradient
// reaches the style encoder; off (no such term, no such module) by default.
TEST(Adain, ContentAdversaryOnTheStyleCode) {
  torch::manual_seed(7);
  auto o = Tiny();
  o.w_content_adv = 0.5;
  auto net = style::nn::MakeNet(o, Shape());
  EXPECT_EQ(style::nn::LossNames(*net),
            (std::vector<std::string>{"rec", "vel", "c_style", "d_style", "c_content", "d_content",
                                      "cycle", "cycle_content"}));
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(2);
  const auto l = style::nn::ComputeLosses(net, x, s, c, &gen, true);
  const auto term = std::find_if(l.terms.begin(), l.terms.end(),
                                 [](const auto& t) { return t.first == "d_content"; });
  ASSERT_NE(term, l.terms.end());
  // A 2-way guess from a random code: near log 2 at the start.
  EXPECT_NEAR(term->second.item<double>(), std::log(2.0), 0.5);
  term->second.backward();
  bool discriminator = false, style_encoder = false, content_encoder = false;
  for (const auto& p : net->named_parameters()) {
    const bool got = p.value().grad().defined() && p.value().grad().abs().sum().item<double>() > 0;
    if (p.key().rfind("d_content", 0) == 0) discriminator |= got;
    if (p.key().rfind("s_out", 0) == 0) style_encoder |= got;
    if (p.key().rfind("e0", 0) == 0) content_encoder |= got;
  }
  EXPECT_TRUE(discriminator);
  EXPECT_TRUE(style_encoder) << "the reversed gradient reaches the style encoder";
  EXPECT_FALSE(content_encoder) << "and nothing else";
  auto names = style::nn::LossNames(*style::nn::MakeNet(Tiny(), Shape()));
  EXPECT_EQ(std::count(names.begin(), names.end(), "d_content"), 0);
}

// --w-content-judge: a content judge on the motion learns from real windows only; its loss on
// the transferred windows moves the encoders and the decoder, never the judge.
TEST(Adain, ContentJudgeOnTheTransferMovesTheModelNotTheJudge) {
  torch::manual_seed(11);
  auto o = Tiny();
  o.w_content_judge = 1.0;
  auto net = style::nn::MakeNet(o, Shape());
  const auto names = style::nn::LossNames(*net);
  EXPECT_EQ(std::count(names.begin(), names.end(), "j_content"), 1);
  EXPECT_EQ(std::count(names.begin(), names.end(), "judged_transfer"), 1);
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(3);
  const auto l = style::nn::ComputeLosses(net, x, s, c, &gen, true);
  auto grads = [&](const char* term) {
    net->zero_grad();
    const auto t = std::find_if(l.terms.begin(), l.terms.end(),
                                [&](const auto& e) { return e.first == term; });
    EXPECT_NE(t, l.terms.end()) << term;
    t->second.backward({}, /*retain_graph=*/true);
    bool judge = false, decoder = false, content_encoder = false;
    for (const auto& p : net->named_parameters()) {
      const bool got =
          p.value().grad().defined() && p.value().grad().abs().sum().item<double>() > 0;
      if (p.key().rfind("j_content", 0) == 0) judge |= got;
      if (p.key().rfind("d_out", 0) == 0) decoder |= got;
      if (p.key().rfind("e0", 0) == 0) content_encoder |= got;
    }
    return std::array<bool, 3>{judge, decoder, content_encoder};
  };
  // The judge's own loss, on the real windows: the judge alone learns from it.
  EXPECT_EQ(grads("j_content"), (std::array<bool, 3>{true, false, false}));
  // Its reading of the transfer: the model learns from it, the judge does not.
  EXPECT_EQ(grads("judged_transfer"), (std::array<bool, 3>{false, true, true}));
  // Off by default, and refused without the cycle or on another kind.
  const auto plain = style::nn::LossNames(*style::nn::MakeNet(Tiny(), Shape()));
  EXPECT_EQ(std::count(plain.begin(), plain.end(), "judged_transfer"), 0);
  auto no_cycle = o;
  no_cycle.w_cycle = 0;
  EXPECT_THROW(no_cycle.Validate(), mocap::UsageError);
  auto model2 = o;
  model2.kind = style::ModelKind::kModel2;
  EXPECT_THROW(model2.Validate(), mocap::UsageError);
}

TEST(Adain, CheckpointRoundTripGivesIdenticalOutputs) {
  torch::manual_seed(13);
  style::RunMeta meta;
  meta.model = Tiny();
  meta.shape = Shape();
  meta.layout = mocap::Layout::Custom;
  meta.style_names = {"a", "b", "c"};
  meta.content_names = {"x", "y"};
  meta.normalizer.a.assign(5, 0.0f);
  meta.normalizer.b.assign(5, 1.0f);
  meta.transfer.mode = "residual";
  meta.transfer.strength = 0.75;
  meta.transfer.chosen = true;
  auto net = style::nn::MakeNet(meta.model, meta.shape);
  auto opt = style::MakeOptimizer(*net, 1e-3);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(3);
  const auto path = mocap_test::TempDir("adain_ckpt") + "/c.pt";
  style::SaveCheckpoint(path, meta, *net, opt.get(), &gen, {});
  auto ck = style::LoadCheckpoint(path, true);
  EXPECT_EQ(ck.meta.model.kind, ModelKind::kAdain);
  EXPECT_EQ(ck.meta.transfer.mode, "residual");
  EXPECT_DOUBLE_EQ(ck.meta.transfer.strength, 0.75);
  EXPECT_TRUE(ck.meta.transfer.chosen);
  net->eval();
  ck.model->eval();
  torch::NoGradGuard g;
  const auto x = torch::randn({3, 12, 5});
  const auto a = net->Encode(x, false, nullptr), b = ck.model->Encode(x, false, nullptr);
  EXPECT_TRUE(torch::equal(a.code, b.code));
  EXPECT_TRUE(torch::equal(a.style, b.style));
  EXPECT_TRUE(
      torch::equal(net->Decode(a.code, a.style, 12), ck.model->Decode(b.code, b.style, 12)));
}

}  // namespace
