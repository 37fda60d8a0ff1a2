// The adain network (libstyle/src/net_adain.cpp): shapes of its temporal code, what its losses
// are called, that training lowers them, that the style code changes the decode, and a
// save/load round trip through the checkpoint format.
#include <ATen/CPUGeneratorImpl.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "checkpoint.h"
#include "meta.h"
#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "net.h"
#include "support/sinusoid_windows.h"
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

// The run metadata of a tiny run with options o: three styles, two activities, an identity
// normalizer of the shape's width.
style::RunMeta Meta(const style::ModelOptions& o, const style::DataShape& shape,
                    mocap::Layout layout) {
  style::RunMeta meta;
  meta.model = o;
  meta.shape = shape;
  meta.layout = layout;
  meta.style_names = {"a", "b", "c"};
  meta.content_names = {"x", "y"};
  meta.normalizer.a.assign(shape.dims, 0.0f);
  meta.normalizer.b.assign(shape.dims, 1.0f);
  return meta;
}

// A term of adain's cycle: refused without the cycle, and on another kind.
void ExpectAdainsAndNeedsTheCycle(const style::ModelOptions& o) {
  EXPECT_NO_THROW(o.Validate());
  auto no_cycle = o;
  no_cycle.w_cycle = 0;
  EXPECT_THROW(no_cycle.Validate(), mocap::UsageError);
  auto model2 = o;
  model2.kind = style::ModelKind::kModel2;
  EXPECT_THROW(model2.Validate(), mocap::UsageError);
}

// The loss term `name` of `l`; an undefined tensor, and a failure, when there is none.
torch::Tensor Term(const style::nn::Losses& l, const std::string& name) {
  const auto t =
      std::find_if(l.terms.begin(), l.terms.end(), [&](const auto& e) { return e.first == name; });
  EXPECT_NE(t, l.terms.end()) << name;
  return t == l.terms.end() ? torch::Tensor() : t->second;
}

// Whether a parameter whose name starts with `prefix` has a gradient that is not zero.
bool GotGradient(torch::nn::Module& net, const std::string& prefix) {
  bool got = false;
  for (const auto& p : net.named_parameters())
    if (p.key().rfind(prefix, 0) == 0)
      got |= p.value().grad().defined() && p.value().grad().abs().sum().item<double>() > 0;
  return got;
}

// Tiny() with the model option `flag` set: adain takes it, any other model refuses it.
style::ModelOptions TinyWithAdainFlag(bool style::ModelOptions::*flag) {
  auto o = Tiny();
  o.*flag = true;
  EXPECT_NO_THROW(o.Validate());
  auto model2 = o;
  model2.kind = style::ModelKind::kModel2;
  EXPECT_THROW(model2.Validate(), mocap::UsageError);
  return o;
}

// The model option `flag` of net's options (set) survives the run's metadata, set and unset,
// and the checkpoint, whose model then decodes the windows x exactly as net does.
void ExpectFlagSurvivesMetaAndCheckpoint(const style::ModelOptions& o,
                                         bool style::ModelOptions::*flag, style::nn::NetPtr net,
                                         const torch::Tensor& x, const std::string& dir) {
  ASSERT_TRUE(o.*flag);
  auto meta = Meta(o, Shape(), mocap::Layout::Custom);
  EXPECT_TRUE(style::RunMetaFromJson(style::ToJson(meta), "test").model.*flag);
  meta.model.*flag = false;
  EXPECT_FALSE(style::RunMetaFromJson(style::ToJson(meta), "test").model.*flag);
  meta.model.*flag = true;
  auto gen = at::make_generator<at::CPUGeneratorImpl>(4);
  auto opt = style::MakeOptimizer(*net, 1e-3);
  const auto path = mocap_test::TempDir(dir) + "/c.pt";
  style::SaveCheckpoint(path, meta, *net, opt.get(), &gen, {});
  auto ck = style::LoadCheckpoint(path, true);
  EXPECT_TRUE(ck.meta.model.*flag);
  net->eval();
  ck.model->eval();
  torch::NoGradGuard g;
  const auto steps = x.size(1);
  const auto a = net->Encode(x, false, nullptr), b = ck.model->Encode(x, false, nullptr);
  EXPECT_TRUE(
      torch::equal(net->Decode(a.code, a.style, steps), ck.model->Decode(b.code, b.style, steps)));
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
    auto meta = Meta(o, Shape(window), mocap::Layout::Custom);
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
  const auto term = Term(l, "d_content");
  ASSERT_TRUE(term.defined());
  // A 2-way guess from a random code: near log 2 at the start.
  EXPECT_NEAR(term.item<double>(), std::log(2.0), 0.5);
  term.backward();
  EXPECT_TRUE(GotGradient(*net, "d_content"));
  EXPECT_TRUE(GotGradient(*net, "s_out")) << "the reversed gradient reaches the style encoder";
  EXPECT_FALSE(GotGradient(*net, "e0")) << "and nothing else";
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
    Term(l, term).backward({}, /*retain_graph=*/true);
    return std::array<bool, 3>{GotGradient(*net, "j_content"), GotGradient(*net, "d_out"),
                               GotGradient(*net, "e0")};
  };
  // The judge's own loss, on the real windows: the judge alone learns from it.
  EXPECT_EQ(grads("j_content"), (std::array<bool, 3>{true, false, false}));
  // Its reading of the transfer: the model learns from it, the judge does not.
  EXPECT_EQ(grads("judged_transfer"), (std::array<bool, 3>{false, true, true}));
  // Off by default, and refused without the cycle or on another kind.
  const auto plain = style::nn::LossNames(*style::nn::MakeNet(Tiny(), Shape()));
  EXPECT_EQ(std::count(plain.begin(), plain.end(), "judged_transfer"), 0);
  ExpectAdainsAndNeedsTheCycle(o);
}

