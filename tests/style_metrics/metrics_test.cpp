// Evaluation metrics against independent truth: a brute-force double-precision Parzen window
// and nearest-neighbour search written here, closed forms computed by hand, and hand-made
// confusion matrices.
#include "style/metrics.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <set>

#include "mocap/error.h"
#include "mocap/io.h"
#include "support/test_support.h"

namespace {

using style::RowMatrixXf;

RowMatrixXf RandomSamples(int rows, int cols, unsigned seed, float scale = 1.0f,
                          float shift = 0.0f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  RowMatrixXf x(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) x(i, j) = shift + scale * normal(rng);
  }
  return x;
}

// Brute force in double: log of the mean Gaussian kernel, with its own max shift.
double ReferenceParzen(const RowMatrixXf& fit, const Eigen::RowVectorXf& t, double s) {
  const int n = static_cast<int>(fit.rows()), d = static_cast<int>(fit.cols());
  std::vector<double> e(static_cast<std::size_t>(n));
  double top = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    double sq = 0.0;
    for (int k = 0; k < d; ++k) {
      const double diff = static_cast<double>(t(k)) - static_cast<double>(fit(i, k));
      sq += diff * diff;
    }
    e[static_cast<std::size_t>(i)] = -sq / (2.0 * s * s);
    top = std::max(top, e[static_cast<std::size_t>(i)]);
  }
  double sum = 0.0;
  for (double v : e) sum += std::exp(v - top);
  return top + std::log(sum) - std::log(static_cast<double>(n)) -
         0.5 * d * std::log(2.0 * M_PI * s * s);
}

void ExpectRelativeNear(double value, double truth, double rel, const std::string& what) {
  EXPECT_NEAR(value, truth, rel * std::max(1.0, std::abs(truth))) << what;
}

