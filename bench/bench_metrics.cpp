// Speed of the evaluation metrics (libstyle/src/metrics.cpp) at the paper's sizes, against a
// plain Eigen SGEMM in the same run (the ceiling for |a|^2 + |b|^2 - 2ab distances).
//
//   bench_metrics                 Parzen 1,000 x 1,000 x 700 (10 widths, 3-fold CV, then the
//                                 test set), Parzen and G2T/T2G 60,000 x 60,000 x 1,400 timed on
//                                 a slice of the query rows and extrapolated; 1 and 2 threads
//   bench_metrics --rows 4096     size of that slice (default 1024; half of it is timed too)
//   bench_metrics --full          run the whole 60,000 x 60,000 G2T/T2G instead of a slice
//   bench_metrics --threads 1,2   thread counts to try
//   bench_metrics --block 256x2048  query x reference rows a block (ComputeOptions)
//   bench_metrics --quick         skip the 60,000-row Parzen estimates
//
// Each line gives wall seconds and, in brackets, the CPU seconds of the process: on a shared
// machine the CPU figure tells how much of the wall time was spent waiting for a core.
//
// Data are pseudo-random (uniform, the values do not change the work).
#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "style/metrics.h"

namespace {

using style::RowMatrixXf;

double Cpu() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

RowMatrixXf Random(Eigen::Index rows, Eigen::Index cols, std::uint64_t seed) {
  RowMatrixXf x(rows, cols);
  std::uint64_t s = seed * 0x9E3779B97F4A7C15ull + 1;
  float* p = x.data();
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    p[i] = static_cast<float>(s >> 40) * (1.0f / 16777216.0f) - 0.5f;
  }
  return x;
}

// Eigen SGEMM (Eigen is single-threaded without OpenMP): `threads` threads each multiply a
// slice of A's rows, the same split the metrics use. Best of 3: wall GFLOP/s and GFLOP per
// CPU second (the rate of a core while it runs, whatever the machine's load).
struct Rate {
  double wall = 0.0, per_cpu = 0.0;
};

Rate Sgemm(int n, int threads) {
  const RowMatrixXf a = Random(n, n, 1), b = Random(n, n, 2);
  RowMatrixXf c(n, n);
  Rate best;
  for (int rep = 0; rep < 3; ++rep) {
    const double t0 = Now(), c0 = Cpu();
    std::vector<std::thread> pool;
    const int slice = (n + threads - 1) / threads;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        const int r0 = t * slice, rows = std::min(slice, n - r0);
        if (rows > 0) c.middleRows(r0, rows).noalias() = a.middleRows(r0, rows) * b.transpose();
      });
    }
    for (auto& th : pool) th.join();
    const double flops = 2.0 * n * n * static_cast<double>(n);
    best.wall = std::max(best.wall, flops / (Now() - t0) / 1e9);
    best.per_cpu = std::max(best.per_cpu, flops / (Cpu() - c0) / 1e9);
  }
  return best;
}

