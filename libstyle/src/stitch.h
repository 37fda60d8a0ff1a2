// TransferClip in two steps (style/model.h), so that several modes and strengths of one pair
// share the model's work: the choice of a run's transfer (select.h) tries ten or twenty of them per
// pair.
#pragma once

#include <cstddef>
#include <vector>

#include "style/model.h"

namespace style {

// The model's part of a whole-clip transfer: the content clip's windows, each decoded with the
// style clip's (or label's) style, and, where a residual or a strength other than 1 needs it
// (or with_own), each decoded with its own style.
struct ClipTransferParts {
  int count = 0, hop = 0;
  std::vector<float> content, transferred, own;  // count x T x D windows
  // What the cells' posture needs (options.posture):
  // the model's reading of the content clip's activity (one probability per activity) and of
  // the two styles.
  std::vector<float> activity;
  int from_style = -1, to_style = -1;
};
ClipTransferParts PrepareClipTransfer(const Model& model, const std::vector<float>& content_clip,
                                      int content_frames, const std::vector<float>& style_clip,
                                      int style_frames, int style,
                                      const ClipTransferOptions& options, bool with_own);
// The content clip as a transfer with the style's tempo plays it, for the callers that hold
// features only (mocap eval, the run's choice): TempoFactor, then mocap::RetimePositions70.
// Empty where the factor is 1 (the clip as it is); *frames is the length to transfer and
// *factor (may be null) the factor.
std::vector<float> TempoRetimed(const Model& model, const std::vector<float>& content_clip,
                                int content_frames, const std::vector<float>& style_clip,
                                int style_frames, int style, int hop, int* frames,
                                double* factor = nullptr);
// Whether activity `c` travels (TempoFactor keeps its timing): the fastest mean root speed of
// its cells that hold windows is above kTempoMaxTravel. A cell without windows is not looked
// at: its stored mean is the normalizer's offset, the whole data's mean speed (Bandai's
// one-hand raises of style active are all too short for a window and read as travelling at
// 0.57 m/s). An activity with no windows at all counts as travelling: its timing is kept.
bool ActivityTravels(const CellTable& cells, int c);
// The mean over the rows of `rows` x `columns` values (a clip's windows' class probabilities),
// and the index of a largest value (the first of equals).
std::vector<float> MeanOfRows(const std::vector<float>& values, std::size_t columns);
int ArgMax(const std::vector<float>& values);

// The rest: the mode and strength applied, the windows blended back and the root rebuilt from
// the stance. TransferClip is FinishClipTransfer(PrepareClipTransfer(...)).
std::vector<float> FinishClipTransfer(const Model& model, const ClipTransferParts& parts,
                                      const std::vector<float>& content_clip, int content_frames,
                                      const ClipTransferOptions& options);

}  // namespace style
