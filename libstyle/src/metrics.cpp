// Evaluation metrics: block-wise distances on Eigen SGEMM, Parzen log-likelihood with a running
// log-sum-exp, nearest neighbours both ways, classification scores and transfer pairing (the
// confusion and bar charts are in plot.cpp).
#include "style/metrics.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "mocap/error.h"
#include "mocap/parallel.h"
#include "mocap/random.h"

namespace style {
namespace {

using Index = Eigen::Index;
constexpr double kPi = 3.14159265358979323846;

using mocap::ParallelFor;
using mocap::ResolveThreads;

Index BlockCount(Index n, Index block) { return (n + block - 1) / block; }

int WorkerCount(int threads, Index tasks) {
  return static_cast<int>(std::max<Index>(1, std::min<Index>(ResolveThreads(threads), tasks)));
}

// Sizes only: non-finite values are caught where the squared row norms are taken (a NaN or an
// infinity makes its row's norm non-finite), which costs no extra pass over the data.
void CheckSamples(const SamplesRef& x, const char* what) {
  if (x.rows() == 0 || x.cols() == 0) {
    throw mocap::UsageError(std::string(what) + ": no samples (" + std::to_string(x.rows()) +
                            " x " + std::to_string(x.cols()) + ")");
  }
}

void CheckPair(const SamplesRef& a, const char* a_name, const SamplesRef& b, const char* b_name) {
  CheckSamples(a, a_name);
  CheckSamples(b, b_name);
  if (a.cols() != b.cols()) {
    throw mocap::UsageError(std::string(a_name) + " has " + std::to_string(a.cols()) +
                            " dimensions, " + b_name + " " + std::to_string(b.cols()));
  }
}

// Centers rows [r0, r0 + rows) of x on `mean` into `out` (rows x d) and stores their squared
// norms (accumulated in double). Throws on non-finite values or norms beyond float's comfort.
void CenterRows(const SamplesRef& x, Index r0, Index rows, const Eigen::RowVectorXf& mean,
                const char* what, float* out, float* norms) {
  const Index d = x.cols();
  for (Index i = 0; i < rows; ++i) {
    Eigen::Map<Eigen::RowVectorXf> row(out + i * d, d);
    row = x.row(r0 + i) - mean;
    const double norm = row.cast<double>().squaredNorm();
    if (!(norm < 1e30)) {
      throw mocap::UsageError(std::string(what) + ": non-finite or too large values in row " +
                              std::to_string(r0 + i));
    }
    norms[i] = static_cast<float>(norm);
  }
}

// The reference set centered on its own mean, with squared row norms; queries are centered on
// the same mean block by block. Distances do not change, cancellation in |a|^2+|b|^2-2ab shrinks.
struct Reference {
  Eigen::RowVectorXf mean;
  RowMatrixXf centered;
  Eigen::VectorXf norms;
};

constexpr Index kChunk = 1024;  // rows a task in the linear passes

Reference Center(const SamplesRef& b, const char* what, int threads) {
  const Index n = b.rows(), d = b.cols(), chunks = BlockCount(n, kChunk);
  const int workers = WorkerCount(threads, chunks);
  // Partial sums per chunk, added in chunk order: the mean does not depend on the thread count.
  Eigen::MatrixXd partial(chunks, d);
  ParallelFor(workers, chunks, [&](Index c, int) {
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(d);
    for (Index i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i)
      sum += b.row(i).cast<double>();
    partial.row(c) = sum;
  });
  Reference ref;
  ref.mean = (partial.colwise().sum() / static_cast<double>(n)).cast<float>();
  ref.centered.resize(n, d);
  ref.norms.resize(n);
  ParallelFor(workers, chunks, [&](Index c, int) {
    const Index r0 = c * kChunk, rows = std::min(kChunk, n - r0);
    CenterRows(b, r0, rows, ref.mean, what, ref.centered.row(r0).data(), ref.norms.data() + r0);
  });
  return ref;
}

// One query block: its centered rows and squared norms.
struct QueryBlock {
  RowMatrixXf centered;
  Eigen::VectorXf norms;
};

void LoadQuery(const SamplesRef& a, Index r0, Index rows, const Reference& ref, const char* what,
               QueryBlock* q) {
  q->centered.resize(rows, a.cols());
  q->norms.resize(rows);
  CenterRows(a, r0, rows, ref.mean, what, q->centered.data(), q->norms.data());
}

// Squared distances of the query block to reference rows [c0, c0 + cols), clamped at zero
// (rounding can make |a|^2+|b|^2-2ab slightly negative for near-identical rows).
void SquaredDistances(const QueryBlock& q, const Reference& ref, Index c0, Index cols,
                      RowMatrixXf* d) {
  d->resize(q.centered.rows(), cols);
  d->noalias() = q.centered * ref.centered.middleRows(c0, cols).transpose();
  const auto nb = ref.norms.segment(c0, cols).transpose().array();
  for (Index i = 0; i < d->rows(); ++i) {
    auto row = d->row(i).array();
    row = ((nb + q.norms(i)) - 2.0f * row).max(0.0f);
  }
}

// Sum of floats accumulated in double, four lanes (the compiler vectorizes the widening).
double SumInDouble(const float* x, Index n) {
  double lanes[4] = {0.0, 0.0, 0.0, 0.0};
  Index i = 0;
  for (; i + 4 <= n; i += 4) {
    for (int k = 0; k < 4; ++k) lanes[k] += static_cast<double>(x[i + k]);
  }
  for (; i < n; ++i) lanes[0] += static_cast<double>(x[i]);
  return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
}

}  // namespace

void ComputeOptions::Validate() const {
  if (threads < 0)
    throw mocap::UsageError("threads must be >= 0 (0 = all), got " + std::to_string(threads));
  if (block_rows < 1 || block_cols < 1) {
    throw mocap::UsageError("block sizes must be positive, got " + std::to_string(block_rows) +
                            " x " + std::to_string(block_cols));
  }
}

RowMatrixXf FlattenWindows(const float* windows, std::int64_t count, std::int64_t frames,
                           std::int64_t dims, std::int64_t every) {
  if (count < 1 || frames < 1 || dims < 1 || every < 1) {
    throw mocap::UsageError("FlattenWindows: count, frames, dims and every must be positive");
  }
  if (windows == nullptr) throw mocap::UsageError("FlattenWindows: no data");
  const std::int64_t kept = (frames + every - 1) / every;
  RowMatrixXf out(count, kept * dims);
  for (std::int64_t w = 0; w < count; ++w) {
    for (std::int64_t f = 0; f < kept; ++f) {
      const float* src = windows + (w * frames + f * every) * dims;
      std::memcpy(out.row(w).data() + f * dims, src,
                  static_cast<std::size_t>(dims) * sizeof(float));
    }
  }
  return out;
}

std::vector<double> LogSpace(double lo, double hi, int count) {
  if (count < 1) throw mocap::UsageError("LogSpace: count must be positive");
  std::vector<double> out(static_cast<std::size_t>(count));
  const double step = count > 1 ? (hi - lo) / (count - 1) : 0.0;
  for (int i = 0; i < count; ++i)
    out[i] = std::pow(10.0, i == count - 1 && count > 1 ? hi : lo + i * step);
  return out;
}

// ---- Parzen ----------------------------------------------------------------------------------

Eigen::MatrixXd ParzenLogLikelihoods(const SamplesRef& fit, const SamplesRef& test,
                                     const std::vector<double>& widths,
                                     const ComputeOptions& compute) {
  compute.Validate();
  CheckPair(fit, "Parzen fit set", test, "Parzen test set");
  if (widths.empty()) throw mocap::UsageError("Parzen: no widths");
  for (double s : widths) {
    if (!(s > 0.0) || !std::isfinite(s)) {
      throw mocap::UsageError("Parzen: widths must be positive, got " + std::to_string(s));
    }
  }
  const Index n = fit.rows(), m = test.rows(), d = fit.cols();
  const Index nw = static_cast<Index>(widths.size());
  const Reference ref = Center(fit, "Parzen fit set", compute.threads);

  // log p = -min_d * c - log n - d/2 log(2 pi s^2) + log sum_j exp(-(d_j - min_d) c), c = 1/(2s^2)
  Eigen::VectorXd scale(nw), offset(nw);
  Eigen::VectorXf negative_scale(nw);
  for (Index w = 0; w < nw; ++w) {
    const double s = widths[static_cast<std::size_t>(w)];
    scale(w) = 1.0 / (2.0 * s * s);
    negative_scale(w) = static_cast<float>(-scale(w));
    offset(w) = -std::log(static_cast<double>(n)) -
                0.5 * static_cast<double>(d) * std::log(2.0 * kPi * s * s);
  }

  Eigen::MatrixXd out(m, nw);
  const Index block_rows = compute.block_rows, block_cols = compute.block_cols;
  const Index tasks = BlockCount(m, block_rows);
  ParallelFor(WorkerCount(compute.threads, tasks), tasks, [&](Index task, int) {
    const Index r0 = task * block_rows, rows = std::min(block_rows, m - r0);
    QueryBlock q;
    LoadQuery(test, r0, rows, ref, "Parzen test set", &q);
    Eigen::VectorXf min_d = Eigen::VectorXf::Constant(rows, std::numeric_limits<float>::infinity());
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(rows, nw);
    RowMatrixXf dist;
    Eigen::ArrayXf terms;
    for (Index c0 = 0; c0 < n; c0 += block_cols) {
      const Index cols = std::min(block_cols, n - c0);
      SquaredDistances(q, ref, c0, cols, &dist);
      for (Index i = 0; i < rows; ++i) {
        const auto row = dist.row(i).array().transpose();
        const float block_min = row.minCoeff();
        if (block_min < min_d(i)) {
          // Rescale the sums to the new maximum term; from +inf this multiplies 0 by 0.
          const double shift = static_cast<double>(min_d(i)) - static_cast<double>(block_min);
          for (Index w = 0; w < nw; ++w) sums(i, w) *= std::exp(-shift * scale(w));
          min_d(i) = block_min;
        }
        const float gap = block_min - min_d(i);
        for (Index w = 0; w < nw; ++w) {
          // Every term of this block is below e^-80 of the largest one so far: it would add
          // less than 1e-30 relative (float exp underflows near e^-88 anyway), skip the exps.
          if (gap * -negative_scale(w) > 80.0f) continue;
          terms = ((row - min_d(i)) * negative_scale(w)).exp();  // vectorized float exp
          sums(i, w) += SumInDouble(terms.data(), cols);
        }
      }
    }
    for (Index i = 0; i < rows; ++i) {
      for (Index w = 0; w < nw; ++w) {
        out(r0 + i, w) =
            -static_cast<double>(min_d(i)) * scale(w) + std::log(sums(i, w)) + offset(w);
      }
    }
  });
  return out;
}

void ParzenOptions::Validate() const {
  compute.Validate();
  if (widths.empty()) throw mocap::UsageError("Parzen: no widths");
  if (folds < 2)
    throw mocap::UsageError("Parzen: folds must be >= 2, got " + std::to_string(folds));
}

ParzenCrossValidation SelectParzenWidth(const SamplesRef& generated, const ParzenOptions& options) {
  options.Validate();
  CheckSamples(generated, "Parzen generated set");
  const Index n = generated.rows(), d = generated.cols();
  const Index folds = options.folds;
  if (n < folds) {
    throw mocap::UsageError("Parzen cross-validation: " + std::to_string(n) +
                            " generated samples for " + std::to_string(folds) + " folds");
  }
  ParzenCrossValidation cv;
  cv.widths = options.widths;
  cv.scores.assign(options.widths.size(), 0.0);
  Index start = 0;
  for (Index f = 0; f < folds; ++f) {
    const Index size = n / folds + (f < n % folds ? 1 : 0);
    RowMatrixXf train(n - size, d);
    train.topRows(start) = generated.topRows(start);
    train.bottomRows(n - start - size) = generated.bottomRows(n - start - size);
    const Eigen::MatrixXd ll = ParzenLogLikelihoods(train, generated.middleRows(start, size),
                                                    options.widths, options.compute);
    const Eigen::RowVectorXd totals = ll.colwise().sum();
    for (std::size_t w = 0; w < cv.scores.size(); ++w) {
      cv.scores[w] += totals(static_cast<Index>(w)) / static_cast<double>(folds);
    }
    start += size;
  }
  cv.best = 0;
  for (std::size_t w = 1; w < cv.scores.size(); ++w) {
    if (cv.scores[w] > cv.scores[cv.best]) cv.best = w;
  }
  cv.width = cv.widths[cv.best];
  return cv;
}

ParzenResult ParzenEvaluate(const SamplesRef& generated, const SamplesRef& test,
                            const ParzenOptions& options) {
  ParzenResult result;
  result.cross_validation = SelectParzenWidth(generated, options);
  result.width = result.cross_validation.width;
  const Eigen::MatrixXd ll = ParzenLogLikelihoods(generated, test, {result.width}, options.compute);
  result.log_likelihoods.assign(ll.data(), ll.data() + ll.rows());
  result.mean = ll.col(0).mean();
  result.stddev = std::sqrt((ll.col(0).array() - result.mean).square().mean());
  return result;
}

// ---- Nearest neighbours ----------------------------------------------------------------------

NearestNeighbours NearestBothWays(const SamplesRef& a, const SamplesRef& b,
                                  const ComputeOptions& compute) {
  compute.Validate();
  CheckPair(a, "first set", b, "second set");
  const Index na = a.rows(), nb = b.rows();
  const Reference ref = Center(b, "second set", compute.threads);
  const Index block_rows = compute.block_rows, block_cols = compute.block_cols;
  const Index tasks = BlockCount(na, block_rows);
  const int workers = WorkerCount(compute.threads, tasks);

  NearestNeighbours out;
  out.a_nearest.assign(static_cast<std::size_t>(na), -1);
  out.b_nearest.assign(static_cast<std::size_t>(nb), -1);
  std::vector<float> a_min(static_cast<std::size_t>(na));
  // Per worker: the best row of A seen so far for every row of B.
  std::vector<std::vector<float>> col_min(
      static_cast<std::size_t>(workers),
      std::vector<float>(static_cast<std::size_t>(nb), std::numeric_limits<float>::infinity()));
  std::vector<std::vector<std::int64_t>> col_arg(
      static_cast<std::size_t>(workers),
      std::vector<std::int64_t>(static_cast<std::size_t>(nb), -1));

  ParallelFor(workers, tasks, [&](Index task, int worker) {
    const Index r0 = task * block_rows, rows = std::min(block_rows, na - r0);
    QueryBlock q;
    LoadQuery(a, r0, rows, ref, "first set", &q);
    std::vector<float> row_min(static_cast<std::size_t>(rows),
                               std::numeric_limits<float>::infinity());
    std::vector<std::int64_t> row_arg(static_cast<std::size_t>(rows), -1);
    float* cmin = col_min[static_cast<std::size_t>(worker)].data();
    std::int64_t* carg = col_arg[static_cast<std::size_t>(worker)].data();
    RowMatrixXf dist;
    for (Index c0 = 0; c0 < nb; c0 += block_cols) {
      const Index cols = std::min(block_cols, nb - c0);
      SquaredDistances(q, ref, c0, cols, &dist);
      for (Index i = 0; i < rows; ++i) {
        const float* row = dist.row(i).data();
        float best = row_min[static_cast<std::size_t>(i)];
        std::int64_t arg = row_arg[static_cast<std::size_t>(i)];
        const std::int64_t ai = r0 + i;
        for (Index j = 0; j < cols; ++j) {
          const float v = row[j];
          if (v < best || arg < 0) {
            best = v;
            arg = c0 + j;
          }
          if (v < cmin[c0 + j] || carg[c0 + j] < 0) {
            cmin[c0 + j] = v;
            carg[c0 + j] = ai;
          }
        }
        row_min[static_cast<std::size_t>(i)] = best;
        row_arg[static_cast<std::size_t>(i)] = arg;
      }
    }
    for (Index i = 0; i < rows; ++i) {
      a_min[static_cast<std::size_t>(r0 + i)] = row_min[static_cast<std::size_t>(i)];
      out.a_nearest[static_cast<std::size_t>(r0 + i)] = row_arg[static_cast<std::size_t>(i)];
    }
  });
  // Merge the workers' column minima; ties go to the lower row index, whoever found it.
  for (Index j = 0; j < nb; ++j) {
    float best = std::numeric_limits<float>::infinity();
    std::int64_t arg = -1;
    for (int w = 0; w < workers; ++w) {
      const float v = col_min[static_cast<std::size_t>(w)][static_cast<std::size_t>(j)];
      const std::int64_t k = col_arg[static_cast<std::size_t>(w)][static_cast<std::size_t>(j)];
      if (k < 0) continue;
      if (arg < 0 || v < best || (v == best && k < arg)) {
        best = v;
        arg = k;
      }
    }
    out.b_nearest[static_cast<std::size_t>(j)] = arg;
  }
  // Exact distances to the rows found.
  out.a_to_b.resize(na);
  out.b_to_a.resize(nb);
  const Index chunk = kChunk;
  const Index a_chunks = BlockCount(na, chunk), b_chunks = BlockCount(nb, chunk);
  ParallelFor(WorkerCount(compute.threads, a_chunks + b_chunks), a_chunks + b_chunks,
              [&](Index task, int) {
                const bool first = task < a_chunks;
                const Index c = first ? task : task - a_chunks;
                const Index count = first ? na : nb;
                for (Index i = c * chunk; i < std::min(count, (c + 1) * chunk); ++i) {
                  if (first) {
                    const Index k = out.a_nearest[static_cast<std::size_t>(i)];
                    out.a_to_b(i) = (a.row(i).cast<double>() - b.row(k).cast<double>()).norm();
                  } else {
                    const Index k = out.b_nearest[static_cast<std::size_t>(i)];
                    out.b_to_a(i) = (b.row(i).cast<double>() - a.row(k).cast<double>()).norm();
                  }
                }
              });
  return out;
}

GenerationDistances G2tT2g(const SamplesRef& generated, const SamplesRef& truth,
                           const ComputeOptions& compute) {
  const NearestNeighbours nn = NearestBothWays(generated, truth, compute);
  return {nn.a_to_b.mean(), nn.b_to_a.mean()};
}

// ---- Classification --------------------------------------------------------------------------

ClassificationReport EvaluateClassification(const std::vector<int>& truth,
                                            const std::vector<int>& predicted, int classes) {
  if (classes < 1) throw mocap::UsageError("classification: classes must be positive");
  if (truth.size() != predicted.size()) {
    throw mocap::UsageError("classification: " + std::to_string(truth.size()) + " labels but " +
                            std::to_string(predicted.size()) + " predictions");
  }
  if (truth.empty()) throw mocap::UsageError("classification: no samples");
  ClassificationReport r;
  r.confusion = Eigen::MatrixXi::Zero(classes, classes);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const int t = truth[i], p = predicted[i];
    if (t < 0 || t >= classes || p < 0 || p >= classes) {
      throw mocap::UsageError("classification: label out of range 0.." +
                              std::to_string(classes - 1) + " at sample " + std::to_string(i) +
                              " (true " + std::to_string(t) + ", predicted " + std::to_string(p) +
                              ")");
    }
    ++r.confusion(t, p);
  }
  r.total = static_cast<std::int64_t>(truth.size());
  r.accuracy = static_cast<double>(r.confusion.trace()) / static_cast<double>(r.total);
  r.support.resize(static_cast<std::size_t>(classes));
  r.per_class_accuracy.resize(static_cast<std::size_t>(classes));
  for (int c = 0; c < classes; ++c) {
    const std::int64_t support = r.confusion.row(c).sum();
    r.support[static_cast<std::size_t>(c)] = support;
    r.per_class_accuracy[static_cast<std::size_t>(c)] =
        support > 0 ? static_cast<double>(r.confusion(c, c)) / static_cast<double>(support)
                    : std::numeric_limits<double>::quiet_NaN();
  }
  return r;
}