std::vector<int> ParseList(const char* text) {
  std::vector<int> out;
  for (const char* p = text; *p;) {
    out.push_back(std::atoi(p));
    while (*p && *p != ',') ++p;
    if (*p == ',') ++p;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  Eigen::Index slice = 1024;
  bool full = false, quick = false;
  int block_rows = style::ComputeOptions{}.block_rows,
      block_cols = style::ComputeOptions{}.block_cols;
  std::vector<int> thread_counts = {1, 2};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--rows") && i + 1 < argc) {
      slice = std::atol(argv[++i]);
    } else if (!std::strcmp(argv[i], "--block") && i + 1 < argc) {
      if (std::sscanf(argv[++i], "%dx%d", &block_rows, &block_cols) != 2) return 2;
    } else if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else if (!std::strcmp(argv[i], "--full")) {
      full = true;
    } else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      thread_counts = ParseList(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--rows N] [--full] [--quick] [--threads 1,2] [--block RxC]\n",
                   argv[0]);
      return 2;
    }
  }
  std::string load;
  std::getline(std::ifstream("/proc/loadavg"), load);
  std::printf("hardware threads: %u; Eigen SIMD: %s; load average: %s\n",
              std::thread::hardware_concurrency(), Eigen::SimdInstructionSetsInUse(), load.c_str());

  for (int threads : thread_counts) {
    std::printf("\n== %d thread(s)\n", threads);
    const Rate sgemm = Sgemm(2048, threads);
    std::printf("Eigen SGEMM 2048^3: %.1f GFLOP/s wall, %.1f GFLOP per CPU second\n", sgemm.wall,
                sgemm.per_cpu);

    style::ParzenOptions parzen;
    parzen.compute.threads = threads;
    parzen.compute.block_rows = block_rows;
    parzen.compute.block_cols = block_cols;
    {
      const RowMatrixXf g = Random(1000, 700, 3), t = Random(1000, 700, 4);
      const double t0 = Now(), c0 = Cpu();
      const style::ParzenResult r = style::ParzenEvaluate(g, t, parzen);
      const double s = Now() - t0, cpu = Cpu() - c0;
      // CV: 3 folds x (667 x 333) distances; then 1000 x 1000.
      const double flops = 2.0 * 700 * (1000.0 * 1000 * 2 / 3 + 1000.0 * 1000);
      std::printf(
          "Parzen 1000 gen x 1000 test x 700 (CV 10 widths + test): %.3f s [cpu %.3f]: "
          "%.1f GFLOP/s wall, %.1f per CPU s; width %.3f, ll %.1f +- %.1f\n",
          s, cpu, flops / s / 1e9, flops / cpu / 1e9, r.width, r.mean, r.stddev);
    }

    // 60,000 x 1,400: time the reference set against `rows` and `rows / 2` query rows; the
    // difference is the per-row cost (GEMM, log-sum-exp), the rest is the one-off set-up
    // (centering the 60,000 reference rows, exact distances); extrapolate set-up + 60,000 rows.
    const Eigen::Index n = 60000, d = 1400;
    const RowMatrixXf truth = Random(n, d, 5);
    const Eigen::Index rows = full ? n : std::min(slice, n);
    const RowMatrixXf gen = Random(rows, d, 6);
    auto report = [&](const char* what, const std::function<void(Eigen::Index)>& run) {
      double wall[2], cpu[2];
      const Eigen::Index sizes[2] = {full ? rows : rows / 2, rows};
      for (int k = full ? 1 : 0; k < 2; ++k) {
        const double t0 = Now(), c0 = Cpu();
        run(sizes[k]);
        wall[k] = Now() - t0;
        cpu[k] = Cpu() - c0;
      }
      const double flops = 2.0 * rows * static_cast<double>(n) * d;
      std::printf(
          "%s, %ld query rows: %.2f s [cpu %.2f]: %.1f GFLOP/s wall, %.1f per CPU s "
          "(%.0f%% of SGEMM's)\n",
          what, static_cast<long>(rows), wall[1], cpu[1], flops / wall[1] / 1e9,
          flops / cpu[1] / 1e9, 100.0 * flops / cpu[1] / 1e9 / sgemm.per_cpu);
      if (full) return;
      const double half = static_cast<double>(sizes[1] - sizes[0]);
      const double slope_wall = (wall[1] - wall[0]) / half, slope_cpu = (cpu[1] - cpu[0]) / half;
      const double setup_wall = wall[1] - slope_wall * sizes[1];
      const double setup_cpu = cpu[1] - slope_cpu * sizes[1];
      std::printf(
          "   per query row %.2f ms [cpu %.2f ms, %.1f GFLOP per CPU s], set-up %.2f s "
          "[cpu %.2f]  -> 60000 rows: %.0f s wall [%.0f CPU s] (extrapolated)\n",
          1e3 * slope_wall, 1e3 * slope_cpu, 2.0 * n * d / slope_cpu / 1e9, setup_wall, setup_cpu,
          setup_wall + slope_wall * n, setup_cpu + slope_cpu * n);
    };
    double g2t = 0.0;
    report("G2T+T2G vs 60000 x 1400 (one pass)",
           [&](Eigen::Index r) { g2t = style::G2tT2g(gen.topRows(r), truth, parzen.compute).g2t; });
    if (!std::isfinite(g2t)) return 1;
    for (int widths : {1, 10}) {
      if (quick) break;
      const std::vector<double> w = style::LogSpace(-1, 0, widths);
      const std::string what = "Parzen fit 60000 x 1400, " + std::to_string(widths) + " width(s)";
      bool finite = true;
      report(what.c_str(), [&](Eigen::Index r) {
        const Eigen::MatrixXd ll =
            style::ParzenLogLikelihoods(truth, gen.topRows(r), w, parzen.compute);
        finite = finite && ll.allFinite();
      });
      if (!finite) return 1;
    }
  }
  return 0;
}
