// Options of the sequence models and of their training: plain structs, defaults in comments.
//
// The defaults follow the authors' code (docs/spec.md section 4): a 2-layer LSTM of 100 units
// encodes a window (T frames x D features, normalized with the windows' statistics) into a
// 50-dimensional code; the decoder, a 2-layer LSTM of 100 units, is fed the code (and the
// condition: Model1's one-hot style, Model2's style code) at every step and every layer, and a
// linear layer maps its states back to D features. Loss weights: reconstruction 1, prior 0.001,
// style adversary 0.0005, velocity term 100; Adam at 1e-3, batch 200.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace style {

// The registered kinds (style/kinds.h says what each can do; libstyle/src/registry.cpp).
enum class ModelKind { kSvae, kSaae, kModel1, kModel2, kClassifier, kAdain };
enum class CellType { kLstm, kGru };

// "svae", "saae", "model1", "model2", "classifier", "adain"; Parse* throws mocap::UsageError.
std::string ToString(ModelKind k);
ModelKind ParseModelKind(const std::string& s);
std::string ToString(CellType c);
CellType ParseCellType(const std::string& s);

struct ModelOptions {
  ModelKind kind = ModelKind::kModel2;
  CellType cell = CellType::kLstm;  // lstm | gru
  int layers = 2;                   // recurrent layers in the encoder and in the decoder
  int hidden = 100;                 // units per recurrent layer
  int code = 50;                    // content code size (the whole code for SVAE/SAAE/Model1)
  int style_code = 5;               // Model2's style code size (the paper: 2, 3 or 5)
  bool condition_every_layer =
      true;  // feed code + condition to every decoder layer, not only the first
  std::vector<int> prior_hidden = {100, 40};  // D_a, the prior discriminator's hidden layers
  std::vector<int> style_hidden = {100};      // the style discriminator/classifier hidden layers
  // Loss weights. The adversarial weights scale the reversed gradient that reaches the encoder
  // (gradient reversal layer); the discriminators themselves learn at full rate.
  double w_rec = 1.0;           // reconstruction (mean squared error)
  double w_velocity = 100;      // velocity (frame-to-frame difference) error, times w_rec
  double w_prior = 0.001;       // prior adversary (SAAE, Model1, Model2) or KL term (SVAE)
  double w_style_adv = 0.0005;  // style discriminator on the content code, reversed
  double w_style_cls = 1.0;     // Model2's style classifier on the style code (normal gradient)
  // Model2 transfer consistency (beyond the paper; 0 = off, as the paper): decode each window's
  // content code with another window's style code, encode the result again, and penalize a
  // content code that does not come back and a style code the classifier does not read as the
  // partner's style. Makes the decoder use the style code. Default 0.
  double w_cycle = 0.0;
  // Model2 content adversary (beyond the paper; 0 = off): a discriminator reads the content
  // label from the style code and the encoder gets its reversed gradient, scaled by this, so
  // the style code stops carrying the activity, which transfer would otherwise carry over
  // from the style window. Needs content labels.
  double w_content_adv = 0.0;
  // Model2 content supervision (beyond the paper; 0 = off): a classifier reads the content label
  // from the content code of every labelled window, and, with w_cycle > 0, from the content code
  // of each transferred window encoded again, which must be its source's activity. The cycle's
  // code-matching term alone keeps a code that need not hold the activity; this one makes the
  // content code carry it and the transfer keep it. Needs content labels.
  double w_content_cls = 0.0;
  // adain, with w_cycle > 0 (beyond the paper; 0 = off): a content judge on the output. A small
  // convolutional classifier learns the activity from real windows only; each transferred
  // window of the cycle, taken as the stored transfer makes it (residually: the window plus the
  // decode with the partner's style less the decode with its own), must be read by it as its
  // source's activity. Its gradient reaches the encoder and decoder, never the judge, so the
  // judge cannot learn to accept what the model makes. The content head above reads the
  // model's own content code, which a bent elbow does not change; this one reads the motion.
  // Needs content labels.
  double w_content_judge = 0.0;
  // adain, with w_cycle > 0 (beyond the paper; 0 = off): a kinematic content term that no
  // learned model makes, so the model cannot bend it. On each transfer of the cycle (the decode
  // and the residual form) each hand's height above its shoulder must stay within 5 cm of the
  // source's, and its sideways speed against the chest within 1 cm a frame; beyond that the
  // excess is penalized, squared, in units of 10 cm and 2 cm a frame. positions70 windows only.
  double w_content_kin = 0.0;
  // adain, with w_cycle > 0 (beyond the paper; 0 = off): a realism discriminator given the
  // (activity, style) cell. It learns real windows of each cell against the cycle's residual
  // transfers meant to be of that cell (the source's activity in the partner's style), and each
  // transfer must pass for a real window of its cell. Unlike the content judge above, it does
  // not ask for one classifier's reading of the activity but for the motion real windows of
  // that activity and style have. Its gradient reaches the model through detached weights, its
  // own loss only the discriminator. Needs content labels.
  double w_realism = 0.0;
  // adain, with w_cycle > 0 (beyond the paper; 0 = off): a ground term that no learned model
  // makes. On each transfer of the cycle (the decode and the residual form) the lowest foot
  // joint must stay within 1 cm of its source's height, frame by frame; beyond, the excess is
  // penalized squared in units of 2 cm. The transfer stands where its source stands and leaves
  // the floor only where the source does. positions70 windows only.
  double w_ground = 0.0;
  // adain, with w_cycle > 0 (beyond the paper; 0 = off): a cell term, supervised by real windows
  // of the transfer's own cell. Bandai-Namco and Emilya record every activity in every style, so
  // the training split says how real windows of one activity differ between two styles: the
  // per-feature mean and spread over a window, averaged over each (activity, style) cell. Each
  // residual transfer of the cycle must move its source's mean and spread by what separates its
  // activity's cell in its own style from the cell in its partner's style (a raise made
  // feminine moves as real raises move from elderly to feminine, not as waves or walks do).
  // Squared, in normalized units, averaged over features and rows. Needs content labels.
  double w_cell = 0.0;
  // The cell term's course (beyond the paper): with parts > 1 the window's mean is matched part
  // by part (`cell_parts` equal stretches of its frames, each against the cells' mean over the
  // same stretch) instead of over the whole window. A mean matched over the whole window is met
  // by a constant offset: a raise made youthful lifted its arms at the clip's ends as well as in
  // its middle, where real youthful raises start with the arms down. 1 = the whole
  // window only (the default and the preset's: with cell_course 8 the one command did no better
  // than the spread between training seeds; docs/RESULTS.md, "The course of a window").
  int cell_parts = 1;
  // With cell_parts > 1 (beyond the paper; 0 = off): each stretch's target is taken from the
  // cells' course, the mean of every (activity, style) cell's training frames at each of
  // `cell_course` equal shares of their clip's length (its phase: a raise's start, its held
  // top, its end), read at the phases of the window's own frames. Windows are cut from clips at
  // every offset, so a stretch of a window is at no fixed phase: the cells' mean over a window's
  // first quarter mixes a raise's start with its top. The course puts a raise's end against the
  // ends of the cells' raises.
  int cell_course = 0;
  // Model2, with w_cycle > 0 (beyond the paper): the cycle transfers residually, y = x +
  // d(c, s_partner) - d(c, s_own) (ResidualTransfer, model.h), so that training improves the
  // transfer that `transfer --residual` and `eval --residual` use. Default off.
  bool cycle_residual = false;
  // adain: how the content code is normalized over time. "instance" takes out each channel's
  // mean and scale over the window (the default); "mean" takes out the mean only, so that a
  // code channel that barely moves (a held raise) is not blown up to unit variance; "none"
  // keeps both and leaves the style to the adversary. The encoder's hidden layer is
  // instance-normalized whatever the choice.
  std::string content_norm = "instance";
  // adain (beyond the paper): the decoder's scale and shift (FiLM) come from the style code and
  // a summary of the content code, its mean over time after a convolution, instead of the style
  // code alone. With the style alone, every activity of a style is given one posture: a raise
  // made feminine takes the posture of feminine waves, which outnumber its raises. Default off.
  bool film_content = false;
  // adain (beyond the paper): a part of the decoder's scale and shift that varies along the
  // window, from a convolution over the content code (every 4 frames) beside the style code,
  // added to the window-constant FiLM. With FiLM alone, each instance-normalized stage is
  // shifted by one amount the whole window long, so a style that lifts the arms of a wave lifts
  // them while it rests too. Starts at zero (the plain FiLM). Off by default and in the
  // preset: one training seed with it did no better than the spread between seeds without it.
  bool film_time = false;
  std::string target = "style";  // classifier only: "style" or "content"
  void Validate() const;         // throws mocap::UsageError
};