TEST(MetricsLogSpace, MatchesNumpy) {
  // numpy.logspace(-1, 0, 10), printed by numpy with 8 digits.
  const double numpy[] = {0.1,        0.12915497, 0.16681005, 0.21544347, 0.27825594,
                          0.35938137, 0.46415888, 0.59948425, 0.77426368, 1.0};
  const std::vector<double> w = style::LogSpace(-1.0, 0.0, 10);
  ASSERT_EQ(w.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(w[i], numpy[i], 1e-8) << i;
  EXPECT_EQ(w.front(), 0.1);
  EXPECT_EQ(w.back(), 1.0);
}

TEST(MetricsFlatten, KeepsEveryKthFrameInOrder) {
  // 2 windows x 5 frames x 3 dims, value = 100 w + 10 f + k; every 2nd frame: 0, 2, 4.
  std::vector<float> data;
  for (int w = 0; w < 2; ++w)
    for (int f = 0; f < 5; ++f)
      for (int k = 0; k < 3; ++k) data.push_back(static_cast<float>(100 * w + 10 * f + k));
  const RowMatrixXf x = style::FlattenWindows(data.data(), 2, 5, 3, 2);
  ASSERT_EQ(x.rows(), 2);
  ASSERT_EQ(x.cols(), 9);
  const float row1[] = {100, 101, 102, 120, 121, 122, 140, 141, 142};
  for (int j = 0; j < 9; ++j) EXPECT_EQ(x(1, j), row1[j]);
  EXPECT_EQ(x(0, 3), 20.0f);
  // The spec's sizes: 200 frames, every 20th -> 700 numbers; every 10th -> 1400.
  std::vector<float> big(200 * 70, 1.0f);
  EXPECT_EQ(style::FlattenWindows(big.data(), 1, 200, 70, 20).cols(), 700);
  EXPECT_EQ(style::FlattenWindows(big.data(), 1, 200, 70, 10).cols(), 1400);
  EXPECT_EQ(style::FlattenWindows(big.data(), 1, 60, 70, 20).cols(), 210);
  EXPECT_THROW(style::FlattenWindows(big.data(), 1, 200, 70, 0), mocap::UsageError);
}

TEST(MetricsParzen, SinglePointIsAGaussianDensity) {
  // g = (1, 2, 3), t = (1.5, 2, 2), s = 0.5: |t-g|^2 = 1.25, -1.25 / (2 * 0.25) = -2.5,
  // -(3/2) log(2 pi 0.25) = -1.5 log(pi / 2) = -0.67737405793418...
  RowMatrixXf g(1, 3), t(1, 3);
  g << 1, 2, 3;
  t << 1.5f, 2, 2;
  const Eigen::MatrixXd ll = style::ParzenLogLikelihoods(g, t, {0.5});
  EXPECT_NEAR(ll(0, 0), -3.1773740579341823, 1e-6);
}

TEST(MetricsParzen, MatchesBruteForce) {
  const RowMatrixXf fit = RandomSamples(53, 7, 1);
  const RowMatrixXf test = RandomSamples(31, 7, 2, 1.2f, 0.3f);
  const std::vector<double> widths = {0.1, 0.3, 1.0, 2.5};
  style::ComputeOptions small;
  small.block_rows = 7;  // several blocks with ragged tails both ways
  small.block_cols = 11;
  small.threads = 3;
  for (const auto& compute : {style::ComputeOptions{}, small}) {
    const Eigen::MatrixXd ll = style::ParzenLogLikelihoods(fit, test, widths, compute);
    ASSERT_EQ(ll.rows(), 31);
    ASSERT_EQ(ll.cols(), 4);
    for (int i = 0; i < 31; ++i) {
      for (int w = 0; w < 4; ++w) {
        ExpectRelativeNear(ll(i, w), ReferenceParzen(fit, test.row(i), widths[w]), 1e-5,
                           "row " + std::to_string(i) + " width " + std::to_string(widths[w]));
      }
    }
  }
}

TEST(MetricsParzen, IndependentOfThreadsAndBlocks) {
  const RowMatrixXf fit = RandomSamples(300, 40, 3);
  const RowMatrixXf test = RandomSamples(257, 40, 4);
  const std::vector<double> widths = style::LogSpace(-1, 0, 10);
  style::ComputeOptions one;
  one.threads = 1;
  one.block_rows = 32;  // 9 query blocks to share out
  one.block_cols = 100;
  const Eigen::MatrixXd base = style::ParzenLogLikelihoods(fit, test, widths, one);
  for (int threads : {2, 3, 8}) {
    style::ComputeOptions c = one;
    c.threads = threads;
    EXPECT_TRUE((style::ParzenLogLikelihoods(fit, test, widths, c).array() == base.array()).all())
        << threads << " threads differ bitwise from 1";
  }
  for (int rows : {1, 16, 1000}) {
    for (int cols : {5, 64, 4096}) {
      style::ComputeOptions c;
      c.block_rows = rows;
      c.block_cols = cols;
      c.threads = 2;
      const Eigen::MatrixXd ll = style::ParzenLogLikelihoods(fit, test, widths, c);
      EXPECT_LT(((ll - base).array().abs() / base.array().abs().max(1.0)).maxCoeff(), 1e-6)
          << "blocks " << rows << " x " << cols;
    }
  }
}

TEST(MetricsParzen, FarPointsStayFinite) {
  // A test point 400 units from the generated points: with s = 0.1 every kernel value is
  // exp(-8e6), zero in double; log-sum-exp must still give the right finite value.
  RowMatrixXf fit(2, 2), test(1, 2);
  fit << 0, 0, 0.5f, 0;
  test << 400, 0;
  const Eigen::MatrixXd ll = style::ParzenLogLikelihoods(fit, test, {0.1, 1.0});
  for (int w = 0; w < 2; ++w) {
    const double s = w == 0 ? 0.1 : 1.0;
    ASSERT_TRUE(std::isfinite(ll(0, w)));
    // Hand form: two distances 400 and 399.5; factor out the nearer.
    const double a = -399.5 * 399.5 / (2 * s * s), b = -400.0 * 400.0 / (2 * s * s);
    const double truth =
        a + std::log1p(std::exp(b - a)) - std::log(2.0) - std::log(2 * M_PI * s * s);
    ExpectRelativeNear(ll(0, w), truth, 1e-6, "width " + std::to_string(s));
  }
  EXPECT_LT(ll(0, 0), -7.9e6);
}

TEST(MetricsParzen, CrossValidationPicksTheObviousWidth) {
  // 20 clusters far apart (10 e_k in 20 dimensions), each an equilateral triangle of side r in
  // dims 0 and 1 with vertex j in fold j (rows 20 j + k, KFold's contiguous folds). A held-out
  // point then has exactly two training points at distance r and the rest far away, so its
  // log-likelihood is log 2 - log 40 - r^2 / (2 s^2) - (d / 2) log(2 pi s^2), highest at
  // s = r / sqrt(d). Choose r so that this is the 7th grid width.
  const int d = 20, clusters = 20;
  const std::vector<double> grid = style::LogSpace(-1, 0, 10);
  const double target = grid[6];
  const double r = target * std::sqrt(static_cast<double>(d));
  RowMatrixXf g = RowMatrixXf::Zero(3 * clusters, d);
  for (int j = 0; j < 3; ++j) {
    const double angle = M_PI / 2 + j * 2 * M_PI / 3;
    for (int k = 0; k < clusters; ++k) {
      auto row = g.row(20 * j + k);
      row(k) += 10.0f;
      row(0) += static_cast<float>(r / std::sqrt(3.0) * std::cos(angle));
      row(1) += static_cast<float>(r / std::sqrt(3.0) * std::sin(angle));
    }
  }
  const style::ParzenCrossValidation cv = style::SelectParzenWidth(g);
  EXPECT_EQ(cv.best, 6u);
  EXPECT_EQ(cv.width, target);
  for (std::size_t w = 0; w < grid.size(); ++w) {
    const double s = grid[w];
    const double per_point =
        std::log(2.0) - std::log(40.0) - r * r / (2 * s * s) - 0.5 * d * std::log(2 * M_PI * s * s);
    ExpectRelativeNear(cv.scores[w], clusters * per_point, 1e-4, "width " + std::to_string(s));
  }
  // And the evaluation uses that width on the whole generated set.
  const style::ParzenResult result = style::ParzenEvaluate(g, g.topRows(5));
  EXPECT_EQ(result.width, target);
  EXPECT_EQ(result.log_likelihoods.size(), 5u);
}

TEST(MetricsParzen, MeanAndPopulationStd) {
  const RowMatrixXf g = RandomSamples(60, 5, 5);
  const RowMatrixXf t = RandomSamples(40, 5, 6);
  const style::ParzenResult r = style::ParzenEvaluate(g, t);
  double mean = 0.0;
  for (int i = 0; i < 40; ++i) mean += ReferenceParzen(g, t.row(i), r.width) / 40.0;
  double var = 0.0;
  for (int i = 0; i < 40; ++i)
    var += std::pow(ReferenceParzen(g, t.row(i), r.width) - mean, 2) / 40.0;
  ExpectRelativeNear(r.mean, mean, 1e-5, "mean");
  EXPECT_NEAR(r.stddev, std::sqrt(var), 1e-4 * std::sqrt(var));
}

TEST(MetricsParzen, RejectsBadInput) {
  const RowMatrixXf a = RandomSamples(10, 4, 7), b = RandomSamples(10, 5, 8);
  EXPECT_THROW(style::ParzenLogLikelihoods(a, b, {0.5}), mocap::UsageError);
  EXPECT_THROW(style::ParzenLogLikelihoods(a, a, {0.0}), mocap::UsageError);
  EXPECT_THROW(style::ParzenLogLikelihoods(a, a, {}), mocap::UsageError);
  RowMatrixXf bad = a;
  bad(3, 2) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(style::ParzenLogLikelihoods(a, bad, {0.5}), mocap::UsageError);
  EXPECT_THROW(style::SelectParzenWidth(a.topRows(2)), mocap::UsageError);  // 2 rows, 3 folds
  style::ComputeOptions c;
  c.block_rows = 0;
  EXPECT_THROW(style::ParzenLogLikelihoods(a, a, {0.5}, c), mocap::UsageError);
}

TEST(MetricsNearest, MatchesBruteForceBothWays) {
  const RowMatrixXf a = RandomSamples(203, 16, 9);
  const RowMatrixXf b = RandomSamples(151, 16, 10, 1.0f, 0.2f);
  style::ComputeOptions c;
  c.block_rows = 17;
  c.block_cols = 23;
  c.threads = 3;
  const style::NearestNeighbours nn = style::NearestBothWays(a, b, c);
  auto brute = [](const RowMatrixXf& x, const RowMatrixXf& y, int i, std::int64_t* arg) {
    double best = std::numeric_limits<double>::infinity();
    for (int j = 0; j < y.rows(); ++j) {
      const double dist = (x.row(i).cast<double>() - y.row(j).cast<double>()).norm();
      if (dist < best) {
        best = dist;
        *arg = j;
      }
    }
    return best;
  };
  double g2t = 0.0, t2g = 0.0;
  for (int i = 0; i < a.rows(); ++i) {
    std::int64_t arg = -1;
    const double truth = brute(a, b, i, &arg);
    EXPECT_EQ(nn.a_nearest[i], arg) << i;
    EXPECT_NEAR(nn.a_to_b(i), truth, 1e-12 * truth) << i;
    g2t += truth / a.rows();
  }
  for (int i = 0; i < b.rows(); ++i) {
    std::int64_t arg = -1;
    const double truth = brute(b, a, i, &arg);
    EXPECT_EQ(nn.b_nearest[i], arg) << i;
    EXPECT_NEAR(nn.b_to_a(i), truth, 1e-12 * truth) << i;
    t2g += truth / b.rows();
  }
  const style::GenerationDistances gd = style::G2tT2g(a, b);
  EXPECT_NEAR(gd.g2t, g2t, 1e-12 * g2t);
  EXPECT_NEAR(gd.t2g, t2g, 1e-12 * t2g);
}

TEST(MetricsNearest, IndependentOfThreadsAndTiesGoLow) {
  // Duplicated rows make exact ties: rows i and 1500 + i of A are row i of B, so B's row i has
  // two nearest rows in A at distance 0, in different query blocks (60 rows, 50 blocks of a few
  // milliseconds each, so that several workers find them). The lowest index must win whatever
  // the thread count.
  const int n = 1500;
  const RowMatrixXf b = RandomSamples(n, 48, 11);
  RowMatrixXf a(2 * n, 48);
  a << b, b;
  style::ComputeOptions one;
  one.threads = 1;
  one.block_rows = 60;
  one.block_cols = 500;
  const style::NearestNeighbours base = style::NearestBothWays(a, b, one);
  for (int i = 0; i < n; ++i) {
    ASSERT_EQ(base.b_nearest[i], i);
    ASSERT_EQ(base.a_nearest[i], i);
    ASSERT_EQ(base.a_nearest[n + i], i);
    ASSERT_EQ(base.a_to_b(i), 0.0);
  }
  for (int threads : {2, 4, 7}) {
    for (int repeat = 0; repeat < 3; ++repeat) {
      style::ComputeOptions c = one;
      c.threads = threads;
      const style::NearestNeighbours nn = style::NearestBothWays(a, b, c);
      ASSERT_EQ(nn.a_nearest, base.a_nearest) << threads << " threads";
      ASSERT_EQ(nn.b_nearest, base.b_nearest) << threads << " threads";
      ASSERT_TRUE((nn.a_to_b.array() == base.a_to_b.array()).all());
      ASSERT_TRUE((nn.b_to_a.array() == base.b_to_a.array()).all());
    }
  }
}

TEST(MetricsClassification, HandMadeConfusion) {
  const std::vector<int> truth = {0, 0, 0, 1, 1, 2};
  const std::vector<int> predicted = {0, 1, 0, 1, 1, 0};
  const style::ClassificationReport r = style::EvaluateClassification(truth, predicted, 4);
  Eigen::MatrixXi expected(4, 4);
  expected << 2, 1, 0, 0,  //
      0, 2, 0, 0,          //
      1, 0, 0, 0,          //
      0, 0, 0, 0;
  EXPECT_EQ(r.confusion, expected);
  EXPECT_DOUBLE_EQ(r.accuracy, 4.0 / 6.0);
  EXPECT_EQ(r.total, 6);
  EXPECT_EQ(r.support, (std::vector<std::int64_t>{3, 2, 1, 0}));
  EXPECT_DOUBLE_EQ(r.per_class_accuracy[0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.per_class_accuracy[1], 1.0);
  EXPECT_DOUBLE_EQ(r.per_class_accuracy[2], 0.0);
  EXPECT_TRUE(std::isnan(r.per_class_accuracy[3]));
  EXPECT_THROW(style::EvaluateClassification({0, 1}, {0}, 2), mocap::UsageError);
  EXPECT_THROW(style::EvaluateClassification({0, 2}, {0, 1}, 2), mocap::UsageError);
  EXPECT_THROW(style::EvaluateClassification({0, 1}, {0, -1}, 2), mocap::UsageError);
  EXPECT_THROW(style::EvaluateClassification({}, {}, 2), mocap::UsageError);
}

TEST(MetricsPairing, OtherStyleDeterministicAndBalanced) {
  // 600 windows over styles {0, 1, 2, 4, 5} (3 absent), unbalanced: style 0 has half of them.
  std::vector<int> styles;
  const int others[] = {1, 2, 4, 5};
  for (int i = 0; i < 600; ++i) styles.push_back(i % 2 == 0 ? 0 : others[(i / 2) % 4]);
  std::set<int> present(styles.begin(), styles.end());
  ASSERT_EQ(present, (std::set<int>{0, 1, 2, 4, 5}));
  const std::vector<std::int64_t> p = style::TransferPartners(styles, 42);
  ASSERT_EQ(p.size(), styles.size());
  std::vector<int> target_count(6, 0), from_zero(6, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_GE(p[i], 0);
    ASSERT_LT(p[i], 600);
    EXPECT_NE(styles[p[i]], styles[i]) << i;
    ++target_count[styles[p[i]]];
    if (styles[i] == 0) ++from_zero[styles[p[i]]];
  }
  EXPECT_EQ(target_count[3], 0);
  // Windows of style 0 (300) pick among 4 other styles uniformly: 75 each, give or take.
  for (int s : {1, 2, 4, 5}) {
    EXPECT_GT(from_zero[s], 45) << s;
    EXPECT_LT(from_zero[s], 105) << s;
  }
  EXPECT_EQ(style::TransferPartners(styles, 42), p);
  EXPECT_NE(style::TransferPartners(styles, 43), p);
  EXPECT_THROW(style::TransferPartners({2, 2, 2}, 1), mocap::UsageError);
  EXPECT_THROW(style::TransferPartners({0, -1}, 1), mocap::UsageError);
  // Two styles: every window is paired with one of the other style.
  const std::vector<int> labels = {0, 1, 1, 0, 1};
  const std::vector<std::int64_t> two = style::TransferPartners(labels, 7);
  for (std::size_t i = 0; i < labels.size(); ++i) EXPECT_NE(labels[two[i]], labels[i]);
}

}  // namespace

namespace {

std::size_t CountColor(const mocap::Image& image, std::array<std::uint8_t, 3> c) {
  std::size_t n = 0;
  for (std::size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    if (image.rgb[i] == c[0] && image.rgb[i + 1] == c[1] && image.rgb[i + 2] == c[2]) ++n;
  }
  return n;
}

std::uint32_t BigEndian32(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t k = 0; k < 4; ++k) v = (v << 8) | static_cast<unsigned char>(bytes[at + k]);
  return v;
}

TEST(MetricsPlots, ConfusionCellsCarryTheirRowFraction) {
  // Rows: class 0 -> 3 right, 1 wrong (0.75, 0.25); class 1 -> 4 right (0, 1).
  const style::ClassificationReport r =
      style::EvaluateClassification({0, 0, 0, 0, 1, 1, 1, 1}, {0, 0, 0, 1, 1, 1, 1, 1}, 2);
  style::PlotOptions o;
  o.cell = 40;
  o.title = "style (true windows)";
  const mocap::Image image = style::RenderConfusion(r, {"angry", "happy"}, o);
  ASSERT_GT(image.width, 2 * o.cell);
  ASSERT_GT(image.height, 2 * o.cell);
  ASSERT_EQ(image.rgb.size(), static_cast<std::size_t>(image.width) * image.height * 3);
  // The colour map by hand: white to (8, 48, 107), linear.
  EXPECT_EQ(style::ConfusionColor(0.0), (std::array<std::uint8_t, 3>{255, 255, 255}));
  EXPECT_EQ(style::ConfusionColor(1.0), (std::array<std::uint8_t, 3>{8, 48, 107}));
  EXPECT_EQ(style::ConfusionColor(0.5), (std::array<std::uint8_t, 3>{132, 152, 181}));
  // Each non-white cell shows its colour over most of its area (text and borders take a little).
  for (double f : {0.25, 0.75, 1.0}) {
    const std::size_t n = CountColor(image, style::ConfusionColor(f));
    EXPECT_GT(n, static_cast<std::size_t>(o.cell * o.cell * 6 / 10)) << f;
    EXPECT_LE(n, static_cast<std::size_t>(o.cell * o.cell)) << f;
  }
  EXPECT_THROW(style::RenderConfusion(r, {"angry"}, o), mocap::UsageError);
}

TEST(MetricsPlots, PngFilesHaveTheRenderedSize) {
  const style::ClassificationReport r = style::EvaluateClassification({0, 1, 2}, {0, 2, 2}, 3);
  const std::vector<std::string> names = {"a", "b", "c"};
  const std::string dir = mocap_test::TempDir("metrics_plots");
  const std::string path = dir + "/confusion.png";
  style::WriteConfusionPng(path, r, names);
  const mocap::Image image = style::RenderConfusion(r, names);
  const std::string bytes = mocap::ReadFileToString(path);
  ASSERT_GT(bytes.size(), 33u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(BigEndian32(bytes, 16), static_cast<std::uint32_t>(image.width));
  EXPECT_EQ(BigEndian32(bytes, 20), static_cast<std::uint32_t>(image.height));
  style::WriteBarChartPng(dir + "/bars.png", names, {{"true", r.per_class_accuracy}});
  EXPECT_EQ(mocap::ReadFileToString(dir + "/bars.png").substr(1, 3), "PNG");
}

TEST(MetricsPlots, BarHeightsFollowValues) {
  // Series 0: 1.0 and 0.5; series 1: 0.25 and NaN (no bar). Bars are (bar - 1) pixels wide and
  // value * height tall, in the palette's first two colours (also used by the legend squares).
  style::PlotOptions o;
  o.bar = 20;
  o.height = 200;
  o.text_scale = 1;
  const std::vector<style::BarSeries> series = {{"true", {1.0, 0.5}},
                                                {"transferred", {0.25, std::nan("")}}};
  const mocap::Image image = style::RenderBarChart({"angry", "sad"}, series, o);
  const std::size_t legend = 8 * 7;  // an 8 x 7 square at text scale 1
  const std::size_t blue = CountColor(image, {31, 119, 180});
  const std::size_t orange = CountColor(image, {255, 127, 14});
  // Grid lines cross the bars: allow one pixel row per grid line (5) per bar.
  EXPECT_LE(blue, legend + 19 * (200 + 100));
  EXPECT_GE(blue, legend + 19 * (200 + 100 - 2 * 5));
  EXPECT_LE(orange, legend + 19 * 50);
  EXPECT_GE(orange, legend + 19 * (50 - 5));
  EXPECT_THROW(style::RenderBarChart({"a"}, series, o), mocap::UsageError);
}

}  // namespace
