// The kind registry (style/kinds.h): every kind has a network and names that round trip, and
// the capabilities of the paper's kinds and of adain.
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

}  // namespace
