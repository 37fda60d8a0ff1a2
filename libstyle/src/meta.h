// What a checkpoint says besides its tensors: options, data shape, layout, normalization and
// the training position, as JSON (private to libstyle; no torch).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "style/data.h"
#include "style/options.h"

namespace style {

// What a model needs to know about its data besides the options.
struct DataShape {
  int dims = 70;
  int window = 60;
  int styles = 0;
  int contents = 0;
};

inline constexpr const char* kCheckpointFormat = "mocap-style-checkpoint";
inline constexpr int kCheckpointVersion = 1;

struct RunMeta {
  ModelOptions model;
  TrainOptions train;
  DataShape shape;
  std::string data_dir;
  mocap::Layout layout = mocap::Layout::Positions70;
  std::string init_from;  // the checkpoint whose weights started the run (train --init), if any
  int layout_version = 1;
  double fps = 30;
  int stride = 0;
  std::vector<std::string> content_names, style_names;
  Normalizer normalizer;
  // Training position: epochs completed, steps done in the current epoch, steps in all.
  int epoch = 0;
  std::int64_t step_in_epoch = 0;
  std::int64_t global_step = 0;
  double best_val = std::numeric_limits<double>::infinity();
  int best_epoch = 0;
  int bad_epochs = 0;
  double elapsed_s = 0;
  std::string stop_reason;
  TransferRecipe transfer;  // the default transfer of this run
};

std::string ToJson(const RunMeta& m);
// Throws mocap::Error naming `source` when the text is not a checkpoint's metadata.
RunMeta RunMetaFromJson(const std::string& text, const std::string& source);

}  // namespace style
