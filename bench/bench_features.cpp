// Feature pipeline benchmark and round-trip survey over many BVH files.
//
//   bench_features [--layout L] [--threads N] [--every K] [--split test] FILES...
// For every K-th file (default 1), or the clips `mocap windows` puts in a split (labels from
// the names, seed 1, 60/20/20 stratified by content and style): read, retarget, extract features,
// decode, compare (RoundTrip), and the stage throughputs (frames/s of reading, retargeting, feature
// extraction, decoding).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/features.h"
#include "mocap/windows.h"

namespace {
// CPU time of the calling thread: the machine is shared, wall time per stage would count
// other people's work.
struct Clock {
  static double now() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  }
};
double Seconds(double a, double b) { return b - a; }
}  // namespace

int main(int argc, char** argv) {
  mocap::PipelineOptions po;
  int threads = 2, every = 1;
  std::string split;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--layout" && i + 1 < argc) {
      po.features.layout = mocap::ParseLayout(argv[++i]);
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--split" && i + 1 < argc) {
      split = argv[++i];
    } else if (a == "--every" && i + 1 < argc) {
      every = std::max(1, std::atoi(argv[++i]));
    } else {
      files.push_back(a);
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<std::string> chosen;
  if (!split.empty()) {
    std::vector<std::pair<int, int>> keys;
    std::vector<std::string> contents, styles;
    auto index = [](std::vector<std::string>* v, const std::string& x) {
      const auto it = std::find(v->begin(), v->end(), x);
      if (it != v->end()) return static_cast<int>(it - v->begin());
      v->push_back(x);
      return static_cast<int>(v->size()) - 1;
    };
    for (const auto& f : files) {
      const auto l = mocap::ParseLabels(f);
      keys.emplace_back(index(&contents, l.content), index(&styles, l.style));
    }
    const auto splits = mocap::SplitClips(keys, files, {});
    const auto want = mocap::ParseSplit(split);
    for (std::size_t i = 0; i < files.size(); ++i)
      if (splits[i] == want) chosen.push_back(files[i]);
  } else {
    for (std::size_t i = 0; i < files.size(); i += every) chosen.push_back(files[i]);
  }
  struct Result {
    mocap::RoundTripReport r;
    double t_read = 0, t_retarget = 0, t_features = 0, t_decode = 0;
    bool ok = false;
    std::string error;
  };
  std::vector<Result> results(chosen.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i; (i = next++) < chosen.size();) {
      Result& res = results[i];
      try {
        const auto t0 = Clock::now();
        mocap::Skeleton s;
        mocap::Motion m;
        mocap::ToSkeletonMotion(mocap::ReadBvhFile(chosen[i]), &s, &m);
        const auto t1 = Clock::now();
        const mocap::Motion c = mocap::ToCanonical(s, m, po);
        const auto t2 = Clock::now();
        const auto clip = mocap::ExtractFeatureClip(
            mocap::TargetSkeleton(mocap::LayoutTarget(po.features.layout)), c, po.features);
        const auto t3 = Clock::now();
        (void)mocap::DecodeFeatureClip(clip, po.features);
        const auto t4 = Clock::now();
        res.t_read = Seconds(t0, t1);
        res.t_retarget = Seconds(t1, t2);
        res.t_features = Seconds(t2, t3);
        res.t_decode = Seconds(t3, t4);
        res.r = mocap::RoundTrip(s, m, po);
        res.ok = true;
      } catch (const std::exception& e) {
        res.error = e.what();
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  long frames = 0;
  int ok = 0, over_mean = 0, over_worst = 0;
  double sum_mean = 0, worst = 0, sum_mean_free = 0, worst_free = 0, tr = 0, tt = 0, tf = 0, td = 0,
         slide_in = 0, slide_b = 0, slide_a = 0;
  std::string worst_file, worst_joint;
  int worst_frame = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& res = results[i];
    if (!res.ok) {
      std::fprintf(stderr, "skip %s: %s\n", chosen[i].c_str(), res.error.c_str());
      continue;
    }
    ++ok;
    frames += res.r.frames;
    sum_mean += res.r.mean_cm * res.r.frames;
    sum_mean_free += res.r.mean_unpinned_cm * res.r.frames;
    worst_free = std::max(worst_free, res.r.worst_unpinned_cm);
    over_mean += res.r.mean_cm > 0.5;
    over_worst += res.r.worst_cm > 2.0;
    if (res.r.worst_cm > worst) {
      worst = res.r.worst_cm;
      worst_file = chosen[i];
      worst_joint = res.r.worst_joint;
      worst_frame = res.r.worst_frame;
    }
    slide_in += res.r.slide_input_cm * res.r.frames;
    slide_b += res.r.slide_before_cm * res.r.frames;
    slide_a += res.r.slide_after_cm * res.r.frames;
    tr += res.t_read;
    tt += res.t_retarget;
    tf += res.t_features;
    td += res.t_decode;
  }
  const double nf = std::max(1L, frames);
  std::printf("layout %s, %d of %zu clips, %ld frames\n",
              std::string(mocap::LayoutName(po.features.layout)).c_str(), ok, chosen.size(),
              frames);
  std::printf(
      "round trip (pinned): mean %.4f cm (frame-weighted), worst %.4f cm (%s, %s frame %d)\n",
      sum_mean / nf, worst, worst_file.c_str(), worst_joint.c_str(), worst_frame);
  std::printf("clips over target: mean > 0.5 cm: %d, worst > 2 cm: %d\n", over_mean, over_worst);
  std::printf("round trip (unpinned): mean %.6f cm, worst %.6f cm\n", sum_mean_free / nf,
              worst_free);
  std::printf(
      "foot sliding cm per contact frame: input %.4f, decoded before pinning %.4f, after %.4f\n",
      slide_in / nf, slide_b / nf, slide_a / nf);
  std::printf(
      "stage throughput, frames/s per thread (CPU time): read %.0f, retarget %.0f, features %.0f, "
      "decode+pin %.0f\n",
      nf / tr, nf / tt, nf / tf, nf / td);
  return ok > 0 ? 0 : 1;
}