// A loss weight of ModelOptions and its `mocap train` flag.
struct TermWeight {
  const char* flag;
  double ModelOptions::*weight;
};
// adain's terms on the cycle's transfer: each needs w_cycle > 0.
const std::vector<TermWeight>& CycleTerms();
// The terms measured in metres on joint positions: each needs positions70 windows.
const std::vector<TermWeight>& PositionTerms();

struct TrainOptions {
  int epochs = 100;            // upper bound on epochs
  int batch = 200;             // windows per step
  double lr = 1e-3;            // Adam learning rate
  std::uint64_t seed = 1;      // weights, batch order, noise: same seed + threads = same run
  int threads = 1;             // torch intra-op threads (1 is fastest here, see docs)
  double time_budget_min = 0;  // stop (with a checkpoint) after this many minutes; 0 = none
  int patience = 10;           // early stop after this many epochs without a better
                               // validation reconstruction (classifier: validation loss); 0 = off
  std::int64_t max_steps = 0;  // stop after this many steps in all (0 = none); for tests
  // A lower learning rate late in training (beyond the paper): from `lr_late_at` of the run
  // on, Adam runs at lr * lr_late (LateFactor). 1 = off (the paper). The transfer preset uses
  // 0.3 from 0.6.
  double lr_late = 1.0;
  double lr_late_at = 0.6;
  // At the end of training, a kind that transfers chooses its transfer mode (plain decode or
  // residual) and strength on validation pairs, judged by two small classifiers trained then on
  // real training windows only, and stores them in the run (RunMeta::transfer). Off: the run
  // keeps decode at strength 1.
  bool select_transfer = false;
  // The modes that choice compares on whole clips: "both" (decode and residual), "decode" or
  // "residual". adain's transfer preset: "decode". On Bandai the residual transfer did "both"
  // better than the decode for 2 of 3 adain runs by the positions70 judges, which read the
  // features the residual copies from the content clip, and worse for all 3 by the euler70
  // judges, which read the written file's joint angles (docs/RESULTS.md).
  std::string select_modes = "both";
  // That choice's candidates take the style's tempo (style::TempoFactor): each validation content
  // clip is retimed first, and the recipe stores `tempo`, so that `mocap transfer RUN` retimes
  // too. adain's transfer preset: on. On Bandai's validation split the euler70 judges kept the
  // activity 0.93x instead of 0.88x with it, and our positions70 ones 0.87x instead of 0.85x
  // (docs/RESULTS.md).
  // Needs a run with heads and its cells' lengths; others choose without it.
  bool select_tempo = false;
  // The rows of an epoch: "none" (every window once, shuffled; the paper) or "cells" (each
  // (content, style) cell of the labels the same share, BalancedOrder in style/data.h), so a
  // cell of short clips, such as Bandai's lively raises, weighs as much as one of long waves.
  std::string balance = "none";
  void Validate() const;  // throws mocap::UsageError
  // The factor on lr after `seconds` of training at global step `step`, for a run that ends by
  // count at `last_step` (its epochs' steps, or max_steps when fewer): lr_late once the share
  // of the run done reaches lr_late_at, else 1. That share is the larger of the time budget's
  // share used (with a budget) and step / last_step, because the run ends at whichever comes
  // first: a run that finishes its epochs before its budget (a fast machine) still gets its
  // late drop.
  double LateFactor(double seconds, std::int64_t step, std::int64_t last_step) const;
};

