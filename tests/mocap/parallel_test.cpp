// mocap::ParallelFor: every task once, results independent of the thread count, the first
// exception rethrown after all threads stop.
#include "mocap/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace {

TEST(ParallelFor, RunsEveryTaskOnceWhateverTheThreads) {
  for (int workers : {1, 2, 3, 8, 100}) {
    SCOPED_TRACE(workers);
    std::vector<int> runs(37, 0);
    std::vector<long> value(37, 0);
    std::atomic<int> max_worker{0};
    mocap::ParallelFor(workers, 37, [&](int t, int w) {
      ++runs[t];
      value[t] = static_cast<long>(t) * t;
      int m = max_worker.load();
      while (w > m && !max_worker.compare_exchange_weak(m, w)) {
      }
    });
    EXPECT_EQ(runs, std::vector<int>(37, 1));
    for (int t = 0; t < 37; ++t) EXPECT_EQ(value[t], static_cast<long>(t) * t);
    EXPECT_LT(max_worker.load(), std::min(workers, 37)) << "workers are 0 .. min(workers, tasks)-1";
  }
  int calls = 0;
  mocap::ParallelFor(4, 0, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelFor, RethrowsTheFirstErrorAndStopsHandingOut) {
  std::atomic<int> started{0};
  EXPECT_THROW(mocap::ParallelFor(2, 100000,
                                  [&](int t, int) {
                                    ++started;
                                    if (t == 10) throw std::runtime_error("task 10");
                                  }),
               std::runtime_error);
  EXPECT_LT(started.load(), 100000) << "no task handed out after the error";
  EXPECT_EQ(mocap::ResolveThreads(3), 3);
  EXPECT_GE(mocap::ResolveThreads(0), 1);
}

}  // namespace