// --w-realism: a discriminator of real windows against transfers, given the (activity, style)
// cell. Its own loss moves only it; the model's loss on the transfers moves only the model; and
// the two agree on which side is real: once the discriminator has learned to tell the windows
// from an untrained model's transfers, the model's loss is high.
TEST(Adain, RealismDiscriminatorLearnsRealCellsAndTheModelIsAskedToPassForThem) {
  torch::manual_seed(12);
  auto o = Tiny();
  o.w_realism = 1.0;
  auto net = style::nn::MakeNet(o, Shape());
  const auto names = style::nn::LossNames(*net);
  EXPECT_EQ(std::count(names.begin(), names.end(), "d_real"), 1);
  EXPECT_EQ(std::count(names.begin(), names.end(), "realism"), 1);
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(4);
  const auto l = style::nn::ComputeLosses(net, x, s, c, &gen, true);
  // Untrained, the logits are near 0: log 2 for each side.
  EXPECT_NEAR(Term(l, "d_real").item<double>(), 2 * std::log(2.0), 0.3);
  EXPECT_NEAR(Term(l, "realism").item<double>(), std::log(2.0), 0.3);
  auto grads = [&](const char* name) {
    net->zero_grad();
    Term(l, name).backward({}, /*retain_graph=*/true);
    return std::array<bool, 4>{GotGradient(*net, "r_judge"), GotGradient(*net, "d_out"),
                               GotGradient(*net, "e0"), GotGradient(*net, "s_out")};
  };
  EXPECT_EQ(grads("d_real"), (std::array<bool, 4>{true, false, false, false}));
  EXPECT_EQ(grads("realism"), (std::array<bool, 4>{false, true, true, true}));

  // The discriminator alone, trained on its own loss: it separates the real windows from the
  // untrained model's transfers, and then the model's loss on them is well above log 2.
  std::vector<torch::Tensor> judge_params;
  for (const auto& p : net->named_parameters())
    if (p.key().rfind("r_judge", 0) == 0) judge_params.push_back(p.value());
  torch::optim::Adam adam(judge_params, torch::optim::AdamOptions(1e-2));
  double d_real = 0, realism = 0;
  for (int step = 0; step < 60; ++step) {
    auto g = at::make_generator<at::CPUGeneratorImpl>(4);
    const auto ls = style::nn::ComputeLosses(net, x, s, c, &g, true);
    net->zero_grad();
    Term(ls, "d_real").backward();
    adam.step();
    d_real = Term(ls, "d_real").item<double>();
    realism = Term(ls, "realism").item<double>();
  }
  EXPECT_LT(d_real, 0.5);
  EXPECT_GT(realism, 1.5);

  // Rows whose cell is unknown take no part: with no content label, both terms are 0.
  auto g = at::make_generator<at::CPUGeneratorImpl>(4);
  const auto none = style::nn::ComputeLosses(net, x, s, torch::full_like(c, -1), &g, true);
  EXPECT_EQ(Term(none, "d_real").item<double>(), 0.0);
  EXPECT_EQ(Term(none, "realism").item<double>(), 0.0);
  // Off by default, and refused without the cycle or on another kind.
  const auto plain = style::nn::LossNames(*style::nn::MakeNet(Tiny(), Shape()));
  EXPECT_EQ(std::count(plain.begin(), plain.end(), "realism"), 0);
  ExpectAdainsAndNeedsTheCycle(o);
}

