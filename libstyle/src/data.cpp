// Windows folder reader (docs/formats.md).
#include "style/data.h"

#include <algorithm>
#include <filesystem>

#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "mocap/windows.h"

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

// DIR/SPLIT/labels.npy into content and style (-1 everywhere when the file is absent).
void LoadLabels(const fs::path& base, const WindowsData& d, std::int64_t count,
                std::vector<std::int32_t>* content, std::vector<std::int32_t>* style) {
  const std::string lpath = (base / "labels.npy").string();
  content->assign(count, -1);
  style->assign(count, -1);
  if (!fs::exists(lpath)) return;
  const mocap::NpyArray l = mocap::ReadNpy(lpath);
  if (l.type != mocap::NpyType::Int32 || l.shape.size() != 2 || l.shape[0] != count ||
      l.shape[1] != 2)
    throw mocap::Error(lpath + ": expected int32 " + std::to_string(count) + " x 2");
  const auto nc = static_cast<std::int32_t>(d.content_names.size());
  const auto ns = static_cast<std::int32_t>(d.style_names.size());
  for (std::int64_t i = 0; i < count; ++i) {
    (*content)[i] = l.i32()[2 * i];
    (*style)[i] = l.i32()[2 * i + 1];
    if ((*content)[i] < -1 || (*content)[i] >= nc || (*style)[i] < -1 || (*style)[i] >= ns)
      throw mocap::Error(lpath + ": label out of range in row " + std::to_string(i));
  }
}

void CheckShape(const std::string& wpath, const mocap::NpyHeader& h, const WindowsData& d) {
  if (h.type != mocap::NpyType::Float32 || h.shape.size() != 3 || h.shape[1] != d.window ||
      h.shape[2] != d.dims)
    throw mocap::Error(wpath + ": expected float32 N x " + std::to_string(d.window) + " x " +
                       std::to_string(d.dims));
}

void LoadSplit(const std::string& dir, const std::string& name, const WindowsData& d,
               WindowSplit* out) {
  const fs::path base = fs::path(dir) / name;
  const std::string wpath = (base / "windows.npy").string();
  if (!fs::exists(wpath)) return;
  const mocap::NpyArray w = mocap::ReadNpy(wpath);
  mocap::NpyHeader h;
  h.type = w.type;
  h.shape = w.shape;
  CheckShape(wpath, h, d);
  out->count = w.shape[0];
  out->windows.assign(w.f32(), w.f32() + w.size());
  LoadLabels(base, d, out->count, &out->content, &out->style);
}

}  // namespace

WindowsData LoadWindows(const std::string& dir) {
  WindowsData d = LoadWindowsManifest(dir);
  LoadSplit(dir, "train", d, &d.train);
  LoadSplit(dir, "val", d, &d.val);
  LoadSplit(dir, "test", d, &d.test);
  if (d.train.count == 0) throw mocap::Error(dir + ": no training windows (train/windows.npy)");
  return d;
}

WindowsData LoadWindowsManifest(const std::string& dir) {
  const mocap::WindowsManifest m = mocap::ReadWindowsManifest(dir);
  WindowsData d;
  d.dir = dir;
  d.layout = m.layout;
  d.layout_version = m.layout_version;
  // A model writes its clips at one rate: a folder of mixed rates (fps 0) is taken as 30.
  d.fps = m.fps > 0 ? m.fps : 30.0;
  d.window = m.length;
  d.stride = m.stride;
  d.dims = m.dims;
  d.content_names = m.content_names;
  d.style_names = m.style_names;
  d.normalizer = Normalizer::FromStats(m.stats);
  return d;
}

Normalizer Normalizer::FromStats(const mocap::NormStats& stats) {
  Normalizer n;
  n.kind = stats.kind;
  n.a.assign(stats.a.begin(), stats.a.end());
  n.b.assign(stats.b.begin(), stats.b.end());
  if (n.kind == "minmax")
    for (std::size_t j = 0; j < n.b.size(); ++j) n.b[j] -= n.a[j];
  for (auto& s : n.b) s = std::max(s, 1e-4f);
  return n;
}

