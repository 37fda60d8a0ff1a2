// A windows folder (docs/formats.md, format "mocap-windows" version 1) loaded into memory, and
// the normalization that every model applies to it.
//
// Windows are N x T x D float32 in physical units, row-major (window, frame, feature). Labels
// are content and style indices into the manifest's name lists, -1 where unknown.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mocap/features.h"

namespace mocap {
struct NormStats;
}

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
  // From the manifest's statistics (mocap::ReadWindowsManifest).
  static Normalizer FromStats(const mocap::NormStats& stats);
};

struct WindowSplit {
  std::int64_t count = 0;
  std::vector<float> windows;         // count x T x D, physical units
  std::vector<std::int32_t> content;  // count
  std::vector<std::int32_t> style;    // count
};

struct WindowsData {
  std::string dir;
  mocap::Layout layout = mocap::Layout::Positions70;
  int layout_version = 1;
  double fps = 30;
  int window = 0;  // T
  int stride = 0;
  int dims = 0;  // D
  std::vector<std::string> content_names, style_names;
  Normalizer normalizer;
  WindowSplit train, val, test;
};

// The manifest is read by mocap::ReadWindowsManifest (the rules every reader shares); a model
// additionally needs windows of at least 2 frames (the trainer checks).
// Reads DIR/manifest.json and the train/val/test arrays (a missing val or test split is
// empty). Throws mocap::Error with the file and what was wrong.
WindowsData LoadWindows(const std::string& dir);
// The manifest alone (names, shape, statistics); the splits stay empty.
WindowsData LoadWindowsManifest(const std::string& dir);

// One split opened for training without loading it: the windows stay memory-mapped (the kernel
// pages them in per batch and drops them under memory pressure, so a split larger than RAM
// trains), or, with in_memory, are read into RAM like LoadWindows. Labels (N x 2 int32) are
// always read. A split that does not exist has count() 0.
class WindowSource {
 public:
  WindowSource();
  ~WindowSource();
  WindowSource(WindowSource&&) noexcept;
  WindowSource& operator=(WindowSource&&) noexcept;
  static WindowSource Open(const WindowsData& manifest, const std::string& split, bool in_memory);

  std::int64_t count() const { return count_; }
  int window() const { return window_; }
  int dims() const { return dims_; }
  const std::vector<std::int32_t>& content() const { return content_; }
  const std::vector<std::int32_t>& style() const { return style_; }
  // Copies windows idx[0..n), normalized with norm, into out (n x T x D floats).
  void Gather(const std::int64_t* idx, std::int64_t n, const Normalizer& norm, float* out) const;
  // Starts reading windows idx[0..n) from disk in the background (memory-mapped only): call it
  // with the next batch before training on this one.
  void Prefetch(const std::int64_t* idx, std::int64_t n) const;
  void PrefetchRange(std::int64_t begin, std::int64_t end) const;
  // The same for the consecutive windows [begin, end).
  void GatherRange(std::int64_t begin, std::int64_t end, const Normalizer& norm, float* out) const;

 private:
  const float* Row(std::int64_t i) const;
  bool Mapped() const;  // memory-mapped and not empty: prefetching applies
  struct Storage;
  std::unique_ptr<Storage> storage_;
  std::int64_t count_ = 0;
  int window_ = 0, dims_ = 0;
  std::vector<std::int32_t> content_, style_;
};

// The rows of one epoch when training balances its (content, style) cells (`mocap train
// --balance cells`, TrainOptions::balance): n = content.size() rows, each cell the same share
// of them, except that no cell's windows come more than `max_repeat` times each on average
// (what a cell cannot take goes to the others, in equal shares). Within a cell its windows
// come in shuffled turns: a rare cell's windows repeat, a common cell gives a different subset
// each epoch. Labels -1 (unknown) form cells of their own. The same seed, epoch and labels give
// the same order. Throws mocap::UsageError when content and style differ in length or
// max_repeat < 1.
std::vector<std::int64_t> BalancedOrder(std::uint64_t seed, int epoch,
                                        const std::vector<std::int32_t>& content,
                                        const std::vector<std::int32_t>& style,
                                        double max_repeat = 4.0);

}  // namespace style