// ---- Transfer pairing ------------------------------------------------------------------------

std::vector<std::int64_t> TransferPartners(const std::vector<int>& styles, std::uint64_t seed) {
  int max_style = -1;
  for (std::size_t i = 0; i < styles.size(); ++i) {
    if (styles[i] < 0) {
      throw mocap::UsageError("transfer pairing: negative style label at window " +
                              std::to_string(i));
    }
    max_style = std::max(max_style, styles[i]);
  }
  std::vector<std::vector<std::int64_t>> members(static_cast<std::size_t>(max_style + 1));
  for (std::size_t i = 0; i < styles.size(); ++i) {
    members[static_cast<std::size_t>(styles[i])].push_back(static_cast<std::int64_t>(i));
  }
  std::vector<int> present;  // styles with windows, increasing
  std::vector<int> position(members.size(), -1);
  for (std::size_t s = 0; s < members.size(); ++s) {
    if (!members[s].empty()) {
      position[s] = static_cast<int>(present.size());
      present.push_back(static_cast<int>(s));
    }
  }
  if (present.size() < 2) {
    throw mocap::UsageError("transfer pairing needs windows of at least two styles, got " +
                            std::to_string(present.size()));
  }
  mocap::SplitMix64 rng(seed);
  std::vector<std::int64_t> partners(styles.size());
  for (std::size_t i = 0; i < styles.size(); ++i) {
    const int own = position[static_cast<std::size_t>(styles[i])];
    int pick = static_cast<int>(rng.Below(present.size() - 1));
    if (pick >= own) ++pick;
    const auto& pool = members[static_cast<std::size_t>(present[static_cast<std::size_t>(pick)])];
    partners[i] = pool[static_cast<std::size_t>(rng.Below(pool.size()))];
  }
  return partners;
}

}  // namespace style
