// A tiny synthetic windows folder (docs/formats.md) for the model tests: sinusoids whose
// frequency is set by the style and phase by the content, physical units around 5, so that a
// model can learn both labels in a few steps.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mocap_test {

constexpr int kSinusoidT = 10;  // frames a window
constexpr int kSinusoidD = 6;   // numbers a frame

// Writes DIR/SPLIT/{windows,labels,provenance}.npy: n windows of t x d float32 values, and n x 2
// int32 labels (content, style) and provenance (clip, start).
void WriteWindowsSplit(const std::string& dir, const std::string& split, int n, int t, int d,
                       const std::vector<float>& windows, const std::vector<std::int32_t>& labels,
                       const std::vector<std::int32_t>& provenance);
// Writes DIR/manifest.json of a test windows folder: fps 30, seed 1, labels content walk, run and
// style calm, happy, angry, no clip list, standard statistics `mean` and `sd` (dims values each).
void WriteTestManifest(const std::string& dir, const std::string& layout, int window, int stride,
                       int dims, int n_train, int n_val, int n_test, const std::vector<float>& mean,
                       const std::vector<float>& sd);

// Writes DIR/SPLIT/{windows,labels,provenance}.npy with n windows; window i has style
// (i + seed) % 3, content (i / 3 + seed) % 2 and a phase shift of phase_step * i, and is a clip
// of its own (provenance: clip 1000 * seed + i, start 0).
void WriteSinusoidSplit(const std::string& dir, const std::string& split, int n, int seed,
                        double phase_step);
// A fresh windows folder with train / val / test splits of these sizes (a split of 0 is not
// written) and a manifest whose "window" is `window` (kSinusoidT unless a test wants a
// mismatch). Labels: content walk, run; style calm, happy, angry.
std::string MakeSinusoidWindows(const std::string& name, int n_train, int n_val, int n_test,
                                double phase_step, int window = kSinusoidT);

}  // namespace mocap_test
