// glTF export benchmark.
//
//   bench_gltf [--reps N] [--out DIR] [--json] [IN.bvh]
//
// Without IN.bvh the clip is made here: the mocap21 skeleton plus a Head End Site (22 joints,
// metres), 1,000 frames at 30 fps of smooth motion on every joint and a moving root; it is
// also written to DIR/bench22.bvh (default /tmp/mocap-bench-gltf) so that bench/gltf.sh can
// hand the same file to assimp. Times (median and min of N runs, default 30) of: building
// the .glb in memory, writing DIR/bench.glb (atomic), writing DIR/bench.gltf + .bin, and
// reading the BVH plus writing the .glb (what `assimp export` does end to end).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/gltf.h"

namespace {

using Clock = std::chrono::steady_clock;

struct Stat {
  double median_ms = 0, min_ms = 0;
};

Stat Time(int reps, const std::function<void()>& fn) {
  fn();  // warm-up
  std::vector<double> ms;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = Clock::now();
    fn();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms.front()};
}

void MakeClip(mocap::Skeleton* s, mocap::Motion* m) {
  *s = mocap::Mocap21Skeleton();
  s->Add("Head_end", mocap::mocap21::Head, Eigen::Vector3d(0, 0.18, 0), true);
  const int nj = s->num_joints();
  *m = mocap::Motion::Zero(1000, nj, 1.0 / 30);
  for (int f = 0; f < m->num_frames; ++f) {
    for (int j = 0; j < nj; ++j) {
      m->translation(f, j) = s->offsets[j];
      if (s->is_end_site[j]) continue;
      const Eigen::Vector3d axis =
          Eigen::Vector3d(std::sin(j + 1.0), std::cos(2.0 * j), 0.5).normalized();
      m->rotation(f, j) =
          Eigen::Quaterniond(Eigen::AngleAxisd(0.8 * std::sin(0.07 * f + 0.3 * j), axis));
    }
    m->translation(f, 0) = Eigen::Vector3d(0.01 * f, 0.95 + 0.03 * std::sin(0.4 * f), 0.02 * f);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 30;
  bool json = false;
  std::string out = "/tmp/mocap-bench-gltf", input;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--json") {
      json = true;
    } else {
      input = a;
    }
  }
  try {
    std::filesystem::create_directories(out);
    mocap::Skeleton skel;
    mocap::GltfClip clip;
    clip.name = "bench";
    if (input.empty()) {
      MakeClip(&skel, &clip.motion);
      input = out + "/bench22.bvh";
      mocap::WriteBvhFile(mocap::FromSkeletonMotion(skel, clip.motion), input);
    } else {
      mocap::ToSkeletonMotion(mocap::ReadBvhFile(input), &skel, &clip.motion);
    }
    mocap::GltfOptions opt;
    opt.units_to_metres = mocap::GuessUnitsToMetres(skel);
    const std::vector<mocap::GltfClip> clips = {clip};
    std::size_t glb_bytes = 0;
    const Stat mem =
        Time(reps, [&] { glb_bytes = mocap::ExportGltfString(skel, clips, opt, true).size(); });
    const Stat glb =
        Time(reps, [&] { mocap::ExportGltfFile(out + "/bench.glb", skel, clips, opt); });
    const Stat gltf =
        Time(reps, [&] { mocap::ExportGltfFile(out + "/bench.gltf", skel, clips, opt); });
    const Stat e2e = Time(reps, [&] {
      mocap::Skeleton s;
      std::vector<mocap::GltfClip> c(1);
      c[0].name = "bench";
      mocap::ToSkeletonMotion(mocap::ReadBvhFile(input), &s, &c[0].motion);
      mocap::ExportGltfFile(out + "/bench_e2e.glb", s, c, opt);
    });
    if (json) {
      std::printf(
          "{\"input\": \"%s\", \"frames\": %d, \"joints\": %d, \"glb_bytes\": %zu, "
          "\"memory_glb_ms\": %.3f, \"file_glb_ms\": %.3f, \"file_gltf_bin_ms\": %.3f, "
          "\"read_bvh_and_write_glb_ms\": %.3f, \"reps\": %d}\n",
          input.c_str(), clip.motion.num_frames, skel.num_joints(), glb_bytes, mem.median_ms,
          glb.median_ms, gltf.median_ms, e2e.median_ms, reps);
    } else {
      std::printf("input %s: %d frames, %d joints, .glb %zu bytes, %d runs (median / min ms)\n",
                  input.c_str(), clip.motion.num_frames, skel.num_joints(), glb_bytes, reps);
      std::printf("  export to memory (.glb bytes)   %8.3f %8.3f\n", mem.median_ms, mem.min_ms);
      std::printf("  export to .glb file (atomic)    %8.3f %8.3f\n", glb.median_ms, glb.min_ms);
      std::printf("  export to .gltf + .bin files    %8.3f %8.3f\n", gltf.median_ms, gltf.min_ms);
      std::printf("  read BVH + write .glb           %8.3f %8.3f\n", e2e.median_ms, e2e.min_ms);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_gltf: %s\n", e.what());
    return 1;
  }
  return 0;
}
