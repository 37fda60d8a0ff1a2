// The one parallel-for of the project (dataset building, `mocap info` over many files, the
// evaluation's distance and classification kernels).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace mocap {

// `threads` itself if positive, else the hardware's thread count (at least 1).
inline int ResolveThreads(int threads) {
  if (threads > 0) return threads;
  const unsigned hardware = std::thread::hardware_concurrency();
  return hardware > 0 ? static_cast<int>(hardware) : 1;
}

// Runs body(task, worker) for every task in [0, tasks) on min(workers, tasks) threads (the
// calling thread is worker 0), handing tasks out in increasing order. Which worker runs a task
// must never change what the task computes; `worker` is for per-thread scratch space. The
// first exception a task throws stops the handing out and is rethrown here once every thread
// has finished.
template <typename Index, typename Body>
void ParallelFor(int workers, Index tasks, const Body& body) {
  workers = static_cast<int>(
      std::max<std::int64_t>(1, std::min<std::int64_t>(workers, static_cast<std::int64_t>(tasks))));
  if (workers <= 1) {
    for (Index t = 0; t < tasks; ++t) body(t, 0);
    return;
  }
  std::atomic<Index> next{0};
  std::exception_ptr error;
  std::mutex mutex;
  auto work = [&](int worker) {
    try {
      for (Index t = next.fetch_add(1); t < tasks; t = next.fetch_add(1)) body(t, worker);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      next.store(tasks);
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(workers - 1));
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& thread : pool) thread.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace mocap
