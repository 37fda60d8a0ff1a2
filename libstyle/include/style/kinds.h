// What each model kind can do, asked by the trainer, the evaluator, stitching and the apps
// instead of testing the kind. No torch here: the CLI and tools include it freely.
//
// A kind is registered once, in libstyle/src/registry.cpp, next to the file that defines its
// network (net_*.cpp); this table is where its capabilities are stated.
#pragma once

#include <string>
#include <vector>

#include "style/options.h"

namespace style {

struct KindTraits {
  ModelKind kind = ModelKind::kModel2;
  std::string name;          // as on the command line: "model2"
  std::string summary;       // one line for --help
  bool classifier = false;   // predicts labels; no decoder
  bool generates = false;    // Generate() samples windows from a prior over content codes
  bool style_code = false;   // a style encoder: transfer takes the style of a clip (Model2, adain)
  bool style_label = false;  // the decoder is conditioned on a style label (Model1)
  bool fits_code_gaussian = false;  // the codebook keeps a Gaussian fit of the codes (SVAE)
  bool paper = false;               // one of the paper's models (docs/spec.md)
  // Torch threads that train it fastest on a 2-core machine, the CLI's default (measured,
  // docs/scaling.md): 1 for the fused-LSTM kinds, 2 for the convolutional adain.
  int train_threads = 1;
  // Labels the kind needs in the training windows with these options.
  bool (*needs_style)(const ModelOptions&) = nullptr;
  bool (*needs_content)(const ModelOptions&) = nullptr;
  // The kind's part of the transfer preset (style::ApplyPreset), or null.
  void (*transfer_preset)(ModelOptions*) = nullptr;

  bool transfers() const { return style_code || style_label; }
};

// Every registered kind, in registration order.
const std::vector<KindTraits>& AllKinds();
const KindTraits& Traits(ModelKind kind);
// "svae, saae, model1, model2, adain or classifier"
std::string KindList();

}  // namespace style
