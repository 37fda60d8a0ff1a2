// Evaluation metrics: Parzen log-likelihood, nearest-neighbour distances (G2T / T2G), style and
// content classification scores with their plots, and the seeded pairing used for transfer.
//
// Layout: a set of samples is a row-major float matrix, one sample a row (n x d); windows
// (N x T x 70 floats, C order, as the windows .npy holds them) become such a matrix with
// FlattenWindows, which keeps every k-th frame (spec section 5: k = 20 for the likelihood,
// k = 10 for G2T / T2G). Units are those of the features (normalized, unitless for the models'
// windows). Distances are Euclidean; log-likelihoods are natural logarithms of densities in the
// flattened space.
//
// Computation: squared distances come in blocks of query rows x reference rows as
// |a|^2 + |b|^2 - 2 a.b with one Eigen SGEMM a block, on data centered on the reference set's
// mean (fewer digits lost to cancellation). Log-sum-exp is kept in double with a running
// maximum, so a test point far from every generated point has a finite (very negative)
// log-likelihood, never -inf. Work is split over query blocks among `threads` threads; each
// query row is always computed the same way, so results do not depend on the thread count.
// Nothing here uses torch: the evaluator feeds it the model outputs.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "mocap/render.h"

namespace style {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// Any row-major float matrix with contiguous rows (a RowMatrixXf, or an Eigen::Map of a buffer).
using SamplesRef = Eigen::Ref<const RowMatrixXf>;

struct ComputeOptions {
  int threads = 0;        // worker threads; 0 = all hardware threads; default 0
  int block_rows = 256;   // query rows a block; default 256
  int block_cols = 2048;  // reference rows a block; default 2048
  void Validate() const;  // throws mocap::UsageError
};

// Keeps frames 0, every, 2 every, ... (numpy's x[:, ::every, :], i.e. ceil(frames / every)
// frames) of `count` windows of `frames` x `dims` floats and flattens each window frame after
// frame into one row. Throws mocap::UsageError on non-positive sizes.
RowMatrixXf FlattenWindows(const float* windows, std::int64_t count, std::int64_t frames,
                           std::int64_t dims, std::int64_t every);

// numpy.logspace(lo, hi, count): 10^x for x evenly spaced over [lo, hi], both ends included.
std::vector<double> LogSpace(double lo, double hi, int count);

// ---- Parzen window (Gaussian kernel density) -----------------------------------------------

// log p(t) = logsumexp_i(-|t - g_i|^2 / (2 s^2)) - log n - d/2 log(2 pi s^2) for every row t of
// `test` under the Parzen window fitted on the rows g_i of `fit`, for each width s: an
// m x widths.size() matrix. Throws mocap::UsageError on empty or mismatched inputs, non-finite
// values or a width that is not positive.
Eigen::MatrixXd ParzenLogLikelihoods(const SamplesRef& fit, const SamplesRef& test,
                                     const std::vector<double>& widths,
                                     const ComputeOptions& compute = {});

struct ParzenOptions {
  std::vector<double> widths = LogSpace(-1.0, 0.0, 10);  // default numpy.logspace(-1, 0, 10)
  int folds = 3;                                         // default 3
  ComputeOptions compute;
  void Validate() const;  // throws mocap::UsageError
};

// The width search, as scikit-learn's GridSearchCV(KernelDensity(), {"bandwidth": widths},
// cv=folds) does it on the generated set: unshuffled contiguous folds (KFold: the first
// n % folds folds have one row more), fit on the other folds, score = total log-likelihood of
// the held-out fold, averaged over folds; the first width with the highest score wins.
struct ParzenCrossValidation {
  std::vector<double> widths;
  std::vector<double> scores;  // per width: mean over folds of the held-out total log-likelihood
  std::size_t best = 0;        // index into widths
  double width = 0.0;          // widths[best]
};
ParzenCrossValidation SelectParzenWidth(const SamplesRef& generated,
                                        const ParzenOptions& options = {});

struct ParzenResult {
  double width = 0.0;                   // the chosen width
  double mean = 0.0;                    // mean log-likelihood of the test rows
  double stddev = 0.0;                  // their standard deviation (population, numpy.std)
  std::vector<double> log_likelihoods;  // per test row
  ParzenCrossValidation cross_validation;
};
// Table 1a: width by SelectParzenWidth on `generated`, then the Parzen window fitted on all of
// `generated` scores every row of `test`.
ParzenResult ParzenEvaluate(const SamplesRef& generated, const SamplesRef& test,
                            const ParzenOptions& options = {});

// ---- Nearest neighbours (G2T / T2G) --------------------------------------------------------

// Both directions in one pass over the distance blocks. The nearest row is found on the float
// distances (ties: the lowest index); the distance reported for it is then recomputed exactly in
// double from the inputs, so it is exact for the row found, and that row is the true nearest
// one unless two candidates lie within float rounding of each other.
struct NearestNeighbours {
  Eigen::VectorXd a_to_b;               // per row of A: distance to its nearest row of B
  std::vector<std::int64_t> a_nearest;  // index of that row of B
  Eigen::VectorXd b_to_a;               // per row of B: distance to its nearest row of A
  std::vector<std::int64_t> b_nearest;  // index of that row of A
};
NearestNeighbours NearestBothWays(const SamplesRef& a, const SamplesRef& b,
                                  const ComputeOptions& compute = {});

struct GenerationDistances {
  double g2t = 0.0;  // mean over generated rows of the distance to the nearest true row
  double t2g = 0.0;  // mean over true rows of the distance to the nearest generated row
};
// Table 1b. `truth` is validation + test windows; for Model1 / Model2 `generated` is the
// style-transferred test windows.
GenerationDistances G2tT2g(const SamplesRef& generated, const SamplesRef& truth,
                           const ComputeOptions& compute = {});

// ---- Classification -------------------------------------------------------------------------

struct ClassificationReport {
  Eigen::MatrixXi confusion;               // classes x classes: row = true, column = predicted
  double accuracy = 0.0;                   // trace / total
  std::vector<double> per_class_accuracy;  // recall of each true class; NaN where support is 0
  std::vector<std::int64_t> support;       // samples of each true class
  std::int64_t total = 0;
};
// Labels are 0 .. classes-1. Throws mocap::UsageError on sizes that differ, no samples, or a
// label out of range.
ClassificationReport EvaluateClassification(const std::vector<int>& truth,
                                            const std::vector<int>& predicted, int classes);

// ---- Plots ----------------------------------------------------------------------------------

struct PlotOptions {
  std::string title;      // drawn on top; default none
  int cell = 40;          // confusion-matrix cell size in pixels; default 40
  int bar = 18;           // width of one bar in pixels; default 18
  int height = 240;       // height of the bar chart's plot area in pixels; default 240
  int text_scale = 2;     // pixel size of the built-in font's dots; default 2
  void Validate() const;  // throws mocap::UsageError
};

// The confusion matrix normalized per true class (row), each cell labelled with its percentage
// (a row without samples is light grey, "-"); class names on the left (true) and below
// (predicted, vertical). Cell colour: ConfusionColor of the row fraction. Throws
// mocap::UsageError when names do not match the matrix.
std::array<std::uint8_t, 3> ConfusionColor(
    double fraction);  // white (0) to RGB 8,48,107 (1), linear

mocap::Image RenderConfusion(const ClassificationReport& report,
                             const std::vector<std::string>& names,
                             const PlotOptions& options = {});
void WriteConfusionPng(const std::string& path, const ClassificationReport& report,
                       const std::vector<std::string>& names, const PlotOptions& options = {});

// A grouped bar chart of values in [0, 1] (accuracies), one group a category, one bar a series
// (for example "true windows" and "transferred"), with a legend, grid lines every 0.2 and each
// value written above its bar. NaN values draw no bar.
struct BarSeries {
  std::string name;
  std::vector<double> values;  // one per category
};
mocap::Image RenderBarChart(const std::vector<std::string>& categories,
                            const std::vector<BarSeries>& series, const PlotOptions& options = {});
void WriteBarChartPng(const std::string& path, const std::vector<std::string>& categories,
                      const std::vector<BarSeries>& series, const PlotOptions& options = {});

// ---- Transfer pairing -----------------------------------------------------------------------

// For each window i, a partner window of another style: the target style is drawn uniformly
// among the other styles present, then the partner uniformly among that style's windows, from a
// SplitMix64 stream seeded with `seed` (no std:: distributions, so every platform and every
// model gets the same pairs for the same labels and seed). Throws mocap::UsageError when fewer
// than two styles are present or a label is negative.
std::vector<std::int64_t> TransferPartners(const std::vector<int>& styles, std::uint64_t seed);

}  // namespace style