struct WindowSource::Storage {
  mocap::NpyMap map;          // memory-mapped windows, or
  std::vector<float> memory;  // the windows read into RAM
  const float* data = nullptr;
};

WindowSource::WindowSource() = default;
WindowSource::~WindowSource() = default;
WindowSource::WindowSource(WindowSource&&) noexcept = default;
WindowSource& WindowSource::operator=(WindowSource&&) noexcept = default;

WindowSource WindowSource::Open(const WindowsData& d, const std::string& split, bool in_memory) {
  WindowSource s;
  s.window_ = d.window;
  s.dims_ = d.dims;
  const fs::path base = fs::path(d.dir) / split;
  const std::string wpath = (base / "windows.npy").string();
  if (!fs::exists(wpath)) return s;
  s.storage_ = std::make_unique<Storage>();
  if (in_memory) {
    WindowSplit w;  // what LoadWindows reads
    LoadSplit(d.dir, split, d, &w);
    s.count_ = w.count;
    s.storage_->memory = std::move(w.windows);
    s.storage_->data = s.storage_->memory.data();
    s.content_ = std::move(w.content);
    s.style_ = std::move(w.style);
    return s;
  }
  s.storage_->map = mocap::NpyMap(wpath);
  CheckShape(wpath, s.storage_->map.header(), d);
  s.count_ = s.storage_->map.header().shape[0];
  s.storage_->map.AdviseRandom();
  s.storage_->data = s.storage_->map.f32();
  LoadLabels(base, d, s.count_, &s.content_, &s.style_);
  return s;
}

bool WindowSource::Mapped() const { return storage_ && storage_->map.data() != nullptr; }

const float* WindowSource::Row(std::int64_t i) const {
  if (i < 0 || i >= count_)
    throw mocap::Error("window " + std::to_string(i) + " out of range (" + std::to_string(count_) +
                       " windows)");
  return storage_->data + i * static_cast<std::int64_t>(window_) * dims_;
}

void WindowSource::Gather(const std::int64_t* idx, std::int64_t n, const Normalizer& norm,
                          float* out) const {
  const std::int64_t row = static_cast<std::int64_t>(window_) * dims_;
  for (std::int64_t k = 0; k < n; ++k) {
    std::copy_n(Row(idx[k]), row, out + k * row);
    norm.Normalize(out + k * row, window_);
  }
}

void WindowSource::Prefetch(const std::int64_t* idx, std::int64_t n) const {
  if (!Mapped()) return;
  const auto row = static_cast<std::size_t>(window_) * dims_ * sizeof(float);
  for (std::int64_t k = 0; k < n; ++k)
    if (idx[k] >= 0 && idx[k] < count_)
      storage_->map.Prefetch(static_cast<std::size_t>(idx[k]) * row, row);
}

void WindowSource::PrefetchRange(std::int64_t begin, std::int64_t end) const {
  if (!Mapped()) return;
  begin = std::max<std::int64_t>(0, begin);
  end = std::min(end, count_);
  if (end <= begin) return;
  const auto row = static_cast<std::size_t>(window_) * dims_ * sizeof(float);
  storage_->map.Prefetch(static_cast<std::size_t>(begin) * row,
                         static_cast<std::size_t>(end - begin) * row);
}

void WindowSource::GatherRange(std::int64_t begin, std::int64_t end, const Normalizer& norm,
                               float* out) const {
  const std::int64_t row = static_cast<std::int64_t>(window_) * dims_;
  if (begin < 0 || end > count_ || begin > end) throw mocap::Error("window range out of bounds");
  if (end == begin) return;
  std::copy_n(Row(begin), (end - begin) * row, out);
  norm.Normalize(out, (end - begin) * window_);
}

}  // namespace style
