// The presets (style/options.h): the paper preset is the paper's settings value by value, the
// transfer preset the recipe, refusing what a kind cannot do.
#include "style/options.h"

#include <gtest/gtest.h>

#include "mocap/error.h"
#include "style/kinds.h"

namespace {

using style::ModelKind;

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
    EXPECT_FALSE(m.film_content);
    EXPECT_EQ(t.batch, 200);
    EXPECT_DOUBLE_EQ(t.lr, 1e-3);
    EXPECT_DOUBLE_EQ(t.lr_late, 1.0);
    EXPECT_EQ(t.patience, 10);
    EXPECT_EQ(t.epochs, 100);
    EXPECT_FALSE(t.select_transfer);
    EXPECT_FALSE(t.select_tempo);
    EXPECT_EQ(t.balance, "none");
  }
}

// The late learning-rate drop comes at lr_late_at of the run, whichever of its ends comes first:
// the time budget or the steps of its epochs. A run of 100 epochs of 70 steps on a budget of 60
// minutes, on a machine fast enough to run its epochs in 35 minutes, must drop at step 4,200 (0.6
// of 7,000, 21 minutes in), not at 36 minutes, when it has already ended.
TEST(Presets, TheLateDropComesAtItsShareOfWhicheverEndComesFirst) {
  style::TrainOptions t;
  t.lr_late = 0.3;
  t.lr_late_at = 0.6;
  t.time_budget_min = 60;
  const std::int64_t last = 100 * 70;
  const double per_step = 35.0 * 60 / last;  // seconds: the epochs end at 35 minutes
  EXPECT_DOUBLE_EQ(t.LateFactor(per_step * 4199, 4199, last), 1.0);
  EXPECT_DOUBLE_EQ(t.LateFactor(per_step * 4200, 4200, last), 0.3);
  EXPECT_DOUBLE_EQ(t.LateFactor(per_step * 6999, 6999, last), 0.3);
  // A slow machine: the budget ends the run first, and its share is the larger one.
  EXPECT_DOUBLE_EQ(t.LateFactor(35.9 * 60, 2000, last), 1.0);
  EXPECT_DOUBLE_EQ(t.LateFactor(36.0 * 60, 2000, last), 0.3);
  // No budget: the steps alone; --max-steps below the epochs' steps is where the run ends.
  t.time_budget_min = 0;
  EXPECT_DOUBLE_EQ(t.LateFactor(1e6, 59, 100), 1.0);
  EXPECT_DOUBLE_EQ(t.LateFactor(1e6, 60, 100), 0.3);
  // Off (the paper): never.
  t.lr_late = 1.0;
  t.time_budget_min = 60;
  EXPECT_DOUBLE_EQ(t.LateFactor(3600, last, last), 1.0);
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
  EXPECT_EQ(t.select_modes, "both");  // Model2's transfer targets were met residually
  EXPECT_FALSE(t.select_tempo);       // measured on adain only
  EXPECT_LT(t.lr_late, 1.0);
  EXPECT_EQ(t.patience, 0);  // the epochs and the budget end a transfer run, not the rec
  m.Validate();
  t.Validate();
  style::ModelOptions a;
  a.kind = ModelKind::kAdain;
  style::TrainOptions ta;
  EXPECT_THROW(style::ApplyPreset("paper", &a, &ta), mocap::UsageError);
  EXPECT_THROW(style::ApplyPreset("fastest", &a, &ta), mocap::UsageError);
  style::ApplyPreset("transfer", &a, &ta);
  EXPECT_TRUE(ta.select_transfer);
  // adain's choice compares the decode's strengths only (docs/RESULTS.md, the second family).
  EXPECT_EQ(ta.select_modes, "decode");
  ta.select_modes = "neither";
  EXPECT_THROW(ta.Validate(), mocap::UsageError);
  ta.select_modes = "decode";
  // ... with the style's tempo: the euler70 judges kept 0.96x of the activity with it, 0.86x
  // without (docs/RESULTS.md).
  EXPECT_TRUE(ta.select_tempo);
  // docs/models.md's recipe: the cycle with the cell and ground terms, mean-only content norm.
  EXPECT_DOUBLE_EQ(a.w_cycle, 1);
  EXPECT_DOUBLE_EQ(a.w_cell, 1);
  // The cell term over the whole window: in stretches against the cells' course it did no
  // better than the spread between training seeds (docs/RESULTS.md, "The course of a window").
  EXPECT_EQ(a.cell_parts, 1);
  EXPECT_EQ(a.cell_course, 0);
  EXPECT_DOUBLE_EQ(a.w_ground, 1);
  EXPECT_EQ(a.content_norm, "mean");
  EXPECT_TRUE(a.film_content);
  // The scale and shift along the window did no better than the spread between training seeds
  // (docs/RESULTS.md, "A scale and shift along the window").
  EXPECT_FALSE(a.film_time);
  a.Validate();
}

}  // namespace
