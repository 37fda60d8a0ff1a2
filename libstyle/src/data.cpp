// Windows folder reader (docs/formats.md).
#include "style/data.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/npy.h"

namespace style {

void Normalizer::Normalize(float* x, std::int64_t frames) const {
  const std::size_t d = a.size();
  for (std::int64_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < d; ++j) x[f * d + j] = (x[f * d + j] - a[j]) / b[j];
}

void Normalizer::Denormalize(float* x, std::int64_t frames) const {
  const std::size_t d = a.size();
  for (std::int64_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < d; ++j) x[f * d + j] = x[f * d + j] * b[j] + a[j];
}

namespace {

namespace fs = std::filesystem;

std::vector<float> Floats(const nlohmann::json& j, const char* key, int dims,
                          const std::string& file) {
  if (!j.contains(key) || !j[key].is_array() || static_cast<int>(j[key].size()) != dims)
    throw mocap::Error(file + ": stats." + key + " must be an array of " + std::to_string(dims) +
                       " numbers");
  std::vector<float> v;
  for (const auto& e : j[key]) v.push_back(e.get<float>());
  return v;
}

void LoadSplit(const std::string& dir, const std::string& name, const WindowsData& d,
               WindowSplit* out) {
  const fs::path base = fs::path(dir) / name;
  const std::string wpath = (base / "windows.npy").string();
  if (!fs::exists(wpath)) return;
  const mocap::NpyArray w = mocap::ReadNpy(wpath);
  if (w.type != mocap::NpyType::Float32 || w.shape.size() != 3 || w.shape[1] != d.window ||
      w.shape[2] != d.dims)
    throw mocap::Error(wpath + ": expected float32 N x " + std::to_string(d.window) + " x " +
                       std::to_string(d.dims));
  out->count = w.shape[0];
  out->windows.assign(w.f32(), w.f32() + w.size());
  const std::string lpath = (base / "labels.npy").string();
  out->content.assign(out->count, -1);
  out->style.assign(out->count, -1);
  if (fs::exists(lpath)) {
    const mocap::NpyArray l = mocap::ReadNpy(lpath);
    if (l.type != mocap::NpyType::Int32 || l.shape.size() != 2 || l.shape[0] != out->count ||
        l.shape[1] != 2)
      throw mocap::Error(lpath + ": expected int32 " + std::to_string(out->count) + " x 2");
    const auto nc = static_cast<std::int32_t>(d.content_names.size());
    const auto ns = static_cast<std::int32_t>(d.style_names.size());
    for (std::int64_t i = 0; i < out->count; ++i) {
      out->content[i] = l.i32()[2 * i];
      out->style[i] = l.i32()[2 * i + 1];
      if (out->content[i] < -1 || out->content[i] >= nc || out->style[i] < -1 ||
          out->style[i] >= ns)
        throw mocap::Error(lpath + ": label out of range in row " + std::to_string(i));
    }
  }
}

}  // namespace

WindowsData LoadWindows(const std::string& dir) {
  WindowsData d;
  d.dir = dir;
  const std::string mpath = (fs::path(dir) / "manifest.json").string();
  if (!fs::exists(mpath))
    throw mocap::Error(dir + ": not a windows folder (no manifest.json; see `mocap windows`)");
  nlohmann::json m;
  try {
    m = nlohmann::json::parse(mocap::ReadFileToString(mpath));
    if (m.value("format", std::string()) != "mocap-windows")
      throw mocap::Error(mpath + ": format is not \"mocap-windows\"");
    if (m.value("version", 0) != 1)
      throw mocap::Error(mpath + ": unsupported version (expected 1)");
    d.layout = m.at("layout").get<std::string>();
    d.layout_version = m.value("layout_version", 1);
    d.fps = m.value("fps", 30.0);
    d.window = m.at("window").get<int>();
    d.stride = m.value("stride", 0);
    d.dims = m.at("dims").get<int>();
    if (d.window < 2 || d.dims < 1) throw mocap::Error(mpath + ": window must be >= 2, dims >= 1");
    if (m.contains("labels")) {
      for (const auto& s : m["labels"].value("content", nlohmann::json::array()))
        d.content_names.push_back(s.get<std::string>());
      for (const auto& s : m["labels"].value("style", nlohmann::json::array()))
        d.style_names.push_back(s.get<std::string>());
    }
    const auto& st = m.at("stats");
    d.normalizer.kind = st.at("kind").get<std::string>();
    if (d.normalizer.kind == "standard") {
      d.normalizer.a = Floats(st, "mean", d.dims, mpath);
      d.normalizer.b = Floats(st, "std", d.dims, mpath);
    } else if (d.normalizer.kind == "minmax") {
      d.normalizer.a = Floats(st, "min", d.dims, mpath);
      d.normalizer.b = Floats(st, "max", d.dims, mpath);
      for (int j = 0; j < d.dims; ++j) d.normalizer.b[j] -= d.normalizer.a[j];
    } else {
      throw mocap::Error(mpath + ": unknown stats kind '" + d.normalizer.kind + "'");
    }
    for (auto& s : d.normalizer.b) s = std::max(s, 1e-4f);
  } catch (const nlohmann::json::exception& e) {
    throw mocap::Error(mpath + ": " + e.what());
  }
  LoadSplit(dir, "train", d, &d.train);
  LoadSplit(dir, "val", d, &d.val);
  LoadSplit(dir, "test", d, &d.test);
  if (d.train.count == 0) throw mocap::Error(dir + ": no training windows (train/windows.npy)");
  return d;
}

}  // namespace style
