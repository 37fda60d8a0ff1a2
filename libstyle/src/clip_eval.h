// Whole-clip evaluation (style/evaluate.h, ClipEvaluation): clips rebuilt from a split's
// windows, clip-level classification, and the transfer of clip pairs through TransferClip.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "style/data.h"
#include "style/evaluate.h"
#include "style/model.h"

namespace style {

struct SplitClip {
  int index = 0;  // into the manifest's "clips"
  std::string file;
  int content = -1, style = -1;
  int frames = 0;
  std::vector<float> values;  // frames x D, physical units
};

// The labelled clips of `split` ("test", "val", "train") of a windows folder: each clip's windows
// (provenance.npy) laid back on its frames, from frame 0 to its last window's end. Throws
// mocap::Error when provenance.npy is missing or does not match the windows.
std::vector<SplitClip> RebuildClips(const WindowsData& data, const std::string& split);
// The same from a split opened for training (its windows memory-mapped or in RAM).
std::vector<SplitClip> RebuildClips(const std::string& dir, const std::string& split,
                                    const WindowSource& src);

// The whole-clip pairs (indices into clips) that EvaluateClips judges: the content clips in a
// shuffled order, each with a style clip of another style, which for every other pair (the even
// ones) also has another activity where one exists. Deterministic in the seed.
struct ClipPair {
  int content = 0, style = 0;
};
std::vector<ClipPair> DrawClipPairs(const std::vector<SplitClip>& clips, int pairs,
                                    std::uint64_t seed);

// A clip's class by a classifier: the highest mean probability over its windows every T/2
// frames (the last ending at the last frame). probs, if given, gets the mean probabilities.
int ClassifyClip(const Model& classifier, const std::vector<float>& clip, int frames,
                 std::vector<float>* probs = nullptr);

// The whole-clip rows of one model (EvalOptions::clip_pairs pairs).
ClipEvaluation EvaluateClips(const Model& model, const std::vector<SplitClip>& clips,
                             const Model& style_classifier, const Model& content_classifier,
                             const EvalOptions& options);

// A clip of positions70 features as `mocap transfer` writes it (decoded to mocap21 with the feet
// pinned at the model pin reach) and read back as features, which is what a classifier of the
// written BVH sees; `skating` gets its foot skating (mocap::FootSkating). Other layouts: the
// clip itself and NaN. `activity` (may be null) gets the label of the written motion's kinematic
// reading (mocap::ReadActivity(...).Label()); "" for other layouts. `residual_of` (may be null):
// the content clip (frames x dims) of a residual transfer, whose own foot drift the pins keep,
// as `mocap transfer` pins a residual result (FeatureOptions::pin_reference).
std::vector<float> WrittenClip(const std::vector<float>& clip, int frames, const ModelInfo& info,
                               double* skating, std::string* activity = nullptr,
                               const std::vector<float>* residual_of = nullptr);

}  // namespace style
