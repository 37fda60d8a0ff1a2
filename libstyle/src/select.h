// The run's default transfer, chosen at the end of training (TrainOptions::select_transfer).
#pragma once

#include <cstdint>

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

}  // namespace style
