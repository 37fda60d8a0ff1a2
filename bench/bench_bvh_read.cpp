// Reading BVH from memory: into the document (channel values as numbers), and on into
// Skeleton + Motion, on 1 and 2 threads. Usage: bench_bvh_read FILE... (REPS=n, default 3).
// Prints MB/s over the in-memory bytes and frames/s; bench/bvh_read.sh runs the peers beside it.
#include <malloc.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/io.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Result {
  double seconds = 1e30;
  std::size_t frames = 0;
  std::size_t failed = 0;
};

enum class Stage { kDocument, kModel, kConvertOnly };

// Best of `reps` passes over all buffers with `threads` workers pulling files from a counter.
Result Run(const std::vector<std::string>& bufs, int threads, Stage stage, int reps,
           const std::vector<mocap::BvhDocument>* docs) {
  Result best;
  for (int rep = 0; rep < reps; ++rep) {
    std::atomic<std::size_t> next{0}, frames{0}, failed{0};
    auto work = [&] {
      std::size_t my_frames = 0, my_failed = 0;
      for (std::size_t i; (i = next.fetch_add(1)) < bufs.size();) {
        try {
          if (stage == Stage::kConvertOnly) {
            mocap::Skeleton s;
            mocap::Motion m;
            mocap::ToSkeletonMotion((*docs)[i], &s, &m);
            my_frames += static_cast<std::size_t>(m.num_frames);
            continue;
          }
          const mocap::BvhDocument d = mocap::ReadBvhString(bufs[i]);
          if (stage == Stage::kModel) {
            mocap::Skeleton s;
            mocap::Motion m;
            mocap::ToSkeletonMotion(d, &s, &m);
          }
          my_frames += static_cast<std::size_t>(d.num_frames);
        } catch (const mocap::Error&) {
          ++my_failed;
        }
      }
      frames += my_frames;
      failed += my_failed;
    };
    const auto t0 = Clock::now();
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (s < best.seconds) best = {s, frames.load(), failed.load()};
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_bvh_read FILE...  (REPS=n, default 3)\n");
    return 2;
  }
  // As `mocap info` does for many files: freed arrays stay in the heap for the next file
  // (glibc), so the figures measure parsing, not page faults. KEEP_HEAP=0 turns it off.
  const char* keep = std::getenv("KEEP_HEAP");
  if (!keep || std::atoi(keep) != 0) {
    mallopt(M_MMAP_THRESHOLD, 512 << 20);
    mallopt(M_TRIM_THRESHOLD, 1024 << 20);
  }
  const char* reps_env = std::getenv("REPS");
  const int reps = reps_env ? std::max(1, std::atoi(reps_env)) : 3;
  std::vector<std::string> bufs;
  std::size_t bytes = 0;
  for (int i = 1; i < argc; ++i) {
    bufs.push_back(mocap::ReadFileToString(argv[i]));
    bytes += bufs.back().size();
  }
  std::vector<mocap::BvhDocument> docs;
  for (const auto& b : bufs) docs.push_back(mocap::ReadBvhString(b));
  const double mb = static_cast<double>(bytes) / 1e6;
  std::printf("files %zu bytes %zu reps %d\n", bufs.size(), bytes, reps);
  struct Row {
    const char* name;
    Stage stage;
  };
  for (const Row& row : {Row{"document", Stage::kDocument}, Row{"skeleton+motion", Stage::kModel},
                         Row{"convert-only", Stage::kConvertOnly}}) {
    for (int threads : {1, 2}) {
      const Result r = Run(bufs, threads, row.stage, reps, &docs);
      std::printf("%-16s threads %d  best %.3f s  %7.1f MB/s  %10.0f frames/s  failed %zu\n",
                  row.name, threads, r.seconds, mb / r.seconds, r.frames / r.seconds, r.failed);
    }
  }
  return 0;
}
