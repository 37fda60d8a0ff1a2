// The paper's evaluation (docs/spec.md section 5) of trained models on a windows folder.
//
// Per model: the Parzen log-likelihood of test windows under windows generated from the prior
// (Table 1a), G2T / T2G nearest-neighbour distances (Table 1b), style accuracy of a style
// classifier on transferred windows (Table 2), content accuracy of the transferred windows with
// a content classifier, and the reconstruction error of the test split.
//
// Units: the likelihood and the distances are computed on windows normalized with the windows
// folder's statistics (training split), so the spec's width grid logspace(-1, 0, 10) means the
// same on every layout; the reconstruction error is a mean squared error in physical units (the
// windows folder's). Frames: the likelihood keeps every `likelihood_every`-th frame (spec: 20
// for 200-frame windows, i.e. 10 frames; 0 picks max(1, T / 10), which is 20 for T = 200 and 6
// for T = 60), the distances every `distance_every`-th frame (spec: 10).
//
// Transfer: test window i takes the style of test window TransferPartners(styles, seed)[i], a
// window of another style; Model2 decodes with that partner's own style code, Model1 with the
// partner's label. The target label is the partner's style; the content label stays window
// i's. SVAE and SAAE have no transfer: their "generated" set for G2T / T2G is the prior sample
// and their transfer scores are absent (NaN). Test windows with an unknown label (-1) are
// left out of everything. Everything is deterministic in the seed (and the thread count does
// not change the metrics).
//
// Beyond the paper: the classifiers on the reconstructed test windows (what the autoencoder
// keeps, the ceiling of a plain transfer), the residual transfer as a second row per model
// (EvalOptions::residual), a transfer strength, and a fitted prior for every model.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "style/data.h"
#include "style/metrics.h"