// --w-content-kin: the hands' height above the shoulders and their sideways speed, in metres on
// the physical positions70 columns, computed here by hand. Joint j's x, y, z are columns 3j to
// 3j + 2; LeftHand 8, LeftUpperArm 6, RightHand 12, RightUpperArm 10, Chest 2.
TEST(Adain, KinematicContentMeasuresTheHandsInMetres) {
  const int T = 8, D = 70;
  // A standing pose (physical units): shoulders at 1.4 m, the left hand raised overhead at
  // 1.95 m, the right hand down at 0.8 m, every other number something else.
  auto pose = torch::zeros({1, T, D});
  for (int c = 0; c < D; ++c) pose.select(2, c).fill_(0.01 * c);
  pose.select(2, 3 * 6 + 1).fill_(1.4);
  pose.select(2, 3 * 10 + 1).fill_(1.4);
  pose.select(2, 3 * 8 + 1).fill_(1.95);
  pose.select(2, 3 * 12 + 1).fill_(0.8);
  // A normalization that is not the identity: x = (physical - a) / b.
  style::Normalizer n;
  for (int c = 0; c < D; ++c) {
    n.a.push_back(0.3f + 0.02f * static_cast<float>(c % 7));
    n.b.push_back(0.05f + 0.01f * static_cast<float>(c % 5));
  }
  auto normalize = [&](const torch::Tensor& p) {
    auto a = torch::tensor(n.a), b = torch::tensor(n.b);
    return (p - a) / b;
  };
  auto kin = [&](const torch::Tensor& z) {
    return style::nn::KinematicContent(normalize(z), normalize(pose), n).item<double>();
  };
  EXPECT_NEAR(kin(pose), 0.0, 1e-6);
  // The raise stops at head height (1.70 m): 0.25 m lower, 0.20 beyond the free 5 cm, 2 units
  // of 10 cm, squared 4, on one hand of two: 2.
  auto lower = pose.clone();
  lower.select(2, 3 * 8 + 1).fill_(1.70);
  EXPECT_NEAR(kin(lower), 2.0, 1e-4);
  // 4 cm is within what a style may change.
  auto slight = pose.clone();
  slight.select(2, 3 * 8 + 1).fill_(1.91);
  EXPECT_NEAR(kin(slight), 0.0, 1e-6);
  // Shoulders and hand dropped together (a stoop): the height above the shoulder is kept.
  auto stoop = pose.clone();
  stoop.select(2, 3 * 6 + 1).fill_(1.2);
  stoop.select(2, 3 * 8 + 1).fill_(1.75);
  EXPECT_NEAR(kin(stoop), 0.0, 1e-5);
  // Other joints are not its business: the head a metre away, the feet anywhere.
  auto other = pose.clone();
  other.select(2, 3 * 4 + 1).add_(1.0);
  other.select(2, 3 * 15).add_(0.7);
  EXPECT_NEAR(kin(other), 0.0, 1e-6);
  // Sideways swings the source does not make: the right hand 2 cm left and right of its place on
  // alternate frames, 4 cm a frame, 3 beyond the free 1 cm, 1.5 units of 2 cm, squared 2.25 on
  // every frame step, on one hand of two: 1.125. Moving the chest with it cancels them.
  auto wave = pose.clone();
  for (int t = 0; t < T; ++t) wave[0][t][3 * 12] += t % 2 == 0 ? 0.02 : -0.02;
  EXPECT_NEAR(kin(wave), 1.125, 1e-4);
  auto body = wave.clone();
  for (int t = 0; t < T; ++t) body[0][t][3 * 2] += t % 2 == 0 ? 0.02 : -0.02;
  EXPECT_NEAR(kin(body), 1.125, 1e-4) << "the chest moves the left hand's reading instead";
  for (int t = 0; t < T; ++t) body[0][t][3 * 8] += t % 2 == 0 ? 0.02 : -0.02;
  EXPECT_NEAR(kin(body), 0.0, 1e-6) << "the whole upper body swaying together is no swing";
  // Its gradient reaches the hands', shoulders' and chest's columns only.
  auto z = normalize(lower).requires_grad_(true);
  style::nn::KinematicContent(z, normalize(pose), n).backward();
  const auto g = z.grad().abs().sum(std::vector<std::int64_t>{0, 1});
  for (int c = 0; c < D; ++c) {
    const bool used = c == 3 * 8 + 1 || c == 3 * 6 + 1;
    if (!used) {
      EXPECT_EQ(g[c].item().toDouble(), 0.0) << c;
    }
  }
  EXPECT_GT(g[3 * 8 + 1].item().toDouble(), 0.0);
  EXPECT_GT(g[3 * 6 + 1].item().toDouble(), 0.0);
}

// The term in adain's losses: named kin_content, off by default, refused without the cycle, on
// another kind, and on windows without joint positions.
TEST(Adain, KinematicContentTermIsAdainsAndNeedsJointPositions) {
  auto o = Tiny();
  o.w_content_kin = 1.0;
  style::DataShape shape = Shape();
  shape.dims = 70;
  const auto names = style::nn::LossNames(*style::nn::MakeNet(o, shape));
  EXPECT_EQ(std::count(names.begin(), names.end(), "kin_content"), 1);
  const auto plain = style::nn::LossNames(*style::nn::MakeNet(Tiny(), shape));
  EXPECT_EQ(std::count(plain.begin(), plain.end(), "kin_content"), 0);
  EXPECT_THROW(style::nn::MakeNet(o, Shape()), mocap::UsageError) << "5 numbers a frame";
  ExpectAdainsAndNeedsTheCycle(o);
  auto meta = Meta(o, shape, mocap::Layout::Positions70);
  EXPECT_DOUBLE_EQ(style::RunMetaFromJson(style::ToJson(meta), "test").model.w_content_kin, 1.0);
}

// --w-ground: the lowest foot joint's height against the source's, frame by frame, in metres on
// the physical positions70 columns (joint j's y is column 3j + 1; LeftFoot 15, LeftToes 16,
// RightFoot 19, RightToes 20), worked out here by hand.
TEST(Adain, GroundTermMeasuresTheLowestFootInMetres) {
  const int T = 4, D = 70;
  auto source = torch::zeros({1, T, D});
  for (int c = 0; c < D; ++c) source.select(2, c).fill_(0.5 + 0.01 * c);
  const std::map<int, double> feet = {{15, 0.05}, {16, 0.03}, {19, 0.08}, {20, 0.02}};
  for (const auto& [j, y] : feet) source.select(2, 3 * j + 1).fill_(y);  // lowest: 0.02
  style::Normalizer n;  // x = (physical - a) / b, not the identity
  for (int c = 0; c < D; ++c) {
    n.a.push_back(0.1f * static_cast<float>(c % 3));
    n.b.push_back(0.5f + 0.05f * static_cast<float>(c % 4));
  }
  const auto a = torch::tensor(n.a).view({1, 1, D}), b = torch::tensor(n.b).view({1, 1, D});
  auto normalized = [&](const torch::Tensor& physical) { return (physical - a) / b; };
  auto ground = [&](const torch::Tensor& z) {
    return style::nn::GroundContent(normalized(z), normalized(source), n).item<double>();
  };
  auto raised = [&](double by, int from = 0, int to = 4) {
    auto z = source.clone();
    for (const auto& [j, y] : feet) z.select(2, 3 * j + 1).slice(1, from, to).add_(by);
    return z;
  };
  EXPECT_NEAR(ground(source), 0, 1e-9);
  EXPECT_NEAR(ground(raised(0.008)), 0, 1e-9) << "within 1 cm, a style is free";
  // Feet 5 cm above the source's: 4 cm beyond the free centimetre, 2 units of 2 cm, squared.
  EXPECT_NEAR(ground(raised(0.05)), 4.0, 1e-4);
  EXPECT_NEAR(ground(raised(-0.05)), 4.0, 1e-4) << "through the floor counts alike";
  EXPECT_NEAR(ground(raised(0.05, 0, 2)), 2.0, 1e-4) << "half the frames";
  // Another joint becomes the lowest: the left toes 3 cm below the source's lowest foot.
  auto toes = source.clone();
  toes.select(2, 3 * 16 + 1).fill_(-0.01);
  EXPECT_NEAR(ground(toes), 1.0, 1e-4);
  // Any other column moves nothing.
  auto arms = source.clone();
  arms.select(2, 3 * 8 + 1).add_(0.3);
  arms.select(2, 3 * 0 + 1).add_(0.1);
  EXPECT_NEAR(ground(arms), 0, 1e-9);
}