// One mode and strength as the choice of a run's transfer saw it (TransferRecipe::candidates).
struct TransferCandidate {
  std::string mode;
  double strength = 1;
  double style_hit = 0, content_kept = 0;  // the judges' hit rates on the transfers
  double activity_kept = NAN;              // the kinematic reading kept (whole clips only)
  double skating_ratio = NAN;              // foot skating: result / content (whole clips only)
  // What the choice maximized: on clips, the share of pairs that take the style and keep the
  // activity by both judges and the kinematic reading at once; on windows, min(style hit /
  // the style judge's true accuracy, content kept / the content judge's).
  double score = 0;
};

// How a run transfers by default (`mocap transfer RUN`, TransferClip with the run's options):
// chosen at the end of training on validation pairs when TrainOptions::select_transfer is on,
// else decode at strength 1.
struct TransferRecipe {
  std::string mode = "decode";  // "decode" (the paper's) or "residual" (ResidualTransfer)
  double strength = 1.0;
  // With the style's tempo (ClipTransferOptions::tempo): the content clip is retimed first.
  bool tempo = false;
  bool chosen = false;  // chosen on the validation split (else the defaults above)
  // What it was chosen on: "clips" (whole validation clips through TransferClip, as written,
  // the path `mocap transfer` takes) or "windows" (validation windows: a windows folder without
  // provenance, or a run chosen before the whole-clip choice).
  std::string basis = "windows";
  // What the choice saw: the judges' accuracy on true validation windows (clips) and the chosen
  // candidate's hit rates on transferred ones (style: the partner's; content: the source's).
  double judge_style_true = 0, judge_content_true = 0;
  double style_hit = 0, content_kept = 0;
  double activity_kept = NAN, skating_ratio = NAN;  // the chosen candidate's (clips only)
  std::int64_t pairs = 0;
  std::vector<TransferCandidate> candidates;  // every candidate tried, in order
};
// A recipe as the run's meta.json keeps it ("transfer"): a JSON object, null where a figure was
// not measured. `mocap train --json` and `mocap tune --json` print the same object.
std::string TransferRecipeJson(const TransferRecipe& recipe);

// Named sets of defaults for a kind, applied before the user's own flags:
// "paper"    the paper's settings (the struct defaults above), for the paper's tables;
// "transfer" the project's best transfer recipe for the kind (docs/models.md): for Model2 the
//            cycle, a content head, the residual cycle, code 16, style adversary 0.1 and a
//            late learning-rate drop; for adain its own sizes; both choose the transfer
//            strength on the validation split. The default of `mocap train`.
// Throws mocap::UsageError for an unknown preset or "paper" for a kind not in the paper.
void ApplyPreset(const std::string& preset, ModelOptions* model, TrainOptions* train);

}  // namespace style
