#include "support/sinusoid_windows.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "mocap/io.h"
#include "mocap/npy.h"
#include "support/test_support.h"

namespace mocap_test {

void WriteSinusoidSplit(const std::string& dir, const std::string& split, int n, int seed,
                        double phase_step) {
  constexpr int kT = kSinusoidT, kD = kSinusoidD;
  std::vector<float> w(static_cast<std::size_t>(n) * kT * kD);
  std::vector<std::int32_t> labels(2 * n), prov(2 * n, 0);
  for (int i = 0; i < n; ++i) {
    const int s = (i + seed) % 3, c = (i / 3 + seed) % 2;
    labels[2 * i] = c;
    labels[2 * i + 1] = s;
    prov[2 * i] = 1000 * seed + i;  // every window is a clip of its own, starting at frame 0
    for (int t = 0; t < kT; ++t)
      for (int j = 0; j < kD; ++j)
        w[(static_cast<std::size_t>(i) * kT + t) * kD + j] =
            5.0f + 2.0f * static_cast<float>(
                              std::sin(0.25 * (1 + s) * t + 0.5 * j + 1.3 * c + phase_step * i));
  }
  WriteWindowsSplit(dir, split, n, kT, kD, w, labels, prov);
}

void WriteWindowsSplit(const std::string& dir, const std::string& split, int n, int t, int d,
                       const std::vector<float>& windows, const std::vector<std::int32_t>& labels,
                       const std::vector<std::int32_t>& provenance) {
  std::filesystem::create_directories(dir + "/" + split);
  mocap::WriteNpy(dir + "/" + split + "/windows.npy", mocap::NpyType::Float32, {n, t, d},
                  windows.data());
  mocap::WriteNpy(dir + "/" + split + "/labels.npy", mocap::NpyType::Int32, {n, 2}, labels.data());
  mocap::WriteNpy(dir + "/" + split + "/provenance.npy", mocap::NpyType::Int32, {n, 2},
                  provenance.data());
}

void WriteTestManifest(const std::string& dir, const std::string& layout, int window, int stride,
                       int dims, int n_train, int n_val, int n_test, const std::vector<float>& mean,
                       const std::vector<float>& sd) {
  nlohmann::json m = {{"format", "mocap-windows"}, {"version", 1}, {"layout", layout},
                      {"layout_version", 1},       {"fps", 30.0},  {"window", window},
                      {"stride", stride},          {"dims", dims}, {"seed", 1}};
  m["labels"] = {{"content", {"walk", "run"}}, {"style", {"calm", "happy", "angry"}}};
  m["clips"] = nlohmann::json::array();
  m["counts"] = {{"train", n_train}, {"val", n_val}, {"test", n_test}};
  m["stats"] = {{"kind", "standard"}, {"mean", mean}, {"std", sd}};
  mocap::WriteFileAtomic(dir + "/manifest.json", m.dump());
}

std::string MakeSinusoidWindows(const std::string& name, int n_train, int n_val, int n_test,
                                double phase_step, int window) {
  const auto dir = TempDir(name);
  WriteSinusoidSplit(dir, "train", n_train, 0, phase_step);
  WriteSinusoidSplit(dir, "val", n_val, 1, phase_step);
  if (n_test > 0) WriteSinusoidSplit(dir, "test", n_test, 2, phase_step);
  WriteTestManifest(dir, "custom", window, 5, kSinusoidD, n_train, n_val, n_test,
                    std::vector<float>(kSinusoidD, 5.0f), std::vector<float>(kSinusoidD, 1.4f));
  return dir;
}

}  // namespace mocap_test