TEST(Adain, GroundAndRealismTermsAreAdainsAndRoundTripInTheRunsMetadata) {
  auto o = Tiny();
  o.w_ground = 0.7;
  o.w_realism = 0.3;
  style::DataShape shape = Shape();
  shape.dims = 70;
  const auto names = style::nn::LossNames(*style::nn::MakeNet(o, shape));
  EXPECT_EQ(std::count(names.begin(), names.end(), "ground"), 1);
  EXPECT_THROW(style::nn::MakeNet(o, Shape()), mocap::UsageError) << "5 numbers a frame";
  ExpectAdainsAndNeedsTheCycle(o);
  auto negative = o;
  negative.w_ground = -1;
  EXPECT_THROW(negative.Validate(), mocap::UsageError);
  auto meta = Meta(o, shape, mocap::Layout::Positions70);
  const auto back = style::RunMetaFromJson(style::ToJson(meta), "test").model;
  EXPECT_DOUBLE_EQ(back.w_ground, 0.7);
  EXPECT_DOUBLE_EQ(back.w_realism, 0.3);
}

TEST(Adain, CheckpointRoundTripGivesIdenticalOutputs) {
  torch::manual_seed(13);
  auto meta = Meta(Tiny(), Shape(), mocap::Layout::Custom);
  meta.transfer.mode = "residual";
  meta.transfer.strength = 0.75;
  meta.transfer.chosen = true;
  auto net = style::nn::MakeNet(meta.model, meta.shape);
  auto opt = style::MakeOptimizer(*net, 1e-3);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(3);
  const auto path = mocap_test::TempDir("adain_ckpt") + "/c.pt";
  // A codebook of float and int64 tensors, the counts read after a float one.
  style::Codebook book;
  book.style_means = torch::randn({2, 3});
  book.style_seen = torch::ones({2});
  book.cell_mean = torch::randn({4, 5});
  book.cell_count = torch::tensor(std::vector<std::int64_t>{3, 0, 12, 7});
  style::SaveCheckpoint(path, meta, *net, opt.get(), &gen, book);
  auto ck = style::LoadCheckpoint(path, true);
  EXPECT_EQ(ck.meta.model.kind, ModelKind::kAdain);
  EXPECT_EQ(ck.meta.transfer.mode, "residual");
  EXPECT_DOUBLE_EQ(ck.meta.transfer.strength, 0.75);
  EXPECT_TRUE(ck.meta.transfer.chosen);
  EXPECT_TRUE(torch::equal(ck.codebook.style_means, book.style_means));
  EXPECT_TRUE(torch::equal(ck.codebook.cell_mean, book.cell_mean));
  ASSERT_EQ(ck.codebook.cell_count.scalar_type(), torch::kLong);
  EXPECT_TRUE(torch::equal(ck.codebook.cell_count, book.cell_count));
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

// The cell table against sums written out by hand: every (activity, style) cell of a windows
// folder, the per-feature mean and standard deviation over each window's frames, averaged over
// the cell's windows, in normalized units.
TEST(Adain, CellMomentsAreEachCellsAverageWindowMeanAndSpread) {
  const auto dir = mocap_test::MakeSinusoidWindows("adain-cells", 14, 0, 0, 0.2);
  const auto d = style::LoadWindows(dir);
  const auto src = style::WindowSource::Open(d, "train", false);
  const int styles = 3, contents = 2, T = d.window, D = d.dims;
  const auto m = style::nn::MomentsOfCells(src, d.normalizer, contents, styles);
  ASSERT_EQ(m.mean.size(0), contents * styles);
  ASSERT_EQ(m.mean.size(1), D);
  for (int c = 0; c < contents; ++c)
    for (int s = 0; s < styles; ++s) {
      const int cell = c * styles + s;
      std::vector<double> mean(D, 0), spread(D, 0);
      int n = 0;
      for (int i = 0; i < d.train.count; ++i) {
        if (d.train.content[i] != c || d.train.style[i] != s) continue;
        ++n;
        for (int j = 0; j < D; ++j) {
          double sum = 0, sq = 0;
          for (int t = 0; t < T; ++t) {
            const double v = (d.train.windows[(static_cast<std::size_t>(i) * T + t) * D + j] -
                              d.normalizer.a[j]) /
                             d.normalizer.b[j];
            sum += v;
            sq += v * v;
          }
          const double mu = sum / T;
          mean[j] += mu;
          spread[j] += std::sqrt(std::max(0.0, sq / T - mu * mu));
        }
      }
      ASSERT_EQ(m.count[cell].item<std::int64_t>(), n) << "cell " << cell;
      ASSERT_GT(n, 0);
      for (int j = 0; j < D; ++j) {
        EXPECT_NEAR(m.mean[cell][j].item<double>(), mean[j] / n, 1e-4);
        EXPECT_NEAR(m.spread[cell][j].item<double>(), spread[j] / n, 1e-3);
      }
    }
  EXPECT_FALSE(m.parts.defined()) << "one part: the whole window's mean only";
}

// The cell table's stretches against sums written out by hand: with three parts, each cell's mean
// over frames [p T / 3, (p + 1) T / 3) of its windows, averaged over the cell's windows; the
// whole window's mean and spread are those of the table without parts.
TEST(Adain, CellMomentsInPartsAreEachStretchsAverageMean) {
  const auto dir = mocap_test::MakeSinusoidWindows("adain-cell-parts", 14, 0, 0, 0.2);
  const auto d = style::LoadWindows(dir);
  const auto src = style::WindowSource::Open(d, "train", false);
  const int styles = 3, contents = 2, T = d.window, D = d.dims, P = 3;
  ASSERT_GE(T, P);
  const auto whole = style::nn::MomentsOfCells(src, d.normalizer, contents, styles);
  const auto m = style::nn::MomentsOfCells(src, d.normalizer, contents, styles, P);
  ASSERT_TRUE(m.parts.defined());
  ASSERT_EQ(m.parts.size(0), contents * styles);
  ASSERT_EQ(m.parts.size(1), P);
  ASSERT_EQ(m.parts.size(2), D);
  EXPECT_TRUE(torch::allclose(m.mean, whole.mean));
  EXPECT_TRUE(torch::allclose(m.spread, whole.spread));
  for (int c = 0; c < contents; ++c)
    for (int s = 0; s < styles; ++s) {
      const int cell = c * styles + s;
      for (int p = 0; p < P; ++p) {
        const int b = p * T / P, e = (p + 1) * T / P;
        for (int j = 0; j < D; ++j) {
          double sum = 0;
          int n = 0;
          for (int i = 0; i < d.train.count; ++i) {
            if (d.train.content[i] != c || d.train.style[i] != s) continue;
            ++n;
            double part = 0;
            for (int t = b; t < e; ++t)
              part += (d.train.windows[(static_cast<std::size_t>(i) * T + t) * D + j] -
                       d.normalizer.a[j]) /
                      d.normalizer.b[j];
            sum += part / (e - b);
          }
          ASSERT_GT(n, 0);
          EXPECT_NEAR(m.parts[cell][p][j].item<double>(), sum / n, 1e-4)
              << "cell " << cell << " part " << p << " feature " << j;
        }
      }
    }
}

// A windows folder of three clips (15, 6 and 40 frames) and six windows of 10 frames cut from
// them at the starts given, the second clip's held past its end (--pad-short).
std::string PhaseWindows(const std::string& name) {
  const auto dir = mocap_test::MakeSinusoidWindows(name, 6, 0, 0, 0.2);
  const std::vector<std::int32_t> prov = {0, 0, 0, 5, 1, 0, 2, 10, 2, 15, 2, 0};
  mocap::WriteNpy(dir + "/train/provenance.npy", mocap::NpyType::Int32, {6, 2}, prov.data());
  auto m = nlohmann::json::parse(mocap::ReadFileToString(dir + "/manifest.json"));
  m["clips"] =
      nlohmann::json::array({{{"file", "a.bvh"}, {"frames", 15}, {"split", "train"}},
                             {{"file", "b.bvh"}, {"frames", 6}, {"split", "train"}, {"padded", 4}},
                             {{"file", "c.bvh"}, {"frames", 40}, {"split", "train"}}});
  mocap::WriteFileAtomic(dir + "/manifest.json", m.dump());
  return dir;
}

// Each frame's phase is its share of its clip's length, in K equal shares, worked out by hand:
// frame f of a clip of L frames is in floor(4 f / L); a held frame past the end is in the last.
TEST(Adain, FramePhasesAreEachFramesShareOfItsClip) {
  const auto dir = PhaseWindows("adain-phases");
  const auto p = style::nn::FramePhases(dir, "train", 6, 10, 4);
  ASSERT_EQ(p.size(0), 6);
  ASSERT_EQ(p.size(1), 10);
  const std::vector<std::vector<std::int64_t>> want = {
      {0, 0, 0, 0, 1, 1, 1, 1, 2, 2},  // clip a (15), frames 0-9
      {1, 1, 1, 2, 2, 2, 2, 3, 3, 3},  // clip a, frames 5-14
      {0, 0, 1, 2, 2, 3, 3, 3, 3, 3},  // clip b (6), frames 0-5, then 4 held
      {1, 1, 1, 1, 1, 1, 1, 1, 1, 1},  // clip c (40), frames 10-19
      {1, 1, 1, 1, 1, 2, 2, 2, 2, 2},  // clip c, frames 15-24
      {0, 0, 0, 0, 0, 0, 0, 0, 0, 0}};
  for (int i = 0; i < 6; ++i)
    for (int t = 0; t < 10; ++t)
      EXPECT_EQ(p[i][t].item<std::int64_t>(), want[i][t]) << i << "," << t;
  // A window the manifest cannot place is refused, naming the provenance file.
  EXPECT_THROW(style::nn::FramePhases(dir, "train", 5, 10, 4), mocap::Error);
  const std::vector<std::int32_t> beyond = {0, 0, 0, 5, 1, 0, 2, 10, 2, 15, 3, 0};
  mocap::WriteNpy(dir + "/train/provenance.npy", mocap::NpyType::Int32, {6, 2}, beyond.data());
  try {
    style::nn::FramePhases(dir, "train", 6, 10, 4);
    ADD_FAILURE() << "a window of a clip the manifest does not list";
  } catch (const mocap::Error& e) {
    EXPECT_NE(std::string(e.what()).find("provenance.npy"), std::string::npos) << e.what();
  }
}

// The cells' course against sums written out by hand: each cell's normalized frames averaged by
// phase; a phase none of a cell's frames reached takes the cell's whole mean.
TEST(Adain, CellCourseIsEachCellsMeanFrameByPhase) {
  const auto dir = PhaseWindows("adain-course");
  const auto d = style::LoadWindows(dir);
  const auto src = style::WindowSource::Open(d, "train", false);
  const int styles = 3, contents = 2, T = d.window, D = d.dims, K = 4;
  const auto phases = style::nn::FramePhases(dir, "train", d.train.count, T, K);
  const auto m = style::nn::MomentsOfCells(src, d.normalizer, contents, styles, 2, phases, K);
  ASSERT_TRUE(m.course.defined());
  ASSERT_EQ(m.course.size(0), contents * styles);
  ASSERT_EQ(m.course.size(1), K);
  ASSERT_EQ(m.course.size(2), D);
  int checked = 0, filled = 0;
  for (int cell = 0; cell < contents * styles; ++cell)
    for (int k = 0; k < K; ++k)
      for (int j = 0; j < D; ++j) {
        double sum = 0;
        int n = 0;
        for (int i = 0; i < d.train.count; ++i) {
          if (d.train.content[i] * styles + d.train.style[i] != cell) continue;
          for (int t = 0; t < T; ++t) {
            if (phases[i][t].item<std::int64_t>() != k) continue;
            sum += (d.train.windows[(static_cast<std::size_t>(i) * T + t) * D + j] -
                    d.normalizer.a[j]) /
                   d.normalizer.b[j];
            ++n;
          }
        }
        const double want = n > 0 ? sum / n : m.mean[cell][j].item<double>();
        EXPECT_NEAR(m.course[cell][k][j].item<double>(), want, 1e-4)
            << "cell " << cell << " phase " << k << " feature " << j;
        ++checked;
        if (n == 0 && m.count[cell].item<std::int64_t>() > 0) ++filled;
      }
  EXPECT_EQ(checked, contents * styles * K * D);
  EXPECT_GT(filled, 0) << "the case should hold a phase some cell never reaches";
}

// The cell term with the course, on a table written by hand: the stretches' targets follow the
// phases of the window's own frames, so one offset is right at a raise's top and wrong at its end.
TEST(Adain, CellTermWithTheCourseReadsTheWindowsOwnPhases) {
  const int T = 8, styles = 2;
  style::nn::CellMoments m;
  m.styles = styles;
  m.mean = torch::tensor({0.0f, 1.0f}).view({2, 1});
  m.spread = torch::tensor({1.0f, 1.0f}).view({2, 1});
  m.count = torch::tensor({3, 3}, torch::kLong);
  m.parts = torch::tensor({0.0f, 0.0f, 1.0f, 1.0f}).view({2, 2, 1});
  // The course in two phases: style 1 is 2 higher at phase 0 (the top) and level at phase 1
  // (the end).
  m.course = torch::tensor({0.0f, 0.0f, 2.0f, 0.0f}).view({2, 2, 1});
  auto x = torch::zeros({1, T, 1});
  for (int t = 0; t < T; ++t) x[0][t][0] = (t % 2 == 0) ? -1.0f : 1.0f;
  auto term = [&](const torch::Tensor& z, const torch::Tensor& phases) {
    return style::nn::CellShift(z, x, torch::tensor({0}, torch::kLong),
                                torch::tensor({0}, torch::kLong), torch::tensor({1}, torch::kLong),
                                m, phases)
        .item<double>();
  };
  auto phases_of = [&](std::vector<std::int64_t> v) {
    return torch::tensor(v, torch::kLong).view({1, T});
  };
  const auto top = phases_of({0, 0, 0, 0, 0, 0, 0, 0});
  const auto top_then_end = phases_of({0, 0, 0, 0, 1, 1, 1, 1});
  const auto lift = x + 2.0;  // +2 throughout: spread unchanged
  auto course = x.clone();
  course.slice(1, 0, T / 2).add_(2.0);  // +2 over the first half only
  // A window wholly at the top: +2 on both halves is what the course asks.
  EXPECT_NEAR(term(lift, top), 0, 1e-6);
  // Top then end: +2 then 0. The lift misses the second half by 2: (0 + 4) / 2.
  EXPECT_NEAR(term(lift, top_then_end), 2.0, 1e-5);
  // The course-following offset meets the means; its spread grows from 1 to sqrt(2), which the
  // table (the same spread in both cells) does not ask: (sqrt(2) - 1)^2.
  EXPECT_NEAR(term(course, top_then_end), std::pow(std::sqrt(2.0) - 1.0, 2), 1e-5);
  // Without phases the stretches take the cells' stretches (+1, +1): the lift misses both by 1.
  EXPECT_NEAR(term(lift, torch::Tensor()), 1.0, 1e-5);
}

// The cell term in parts on a table written by hand: a constant offset that meets the whole
// window's mean but not its course costs what its stretches miss; the offset that follows the
// course costs nothing. Without parts both meet the mean.
TEST(Adain, CellTermInPartsAsksForTheCourseNotAConstantOffset) {
  const int T = 8, styles = 2;
  style::nn::CellMoments m;
  m.styles = styles;
  // One activity in two styles: style 1's windows are 0 higher over their first half and 2
  // higher over their second half (1 higher on the whole), and spread sqrt(2) - 1 wider.
  m.mean = torch::tensor({0.0f, 1.0f}).view({2, 1});
  m.spread = torch::tensor({1.0f, static_cast<float>(std::sqrt(2.0))}).view({2, 1});
  m.count = torch::tensor({3, 3}, torch::kLong);
  // A source alternating -1, 1: mean 0, spread 1.
  auto x = torch::zeros({1, T, 1});
  for (int t = 0; t < T; ++t) x[0][t][0] = (t % 2 == 0) ? -1.0f : 1.0f;
  auto term = [&](const style::nn::CellMoments& table, const torch::Tensor& z) {
    return style::nn::CellShift(z, x, torch::tensor({0}, torch::kLong),
                                torch::tensor({0}, torch::kLong), torch::tensor({1}, torch::kLong),
                                table)
        .item<double>();
  };
  // The course: +0 over frames 0-3, +2 over 4-7. Its values -1 1 -1 1 1 3 1 3 have mean 1 and
  // spread sqrt(2), what the table asks.
  auto course = x.clone();
  course.slice(1, T / 2, T).add_(2.0);
  // The constant offset: +1 everywhere, mean 1, spread 1 (short of sqrt(2) by sqrt(2) - 1).
  const auto offset = x + 1.0;
  const double spread_miss = std::pow(std::sqrt(2.0) - 1.0, 2);
  EXPECT_NEAR(term(m, course), 0, 1e-6) << "without parts";
  EXPECT_NEAR(term(m, offset), spread_miss, 1e-5) << "without parts";
  auto parts = m;
  parts.parts = torch::tensor({0.0f, 0.0f, 0.0f, 2.0f}).view({2, 2, 1});
  EXPECT_NEAR(term(parts, course), 0, 1e-6);
  // Each half misses by 1: (1 + 1) / 2, and the spread as before.
  EXPECT_NEAR(term(parts, offset), 1.0 + spread_miss, 1e-5);
  // The source unchanged misses the halves by 0 and 2: (0 + 4) / 2, and the spread by sqrt(2) - 1.
  EXPECT_NEAR(term(parts, x), 2.0 + spread_miss, 1e-5);
}

// The cell term on a table written by hand: a transfer must move its source's window mean and
// spread by the difference between the two cells of its activity, and nothing else counts.
TEST(Adain, CellTermAsksForTheShiftBetweenTwoCellsOfOneActivity) {
  const int T = 8, D = 2, styles = 2;
  style::nn::CellMoments m;
  m.styles = styles;
  // Cells: (activity 0, style 0), (0, 1), (1, 0), (1, 1).
  m.mean = torch::tensor({0.0f, 0.0f, 1.0f, -2.0f, 5.0f, 5.0f, 5.0f, 7.0f}).view({4, D});
  m.spread = torch::tensor({1.0f, 1.0f, 1.5f, 1.0f, 1.0f, 1.0f, 1.0f, 1.0f}).view({4, D});
  m.count = torch::tensor({3, 4, 2, 0}, torch::kLong);
  // A source: feature 0 alternates -1, 1 (mean 0, spread 1), feature 1 is constant 3.
  auto x = torch::zeros({1, T, D});
  for (int t = 0; t < T; ++t) {
    x[0][t][0] = (t % 2 == 0) ? -1.0f : 1.0f;
    x[0][t][1] = 3.0f;
  }
  auto term = [&](const torch::Tensor& z, int content, int from, int to) {
    return style::nn::CellShift(z, x, torch::tensor({content}, torch::kLong),
                                torch::tensor({from}, torch::kLong),
                                torch::tensor({to}, torch::kLong), m)
        .item<double>();
  };
  // Activity 0 from style 0 to style 1: feature 0's mean up 1 and spread times 1.5, feature 1's
  // mean down 2, its spread unchanged. That exact transfer costs nothing.
  auto z = x.clone();
  z.select(2, 0).mul_(1.5).add_(1.0);
  z.select(2, 1).add_(-2.0);
  EXPECT_NEAR(term(z, 0, 0, 1), 0, 1e-6);
  // The source unchanged misses by 1 and 0.5 (feature 0) and 2 (feature 1): (1 + 0.25 + 4) / 2.
  EXPECT_NEAR(term(x, 0, 0, 1), 2.625, 1e-5);
  // Back the other way, the unchanged source misses by the same amounts.
  EXPECT_NEAR(term(x, 0, 1, 0), 2.625, 1e-5);
  // Within one style the source is its own target.
  EXPECT_NEAR(term(x, 0, 1, 1), 0, 1e-6);
  // Activity 1 has no windows in style 1: nothing to ask, the term is 0 whatever z is.
  EXPECT_NEAR(term(z, 1, 0, 1), 0, 1e-9);
  EXPECT_NEAR(term(z, -1, 0, 1), 0, 1e-9) << "an unknown activity";
  // Rows are averaged over those that count: the valid row's 2.625 with an unknown row beside it.
  const auto two = style::nn::CellShift(
      torch::cat({x, x}), torch::cat({x, x}), torch::tensor({0, 1}, torch::kLong),
      torch::tensor({0, 0}, torch::kLong), torch::tensor({1, 1}, torch::kLong), m);
  EXPECT_NEAR(two.item<double>(), 2.625, 1e-5);
  // Its gradient reaches the transfer.
  auto g = x.clone().requires_grad_(true);
  style::nn::CellShift(g, x, torch::tensor({0}, torch::kLong), torch::tensor({0}, torch::kLong),
                       torch::tensor({1}, torch::kLong), m)
      .backward();
  EXPECT_GT(g.grad().abs().sum().item<double>(), 0);
  // A table of windows without activity labels has no cells: it asks nothing either.
  style::nn::CellMoments none;
  none.styles = 2;
  none.mean = torch::zeros({0, D});
  none.spread = torch::zeros({0, D});
  none.count = torch::zeros({0}, torch::kLong);
  EXPECT_NEAR(
      style::nn::CellShift(z, x, torch::tensor({-1}, torch::kLong),
                           torch::tensor({0}, torch::kLong), torch::tensor({1}, torch::kLong), none)
          .item<double>(),
      0, 1e-9);
  // An empty table asks nothing.
  EXPECT_NEAR(
      style::nn::CellShift(z, x, torch::tensor({0}, torch::kLong), torch::tensor({0}, torch::kLong),
                           torch::tensor({1}, torch::kLong), style::nn::CellMoments{})
          .item<double>(),
      0, 1e-9);
}

TEST(Adain, CellTermIsAdainsAndRoundTripsInTheRunsMetadata) {
  auto o = Tiny();
  o.w_cell = 0.4;
  const auto names = style::nn::LossNames(*style::nn::MakeNet(o, Shape()));
  EXPECT_EQ(std::count(names.begin(), names.end(), "cell"), 1);
  ExpectAdainsAndNeedsTheCycle(o);
  auto negative = o;
  negative.w_cell = -1;
  EXPECT_THROW(negative.Validate(), mocap::UsageError);
  auto meta = Meta(o, Shape(), mocap::Layout::Positions70);
  EXPECT_DOUBLE_EQ(style::RunMetaFromJson(style::ToJson(meta), "test").model.w_cell, 0.4);
  EXPECT_EQ(style::RunMetaFromJson(style::ToJson(meta), "test").model.cell_parts, 1);
  o.cell_parts = 4;
  meta = Meta(o, Shape(), mocap::Layout::Positions70);
  EXPECT_EQ(style::RunMetaFromJson(style::ToJson(meta), "test").model.cell_parts, 4);
  auto none = o;
  none.cell_parts = 0;
  EXPECT_THROW(none.Validate(), mocap::UsageError);
}

}  // namespace

