// The smallest models the style tests train: a few seconds on the sinusoid windows.
#pragma once

#include "style/options.h"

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

}  // namespace mocap_test
