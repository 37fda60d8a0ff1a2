// mocap::ParallelFor: every task once, results independent of the thread count, the first
// exception rethrown after all threads stop.
#include "mocap/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <numeric>
#include <stdexcept>
#include <thread>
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
  // Every other task takes a millisecond, so that the worker which did not throw cannot run
  // through all of them in the moment before the error is recorded (with instant tasks, a
  // loaded machine that pauses the throwing thread let the other finish all 100,000).
  constexpr int kTasks = 2000;
  std::atomic<int> started{0};
  EXPECT_THROW(mocap::ParallelFor(2, kTasks,
                                  [&](int t, int) {
                                    ++started;
                                    if (t == 10) throw std::runtime_error("task 10");
                                    std::this_thread::sleep_for(std::chrono::milliseconds(1));
                                  }),
               std::runtime_error);
  EXPECT_LT(started.load(), kTasks) << "no task handed out after the error";
  // One worker: the loop itself stops at the throw.
  started = 0;
  EXPECT_THROW(mocap::ParallelFor(1, kTasks,
                                  [&](int t, int) {
                                    ++started;
                                    if (t == 10) throw std::runtime_error("task 10");
                                  }),
               std::runtime_error);
  EXPECT_EQ(started.load(), 11);
  EXPECT_EQ(mocap::ResolveThreads(3), 3);
  EXPECT_GE(mocap::ResolveThreads(0), 1);
}

}  // namespace
