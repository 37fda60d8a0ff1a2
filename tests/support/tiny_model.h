// The smallest models the style tests train: a few seconds on the sinusoid windows.
#pragma once

#include <string>

#include "style/options.h"
#include "style/trainer.h"
#include "support/sinusoid_windows.h"

namespace mocap_test {

inline style::ModelOptions TinyModel(style::ModelKind kind) {
  style::ModelOptions o;
  o.kind = kind;
  o.hidden = 16;
  o.code = 4;
  o.style_code = 2;
  o.prior_hidden = {8};
  o.style_hidden = {8};
  return o;
}

// The sinusoid windows the training and model tests share: 24 train, 9 val, no test.
inline std::string SmallTrainingWindows(const std::string& name) {
  return MakeSinusoidWindows(name, 24, 9, 0, 0.1);
}

// A few epochs of 5 steps (batch 5 on 24 windows), seeded, no early stop.
inline style::TrainOptions QuickTraining(int epochs) {
  style::TrainOptions t;
  t.epochs = epochs;
  t.batch = 5;  // 5 steps an epoch, the last one short
  t.lr = 5e-3;
  t.seed = 7;
  t.patience = 0;
  return t;
}

}  // namespace mocap_test