namespace style {

// Whole clips (beyond the paper): what a user of `mocap transfer` meets. The split's clips are
// rebuilt from its windows (provenance.npy: clip and start frame; frames a clip's last window
// does not reach are not part of it). Pairs: a content clip (each clip in turn, shuffled) and a
// style clip of another style, drawn with the seed; every other pair (the even ones) also has
// another activity. Each pair goes through TransferClip, the function `mocap transfer` calls,
// with the run's stored mode and strength unless EvalOptions says otherwise; Model1 transfers to
// the style clip's label. A result is judged as written: positions70 decoded to the skeleton
// with the feet pinned (the BVH `mocap transfer` writes) and read back as features the way a file
// is read (BvhToFeatures: its retargeting puts the floor found from the feet at y = 0); a clip is
// judged by the classifiers on its windows every T/2 frames: the class of the highest mean
// probability (the true clips, the reference, as they are). Foot skating (mocap::FootSkating,
// 5 cm / 0.75 m/s) is measured on the written motion, for the result and for the content clip
// through the same writer.
struct ClipPairResult {
  int content_clip = 0, style_clip = 0;  // indices into the manifest's "clips"
  std::string content_file, style_file;
  int content = -1, content_style = -1, target_style = -1;  // labels
  int predicted_style = -1, predicted_content = -1;         // of the result
  double p_target_style = 0, p_content = 0;                 // the classifiers' mean probabilities
  bool style_hit = false, content_kept = false;
  double skate_content = NAN, skate_result = NAN;  // shares of contact frame pairs
  // The kinematic reading (mocap/activity.h: speed, turn, hands up, swings; no learned model)
  // of the content clip and of the result, both as written; positions70 only, else "".
  std::string activity_content, activity_result;
  bool activity_kept = false;
  double tempo = 1.0;  // the style's tempo the content clip was retimed by (clip_tempo), else 1
};
struct ClipEvaluation {
  bool done = false;
  std::int64_t clips = 0;  // labelled clips of the split
  std::int64_t pairs = 0;
  std::string mode = "decode";  // the transfer used
  double strength = 1.0;
  bool posture = false;       // with the cells' posture (ClipTransferOptions::posture)
  bool tempo = false;         // with the style's tempo (ClipTransferOptions::tempo)
  double style_hit = NAN;     // share of pairs read as the style clip's style
  double content_kept = NAN;  // share read as the content clip's activity
  double both = NAN;
  // By the kinematic reading instead of the content classifier: the share of pairs whose result
  // reads as its content clip does, and of those also read as the target style.
  double activity_kept = NAN;
  double both_activity = NAN;
  double skate_content = NAN, skate_result = NAN;  // mean skating shares over the pairs
  std::vector<ClipPairResult> results;             // per pair, in pair order
  std::vector<int> worst;                          // up to 10 pairs, lowest p_target + p_content
};

struct EvalOptions {
  std::string split = "test";  // the split evaluated: "test" or "val"; default "test"
  int n_generate = 1000;       // windows generated from the prior; default 1000
  int n_test = 1000;           // test windows scored by the likelihood (evenly spaced subset
                               // when the split has more); default 1000
  std::uint64_t seed = 1;      // generation, style draws and transfer pairs; default 1
  int likelihood_every = 0;    // frame step for the likelihood; 0 = max(1, T / 10); default 0
  int distance_every = 10;     // frame step for G2T / T2G; default 10
  ComputeOptions compute;      // threads and blocks of the metrics
  // Also score every Model1 / Model2 with the residual transfer (ResidualTransfer, model.h), as
  // a second entry named NAME+residual with the same pairs, likelihood and reconstruction.
  bool residual = false;
  // The share of the style change the transfers apply (ClipTransferOptions::strength): plain
  // rows own + strength * (transfer - own), residual rows x + strength * (transfer - own).
  double strength = 1.0;
  // The plain rows use each run's stored transfer mode and strength (ModelInfo::transfer)
  // instead of the decode at `strength`; with `residual` no second row is added for a run
  // whose stored mode is already the residual.
  bool run_transfer = false;
  // What the likelihood's windows are generated from: "model" (each model's own: SVAE's fitted
  // Gaussian, N(0, I) for the others, as the paper) or "fitted" (a Gaussian fitted to the
  // training split's content codes for every model, Model::FitCodeGaussian).
  std::string prior = "model";
  // Whole-clip rows (ClipEvaluation): this many pairs (0 = none); the transfer "run" (the run's
  // stored mode and strength), "decode" or "residual"; and a strength (NaN: the run's, or 1).
  int clip_pairs = 200;
  std::string clip_mode = "run";
  double clip_strength = NAN;
  // The whole clips' transfer with the cells' posture (ClipTransferOptions::posture).
  bool clip_posture = false;
  // ... and with the style's tempo (ClipTransferOptions::tempo): each content clip retimed by
  // TempoFactor (RetimePositions70) before TransferClip, judged at its new length. "run" (the
  // run's stored choice, as for the mode), "on" or "off".
  std::string clip_tempo = "run";
  // Called with a one-line description of each stage (for a progress display). May be empty.
  std::function<void(const std::string&)> progress;
  void Validate() const;  // throws mocap::UsageError
};

struct ModelEvaluation {
  std::string run;     // as given
  std::string name;    // the run folder's name
  std::string kind;    // "svae", "saae", "model1", "model2"
  int style_code = 0;  // Model2's style code size, else 0
  int epochs = 0;
  std::int64_t steps = 0;
  ParzenResult parzen;                    // Table 1a
  GenerationDistances distances;          // Table 1b
  bool transfers = false;                 // Model1 / Model2
  bool residual = false;                  // transfer scores are the residual transfer's
  double strength = 1.0;                  // the strength the transfer scores used
  ClassificationReport style_transfer;    // style classifier on transferred windows vs target
  ClassificationReport content_transfer;  // content classifier on transferred windows
  double style_accuracy_transfer = NAN;   // style_transfer.accuracy, NaN without transfer
  double content_accuracy_transfer = NAN;
  double reconstruction_mse = 0.0;  // test split, physical units
  // The classifiers on the reconstructed test windows (own style): what the autoencoder keeps
  // at all, the ceiling for a transfer's content accuracy.
  double style_accuracy_reconstruction = NAN;
  double content_accuracy_reconstruction = NAN;
  ClipEvaluation clips;  // whole clips, through TransferClip (kinds that transfer)
};

struct Evaluation {
  std::string data_dir, layout, split;
  double fps = 0;
  int window = 0, stride = 0, dims = 0;
  std::int64_t test_windows = 0;   // labelled windows of the split
  std::int64_t truth_windows = 0;  // validation + test, the G2T / T2G reference set
  std::int64_t parzen_test = 0;    // windows scored by the likelihood
  int n_generate = 0;
  int likelihood_every = 0, distance_every = 0;
  std::uint64_t seed = 1;
  double strength = 1.0;        // EvalOptions::strength
  std::string prior = "model";  // EvalOptions::prior
  std::vector<std::string> style_names, content_names;
  std::string style_classifier, content_classifier;  // run paths
  ClassificationReport style_true;                   // style classifier on the true windows
  ClassificationReport content_true;                 // content classifier on the true windows
  // The classifiers on the split's true whole clips (clip-level accuracy), the whole-clip
  // rows' reference; NaN without clip rows.
  std::int64_t clips = 0;
  double style_true_clips = NAN, content_true_clips = NAN;
  std::vector<ModelEvaluation> models;
};

// Loads each run and both classifiers and evaluates them on `data`. Throws mocap::Error for a
// run whose layout, window length or dims differ from the data's, a style-aware run or a
// classifier whose label names differ, a classifier run that is not a classifier of the right
// target (style / content), a model run that is a classifier, or missing files; and
// mocap::UsageError for bad options or a split with fewer than two styles.
Evaluation Evaluate(const WindowsData& data, const std::vector<std::string>& runs,
                    const std::string& style_classifier, const std::string& content_classifier,
                    const EvalOptions& options = {});

// The report as JSON (non-finite numbers are null) and as a Markdown page.
std::string EvaluationJson(const Evaluation& evaluation);
std::string EvaluationMarkdown(const Evaluation& evaluation);
// A plain-text table, one row per model (for a terminal).
std::string EvaluationTable(const Evaluation& evaluation);
// OUT_DIR/eval.json, eval.md, style_confusion_true.png, content_confusion_true.png and per model
// <name>_style_confusion.png, <name>_content_confusion.png, <name>_style_accuracy.png (per-style
// accuracy, true windows vs transferred). Creates OUT_DIR. Returns the files written.
std::vector<std::string> WriteEvaluation(const std::string& out_dir, const Evaluation& evaluation);

}  // namespace style
