// The kind registry (style/kinds.h) and the presets (style/options.h): every kind has a network
// and names that round trip; the paper preset is the paper's settings value by value.
#include <gtest/gtest.h>

#include <set>

#include "mocap/error.h"
#include "net.h"
#include "style/kinds.h"
#include "style/options.h"

namespace {

using style::ModelKind;

TEST(Kinds, EveryKindIsRegisteredWithANetworkAndARoundTripName) {
  std::set<std::string> names;
  for (const auto& t : style::AllKinds()) {
    SCOPED_TRACE(t.name);
    EXPECT_TRUE(names.insert(t.name).second) << "duplicate name";
    EXPECT_EQ(style::ParseModelKind(t.name), t.kind);
    EXPECT_EQ(style::ToString(t.kind), t.name);
    EXPECT_NE(style::KindList().find(t.name), std::string::npos);
    ASSERT_NE(t.needs_style, nullptr);
    ASSERT_NE(t.needs_content, nullptr);
    style::ModelOptions o;
    o.kind = t.kind;
    o.hidden = 8;
    o.code = 4;
    o.style_code = 2;
    o.w_content_cls = 1;
    style::DataShape shape;
    shape.dims = 5;
    shape.window = 8;
    shape.styles = 3;
    shape.contents = 2;
    const auto net = style::nn::MakeNet(o, shape);
    ASSERT_TRUE(net);
    EXPECT_EQ(net->traits().name, t.name);
    EXPECT_FALSE(style::nn::LossNames(*net).empty());
  }
  EXPECT_EQ(names.size(), 6u);
  EXPECT_THROW(style::ParseModelKind("model3"), mocap::UsageError);
}

TEST(Kinds, CapabilitiesAreThoseOfThePaperAndOfAdain) {
  EXPECT_TRUE(style::Traits(ModelKind::kSvae).fits_code_gaussian);
  EXPECT_FALSE(style::Traits(ModelKind::kSvae).transfers());
  EXPECT_TRUE(style::Traits(ModelKind::kModel1).style_label);
  EXPECT_TRUE(style::Traits(ModelKind::kModel2).style_code);
  EXPECT_TRUE(style::Traits(ModelKind::kModel2).generates);
  EXPECT_TRUE(style::Traits(ModelKind::kAdain).style_code);
  EXPECT_FALSE(style::Traits(ModelKind::kAdain).generates);
  EXPECT_FALSE(style::Traits(ModelKind::kAdain).paper);
  EXPECT_TRUE(style::Traits(ModelKind::kClassifier).classifier);
  style::ModelOptions m2;
  m2.kind = ModelKind::kModel2;
  EXPECT_FALSE(style::Traits(ModelKind::kModel2).needs_content(m2));
  m2.w_content_cls = 1;
  EXPECT_TRUE(style::Traits(ModelKind::kModel2).needs_content(m2));
}

// The paper's settings (docs/spec.md section 4; the authors' code), written out here rather
// than read from the struct, so that a changed default fails this test.
TEST(Presets, PaperIsThePapersSettingsValueByValue) {
  for (auto kind : {ModelKind::kSvae, ModelKind::kSaae, ModelKind::kModel1, ModelKind::kModel2}) {
    style::ModelOptions m;
    m.kind = kind;
    style::TrainOptions t;
    // Start from the transfer recipe: the paper preset must undo all of it.
    style::ApplyPreset("transfer", &m, &t);
    style::ApplyPreset("paper", &m, &t);
    SCOPED_TRACE(style::ToString(kind));
    EXPECT_EQ(m.kind, kind);
    EXPECT_EQ(m.layers, 2);
    EXPECT_EQ(m.hidden, 100);
    EXPECT_EQ(m.code, 50);
    EXPECT_EQ(m.style_code, 5);
    EXPECT_TRUE(m.condition_every_layer);
    EXPECT_EQ(m.prior_hidden, (std::vector<int>{100, 40}));
    EXPECT_EQ(m.style_hidden, (std::vector<int>{100}));
    EXPECT_DOUBLE_EQ(m.w_rec, 1.0);
    EXPECT_DOUBLE_EQ(m.w_velocity, 100);
    EXPECT_DOUBLE_EQ(m.w_prior, 0.001);
    EXPECT_DOUBLE_EQ(m.w_style_adv, 0.0005);
    EXPECT_DOUBLE_EQ(m.w_style_cls, 1.0);
    EXPECT_DOUBLE_EQ(m.w_cycle, 0);
    EXPECT_DOUBLE_EQ(m.w_content_adv, 0);
    EXPECT_DOUBLE_EQ(m.w_content_cls, 0);
    EXPECT_FALSE(m.cycle_residual);
    EXPECT_EQ(t.batch, 200);
    EXPECT_DOUBLE_EQ(t.lr, 1e-3);
    EXPECT_DOUBLE_EQ(t.lr_late, 1.0);
    EXPECT_FALSE(t.select_transfer);
  }
}

TEST(Presets, TransferIsTheRecipeAndRefusesWhatItCannotDo) {
  style::ModelOptions m;
  m.kind = ModelKind::kModel2;
  style::TrainOptions t;
  style::ApplyPreset("transfer", &m, &t);
  EXPECT_EQ(m.code, 16);
  EXPECT_DOUBLE_EQ(m.w_cycle, 1);
  EXPECT_DOUBLE_EQ(m.w_content_cls, 1);
  EXPECT_TRUE(m.cycle_residual);
  EXPECT_TRUE(t.select_transfer);
  EXPECT_LT(t.lr_late, 1.0);
  m.Validate();
  t.Validate();
  style::ModelOptions a;
  a.kind = ModelKind::kAdain;
  style::TrainOptions ta;
  EXPECT_THROW(style::ApplyPreset("paper", &a, &ta), mocap::UsageError);
  EXPECT_THROW(style::ApplyPreset("fastest", &a, &ta), mocap::UsageError);
  style::ApplyPreset("transfer", &a, &ta);
  EXPECT_TRUE(ta.select_transfer);
  a.Validate();
}

}  // namespace
