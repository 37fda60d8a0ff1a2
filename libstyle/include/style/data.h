// A windows folder (docs/formats.md, format "mocap-windows" version 1) loaded into memory, and
// the normalization that every model applies to it.
//
// Windows are N x T x D float32 in physical units, row-major (window, frame, feature). Labels
// are content and style indices into the manifest's name lists, -1 where unknown.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace style {

// Per-feature normalization from the manifest's "stats": "standard" maps x to (x - a) / b
// (a = mean, b = std), "minmax" maps x to (x - a) / b with a = min, b = max - min (floored).
struct Normalizer {
  std::string kind = "standard";
  std::vector<float> a;                                   // D offsets
  std::vector<float> b;                                   // D scales (never below 1e-4)
  void Normalize(float* x, std::int64_t frames) const;    // in place, frames x D
  void Denormalize(float* x, std::int64_t frames) const;  // in place, frames x D
  int dims() const { return static_cast<int>(a.size()); }
};

struct WindowSplit {
  std::int64_t count = 0;
  std::vector<float> windows;         // count x T x D, physical units
  std::vector<std::int32_t> content;  // count
  std::vector<std::int32_t> style;    // count
};

struct WindowsData {
  std::string dir;
  std::string layout;  // e.g. "positions70"
  int layout_version = 1;
  double fps = 30;
  int window = 0;  // T
  int stride = 0;
  int dims = 0;  // D
  std::vector<std::string> content_names, style_names;
  Normalizer normalizer;
  WindowSplit train, val, test;
};

// Reads DIR/manifest.json and the train/val/test arrays (a missing val or test split is
// empty). Throws mocap::Error with the file and what was wrong.
WindowsData LoadWindows(const std::string& dir);

}  // namespace style