// --film-content: the decoder's scale and shift read the content code's summary beside the style
// code. Its convolution is trained by the reconstruction, the choice survives the run's metadata
// and the checkpoint with identical outputs, and it is adain's alone.
TEST(Adain, FilmContentConditionsTheStylesScaleAndShiftOnTheContent) {
  torch::manual_seed(17);
  const auto o = TinyWithAdainFlag(&style::ModelOptions::film_content);
  auto net = style::nn::MakeNet(o, Shape());
  std::map<std::string, torch::Tensor> params;
  for (const auto& p : net->named_parameters()) params[p.key()] = p.value();
  ASSERT_TRUE(params.count("summary.weight"));
  EXPECT_EQ(params.at("film.weight").size(1), o.style_code + o.code);
  auto plain = style::nn::MakeNet(Tiny(), Shape());
  for (const auto& p : plain->named_parameters()) {
    EXPECT_NE(p.key().rfind("summary", 0), 0u) << "no summary without the option";
    if (p.key() == "film.weight") {
      EXPECT_EQ(p.value().size(1), o.style_code);
    }
  }
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  auto gen = at::make_generator<at::CPUGeneratorImpl>(4);
  const auto l = style::nn::ComputeLosses(net, x, s, c, &gen, true);
  Term(l, "rec").backward();
  EXPECT_TRUE(GotGradient(*net, "summary")) << "the reconstruction trains the summary";

  ExpectFlagSurvivesMetaAndCheckpoint(o, &style::ModelOptions::film_content, net, x, "adain_film");
}

