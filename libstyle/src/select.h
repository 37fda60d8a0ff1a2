// The run's default transfer, chosen at the end of training (TrainOptions::select_transfer).
#pragma once

#include <cstdint>

#include <vector>

#include "clip_eval.h"
#include "net.h"
#include "style/data.h"

namespace style {

// Trains two small convolutional judges (style and content) on the real training windows only,
// for at most `seconds` (and 600 steps), so that nothing the model was trained against takes
// part. Then transfers up to 1,000 validation windows each to the style of a partner of another
// style (seeded), as a plain decode and as a residual transfer at strengths 0.5 to 1.5, and
// keeps the candidate with the best min(style hit / judge's true style accuracy, content kept /
// judge's true content accuracy); ties go to the strength nearest 1 and then to the decode.
// Returns the defaults (decode, 1, chosen = false) when the validation split has too few
// labelled windows of two styles.
TransferRecipe SelectTransfer(nn::Net& net, const WindowSource& train, const WindowSource& val,
                              const Normalizer& norm, std::uint64_t seed, double seconds);

struct ClipChoiceOptions {
  int pairs = 200;         // drawn as EvaluateClips draws them (DrawClipPairs)
  int min_pairs = 60;      // judged whatever the time
  double seconds = 180;    // judges and pairs together; pairs past min_pairs stop here
  std::uint64_t seed = 0;  // the judges' and the pairs'
  int threads = 1;         // for the written clips
  // The modes compared (TrainOptions::select_modes): "both", "decode" or "residual".
  std::string modes = "both";
  // Every candidate with the style's tempo (TrainOptions::select_tempo): each content clip
  // retimed by TempoFactor first, as `mocap transfer` retimes it. Ignored (and the recipe's
  // `tempo` false) for a run that is not ModelInfo::tempo_ready.
  bool tempo = false;
};

// The same choice on whole validation clips, the path `mocap transfer` takes: judges trained as
// above (for a third of the time), then pairs of validation clips (DrawClipPairs) transferred
// by TransferClip in each of the ten candidates (decode and residual at strengths 0.5 to 1.5;
// five where options.modes names one),
// written as `mocap transfer` writes them (WrittenClip) and read back. A candidate scores the
// share of pairs whose result does all three at once: the style judge reads the target style,
// the content judge the content clip's activity, and the kinematic reading (mocap::ReadActivity,
// no learned model; positions70) the content clip's reading (issue 14's "both", with the
// kinematic reading as a second content judge). Candidates whose feet skate more than 1.2 times
// the content clips' (mocap::FootSkating; issue 14's bar) are left out unless all do. Ties as
// above.
// Returns the defaults (chosen = false) with fewer than 4 pairs of two styles.
TransferRecipe SelectTransferOnClips(const Model& model, const std::vector<SplitClip>& val,
                                     const WindowSource& train, const Normalizer& norm,
                                     const ClipChoiceOptions& options);

}  // namespace style