// --film-time: a part of the decoder's scale and shift varies along the window, from the content
// code beside the style code. It starts at zero, so a new net decodes exactly as the same weights
// without it do, at any window length; the reconstruction trains it, and once trained the decode
// is no longer the plain FiLM's. The choice survives the metadata and the checkpoint with
// identical outputs, and it is adain's alone.
TEST(Adain, FilmTimeStartsAsThePlainFilmAndLearnsAScaleAlongTheWindow) {
  const auto o = TinyWithAdainFlag(&style::ModelOptions::film_time);
  for (int window : {12, 13}) {
    SCOPED_TRACE(window);
    torch::manual_seed(23);
    auto net = style::nn::MakeNet(o, Shape(window));
    auto plain = style::nn::MakeNet(Tiny(), Shape(window));
    std::map<std::string, torch::Tensor> params;
    for (const auto& p : net->named_parameters()) params[p.key()] = p.value();
    ASSERT_TRUE(params.count("along0.weight") && params.count("along1.weight"));
    {
      torch::NoGradGuard g;
      for (auto& p : plain->named_parameters()) {
        ASSERT_TRUE(params.count(p.key())) << p.key();
        p.value().copy_(params.at(p.key()));
      }
    }
    torch::Tensor x, s, c;
    Batch(&x, &s, &c, window);
    net->eval();
    plain->eval();
    {
      torch::NoGradGuard g;
      const auto a = net->Encode(x, false, nullptr);
      const auto swapped = a.style.flip(0);
      EXPECT_TRUE(torch::equal(net->Decode(a.code, swapped, window),
                               plain->Decode(a.code, swapped, window)))
          << "at zero, the part along the window changes nothing";
    }
    net->train();
    auto gen = at::make_generator<at::CPUGeneratorImpl>(4);
    const auto l = style::nn::ComputeLosses(net, x, s, c, &gen, true);
    Term(l, "rec").backward();
    EXPECT_TRUE(GotGradient(*net, "along1")) << "the reconstruction trains it";
    {
      torch::NoGradGuard g;
      for (auto& p : net->named_parameters())
        if (p.key().rfind("along1", 0) == 0) p.value().sub_(p.value().grad() * 10);
      net->eval();
      const auto a = net->Encode(x, false, nullptr);
      const auto moved = net->Decode(a.code, a.style, window);
      EXPECT_EQ(moved.sizes(), x.sizes());
      EXPECT_GT((moved - plain->Decode(a.code, a.style, window)).abs().max().item<double>(), 1e-4);
    }
  }

  torch::manual_seed(29);
  auto net = style::nn::MakeNet(o, Shape());
  {
    torch::NoGradGuard g;
    for (auto& p : net->named_parameters())
      if (p.key().rfind("along1", 0) == 0) p.value().normal_(0, 0.1);
  }
  torch::Tensor x, s, c;
  Batch(&x, &s, &c);
  ExpectFlagSurvivesMetaAndCheckpoint(o, &style::ModelOptions::film_time, net, x,
                                      "adain_film_time");
}
