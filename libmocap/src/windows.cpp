#include "mocap/windows.h"

#include <time.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "detail/text.h"
#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "mocap/parallel.h"
#include "mocap/retarget.h"
#include "mocap/scene.h"

namespace mocap {

namespace fs = std::filesystem;
using json = nlohmann::json;

using detail::EndsWithNoCase;

namespace {

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// CPU time of the calling thread: stage figures that do not depend on how busy the machine is.
double ThreadCpuSeconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

json StatsJson(const NormStats& s) {
  json j;
  j["kind"] = s.kind;
  if (s.kind == "minmax") {
    j["min"] = s.a;
    j["max"] = s.b;
  } else {
    j["mean"] = s.a;
    j["std"] = s.b;
  }
  return j;
}

}  // namespace

// --- Options ------------------------------------------------------------------------------

void WindowOptions::Validate() const {
  if (length < 1 || length > 100000) throw UsageError("window length must be 1..100000 frames");
  if (stride < 1 || stride > 100000) throw UsageError("window stride must be 1..100000 frames");
  if (!(fps >= 0 && fps <= 10000)) throw UsageError("fps must be 0 (the file's own) to 10000");
}

std::vector<int> WindowStarts(int frames, const WindowOptions& options) {
  options.Validate();
  std::vector<int> starts;
  for (int s = 0; s + options.length <= frames; s += options.stride) starts.push_back(s);
  if (options.end_window && !starts.empty() && starts.back() + options.length < frames)
    starts.push_back(frames - options.length);
  if (starts.empty() && options.pad_short && frames > 0 && 2 * frames >= options.length)
    starts.push_back(0);
  return starts;
}

// --- Statistics ---------------------------------------------------------------------------

NormStats ComputeStats(Layout layout, const std::vector<WindowRef>& windows, int length) {
  NormStats s;
  const int D = kFeatureDims;
  if (layout == Layout::Euler70) {
    s.kind = "minmax";
    s.a.assign(D, 0.0);
    s.b.assign(D, 1.0);
    if (windows.empty()) return s;
    std::vector<double> mn(D, 1e300), mx(D, -1e300);
    for (const auto& w : windows)
      for (int t = 0; t < length; ++t) {
        const float* row = w.clip + static_cast<std::size_t>(w.start + t) * D;
        for (int d = 0; d < D; ++d) {
          mn[d] = std::min(mn[d], static_cast<double>(row[d]));
          mx[d] = std::max(mx[d], static_cast<double>(row[d]));
        }
      }
    for (int d = 0; d < D; ++d) {
      s.a[d] = mn[d];
      s.b[d] = mx[d] > mn[d] ? mx[d] : mn[d] + 1.0;
    }
    return s;
  }
  s.kind = "standard";
  s.a.assign(D, 0.0);
  s.b.assign(D, 1.0);
  if (windows.empty()) return s;
  // Two passes in double: mean, then the centred sum of squares (stable for large offsets).
  std::vector<double> sum(D, 0.0), sq(D, 0.0);
  double n = 0;
  for (const auto& w : windows)
    for (int t = 0; t < length; ++t) {
      const float* row = w.clip + static_cast<std::size_t>(w.start + t) * D;
      for (int d = 0; d < D; ++d) sum[d] += row[d];
      n += 1;
    }
  for (int d = 0; d < D; ++d) s.a[d] = sum[d] / n;
  for (const auto& w : windows)
    for (int t = 0; t < length; ++t) {
      const float* row = w.clip + static_cast<std::size_t>(w.start + t) * D;
      for (int d = 0; d < D; ++d) {
        const double e = row[d] - s.a[d];
        sq[d] += e * e;
      }
    }
  for (int d = 0; d < D; ++d) {
    const double sd = std::sqrt(sq[d] / n);
    if (d >= positions70::kContactsBegin) {
      s.a[d] = 0.0;
      s.b[d] = 1.0;
    } else if (sd < 1e-8) {
      s.b[d] = 1.0;
    } else {
      s.b[d] = std::max(sd, 1e-4);
    }
  }
  return s;
}

// --- Building -----------------------------------------------------------------------------

int Dataset::Count(Split s) const {
  int n = 0;
  for (const auto& c : clips)
    if (c.skipped.empty() && c.split == s) n += static_cast<int>(c.starts.size());
  return n;
}

int Dataset::UsedClips() const {
  int n = 0;
  for (const auto& c : clips) n += c.skipped.empty() ? 1 : 0;
  return n;
}

std::vector<std::pair<std::string, std::string>> CollectBvhFiles(
    const std::vector<std::string>& inputs) {
  std::vector<std::pair<std::string, std::string>> out;  // (path, recorded name)
  for (const auto& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      const fs::path root(in);
      for (fs::recursive_directory_iterator
               it(root, fs::directory_options::skip_permission_denied, ec),
           end;
           it != end; it.increment(ec)) {
        if (ec) break;
        if (!it->is_regular_file(ec)) continue;
        const std::string p = it->path().string();
        if (!EndsWithNoCase(p, ".bvh")) continue;
        out.emplace_back(p, it->path().lexically_relative(root).generic_string());
      }
      if (ec) throw IoError(in + ": cannot list: " + ec.message());
    } else if (std::string file, animation;
               fs::is_regular_file(in, ec) ||  // or one animation of a scene file, FILE#NAME
               (SplitSceneAnimation(in, &file, &animation) && fs::is_regular_file(file, ec))) {
      out.emplace_back(in, fs::path(in).generic_string());
    } else {
      throw IoError(in + ": no such file or folder");
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second < b.second : a.first < b.first;
  });
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

namespace {

// DatasetOptions::split_from: the clips `kept` names keep their split there; the others are
// split among themselves. The report counts every clip.
void KeepSplit(const WindowsManifest& kept, const std::vector<std::pair<int, int>>& keys,
               const std::vector<std::string>& names, const std::vector<std::size_t>& used,
               const SplitOptions& options, Dataset* ds) {
  std::map<std::string, Split> split_of;
  for (std::size_t i = 0; i < kept.clip_files.size(); ++i)
    if (kept.clip_splits[i] != Split::None) split_of[kept.clip_files[i]] = kept.clip_splits[i];
  std::vector<std::pair<int, int>> new_keys;
  std::vector<std::string> new_names;
  std::vector<std::size_t> new_used;
  for (std::size_t k = 0; k < used.size(); ++k) {
    const auto it = split_of.find(names[k]);
    if (it != split_of.end()) {
      ds->clips[used[k]].split = it->second;
    } else {
      new_keys.push_back(keys[k]);
      new_names.push_back(names[k]);
      new_used.push_back(used[k]);
    }
  }
  if (new_used.size() == used.size() && !used.empty())
    throw UsageError("--split-from " + kept.dir + ": its manifest names none of the " +
                     std::to_string(used.size()) +
                     " usable clips (give the folder the windows were made from, named alike)");
  SplitReport& r = ds->split_report;
  if (!new_used.empty()) {
    const std::vector<Split> splits = SplitClips(new_keys, new_names, options, &r);
    for (std::size_t k = 0; k < new_used.size(); ++k) ds->clips[new_used[k]].split = splits[k];
  }
  r.clips = {0, 0, 0};
  for (std::size_t i : used) ++r.clips[static_cast<std::size_t>(ds->clips[i].split)];
  r.empty.clear();
  const auto wanted = options.Wanted();
  for (Split s : kSplits)
    if (wanted[static_cast<std::size_t>(s)] && r.clips[static_cast<std::size_t>(s)] == 0)
      r.empty.push_back(s);
}

}  // namespace

Dataset BuildDataset(const std::vector<std::string>& inputs, const DatasetOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  options.windows.Validate();
  options.split.Validate();
  options.labels.Validate();  // early, before any file is read
  if (options.threads < 0 || options.threads > 1024) throw UsageError("threads must be 0..1024");
  WindowsManifest kept;  // split_from, read before any clip is
  if (!options.split_from.empty()) kept = ReadWindowsManifest(options.split_from);
  Dataset ds;
  ds.layout = options.pipeline.features.layout;
  ds.windows = options.windows;
  ds.seed = options.split.seed;
  PipelineOptions pipe = options.pipeline;
  pipe.fps = options.windows.fps;
  const Skeleton canonical = TargetSkeleton(LayoutTarget(ds.layout));
  const int extra = RootExtraDims(ds.layout);

  const auto files = CollectBvhFiles(inputs);
  ds.clips.resize(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    DatasetClip& c = ds.clips[i];
    c.path = files[i].first;
    c.file = files[i].second;
    c.labels = ParseLabels(c.path, options.labels);
    if (IsSkippedDuplicate(c.path))
      c.skipped = "Emilya *zyx.bvh duplicate (skipped as the authors did)";
  }

  int threads = ResolveThreads(options.threads);
  threads = std::max(1, std::min<int>(threads, static_cast<int>(files.size())));
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  std::vector<StageTimes> per_thread(static_cast<std::size_t>(threads));
  ParallelFor(threads, ds.clips.size(), [&](std::size_t i, int tid) {
    StageTimes& tm = per_thread[static_cast<std::size_t>(tid)];
    {
      DatasetClip& c = ds.clips[i];
      if (c.skipped.empty()) {
        try {
          const double t0 = ThreadCpuSeconds();
          Skeleton sk;
          Motion m;
          {
            const BvhDocument doc = ReadMotionFile(c.path);
            ToSkeletonMotion(doc, &sk, &m);
          }
          c.source_fps = m.fps();
          tm.source_frames += m.num_frames;
          const double t1 = ThreadCpuSeconds();
          const Motion canon = ToCanonical(sk, m, pipe);
          const double t2 = ThreadCpuSeconds();
          const FeatureClip fc = ExtractFeatureClip(canonical, canon, pipe.features);
          const double t3 = ThreadCpuSeconds();
          c.frames = fc.num_frames();
          tm.frames += c.frames;
          c.features.assign(fc.frames.data(), fc.frames.data() + fc.frames.size());
          if (extra > 0 && fc.root_extra.cols() == extra && fc.root_extra.rows() == c.frames) {
            c.root_extra.assign(fc.root_extra.data(), fc.root_extra.data() + fc.root_extra.size());
          } else if (extra > 0) {
            c.root_extra.assign(static_cast<std::size_t>(c.frames) * extra, 0.0f);
          }
          tm.read_s += t1 - t0;
          tm.retarget_s += t2 - t1;
          tm.features_s += t3 - t2;
        } catch (const std::exception& e) {
          c.skipped = e.what();
          c.features.clear();
          c.root_extra.clear();
        }
      }
      const int d = done.fetch_add(1) + 1;
      if (options.progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        options.progress(d, static_cast<int>(ds.clips.size()));
      }
    }
  });
  for (const auto& t : per_thread) {
    ds.times.read_s += t.read_s;
    ds.times.retarget_s += t.retarget_s;
    ds.times.features_s += t.features_s;
    ds.times.source_frames += t.source_frames;
    ds.times.frames += t.frames;
  }

  // Windows, labels, split.
  std::set<std::string> contents, styles, rates;
  for (auto& c : ds.clips) {
    if (!c.skipped.empty()) continue;
    c.starts = WindowStarts(c.frames, options.windows);
    if (c.starts.empty()) {
      c.skipped = "shorter than a window of " + std::to_string(options.windows.length) + " frames";
      if (options.windows.pad_short) c.skipped += " (--pad-short pads from half a window)";
      c.features.clear();
      c.root_extra.clear();
      continue;
    }
    if (c.frames < options.windows.length) {  // pad_short: hold the last frame
      c.padded = options.windows.length - c.frames;
      const std::size_t last = static_cast<std::size_t>(c.frames - 1);
      const auto hold = [&](std::vector<float>* rows, std::size_t width) {
        // Grown first, then copied within: a vector's insert may not read from itself.
        rows->resize(static_cast<std::size_t>(options.windows.length) * width);
        for (int k = 0; k < c.padded; ++k)
          std::copy_n(rows->begin() + static_cast<std::ptrdiff_t>(last * width), width,
                      rows->begin() + static_cast<std::ptrdiff_t>((last + 1 + k) * width));
      };
      hold(&c.features, kFeatureDims);
      if (extra > 0) hold(&c.root_extra, static_cast<std::size_t>(extra));
    }
    if (!c.labels.content.empty()) contents.insert(c.labels.content);
    if (!c.labels.style.empty()) styles.insert(c.labels.style);
  }
  ds.content_names.assign(contents.begin(), contents.end());
  ds.style_names.assign(styles.begin(), styles.end());
  std::vector<std::pair<int, int>> keys;
  std::vector<std::string> names;
  std::vector<std::size_t> used;
  double rate = -1;
  bool mixed = false;
  for (std::size_t i = 0; i < ds.clips.size(); ++i) {
    DatasetClip& c = ds.clips[i];
    if (!c.skipped.empty()) continue;
    auto index_of = [](const std::vector<std::string>& v, const std::string& s) {
      if (s.empty()) return -1;
      return static_cast<int>(std::lower_bound(v.begin(), v.end(), s) - v.begin());
    };
    c.content = index_of(ds.content_names, c.labels.content);
    c.style = index_of(ds.style_names, c.labels.style);
    keys.emplace_back(c.content, c.style);
    names.push_back(c.file);
    used.push_back(i);
    if (rate < 0) rate = c.source_fps;
    if (std::fabs(c.source_fps - rate) > 1e-6) mixed = true;
  }
  ds.fps = options.windows.fps > 0 ? options.windows.fps : (mixed || rate < 0 ? 0.0 : rate);
  if (options.split_from.empty()) {
    const std::vector<Split> splits = SplitClips(keys, names, options.split, &ds.split_report);
    for (std::size_t k = 0; k < used.size(); ++k) ds.clips[used[k]].split = splits[k];
  } else {
    KeepSplit(kept, keys, names, used, options.split, &ds);
  }

  std::vector<WindowRef> train;
  for (const auto& c : ds.clips)
    if (c.skipped.empty() && c.split == Split::Train)
      for (int s : c.starts) train.push_back({c.features.data(), s});
  ds.stats = ComputeStats(ds.layout, train, options.windows.length);
  ds.times.wall_s = Seconds(t_start, std::chrono::steady_clock::now());
  return ds;
}

void WriteWindows(const Dataset& ds, const std::string& out_dir) {
  if (ds.UsedClips() == 0) throw Error("no usable clips: nothing to write");
  const int T = ds.windows.length;
  const int D = kFeatureDims;
  const int extra = RootExtraDims(ds.layout);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw IoError(out_dir + ": cannot create: " + ec.message());
  // Manifest clip index of each used clip.
  std::vector<int> clip_index(ds.clips.size(), -1);
  int next = 0;
  for (std::size_t i = 0; i < ds.clips.size(); ++i)
    if (ds.clips[i].skipped.empty()) clip_index[i] = next++;
  json counts = json::object();
  for (Split s : kSplits) {
    const std::string dir = (fs::path(out_dir) / SplitName(s)).string();
    fs::create_directories(dir, ec);
    if (ec) throw IoError(dir + ": cannot create: " + ec.message());
    // Temporaries a killed run left beside these files (their writers are gone).
    for (const char* name : {"windows.npy", "root_extra.npy", "labels.npy", "provenance.npy"})
      RemoveStaleTemporaries(dir + "/" + name);
    const int n = ds.Count(s);
    counts[SplitName(s)] = n;
    std::vector<std::int32_t> labels, prov;
    labels.reserve(static_cast<std::size_t>(n) * 2);
    prov.reserve(static_cast<std::size_t>(n) * 2);
    NpyStreamWriter w(dir + "/windows.npy", NpyType::Float32, {n, T, D});
    std::unique_ptr<NpyStreamWriter> wx;
    if (extra > 0)
      wx = std::make_unique<NpyStreamWriter>(dir + "/root_extra.npy", NpyType::Float32,
                                             std::vector<std::int64_t>{n, T, extra});
    for (std::size_t i = 0; i < ds.clips.size(); ++i) {
      const DatasetClip& c = ds.clips[i];
      if (!c.skipped.empty() || c.split != s) continue;
      for (int st : c.starts) {
        w.Write(c.features.data() + static_cast<std::size_t>(st) * D,
                static_cast<std::size_t>(T) * D * sizeof(float));
        if (wx)
          wx->Write(c.root_extra.data() + static_cast<std::size_t>(st) * extra,
                    static_cast<std::size_t>(T) * extra * sizeof(float));
        labels.push_back(c.content);
        labels.push_back(c.style);
        prov.push_back(clip_index[i]);
        prov.push_back(st);
      }
    }
    w.Commit();
    if (wx) wx->Commit();
    WriteNpy(dir + "/labels.npy", NpyType::Int32, {n, 2}, labels.data());
    WriteNpy(dir + "/provenance.npy", NpyType::Int32, {n, 2}, prov.data());
  }
  json m;
  m["format"] = "mocap-windows";
  m["version"] = 1;
  m["layout"] = std::string(LayoutName(ds.layout));
  m["layout_version"] = LayoutVersion(ds.layout);
  m["fps"] = ds.fps;
  m["window"] = T;
  m["stride"] = ds.windows.stride;
  m["pad_short"] = ds.windows.pad_short;
  m["end_window"] = ds.windows.end_window;
  m["dims"] = D;
  m["root_extra_dims"] = extra;
  m["labels"] = {{"content", ds.content_names}, {"style", ds.style_names}};
  json clips = json::array();
  json skipped = json::array();
  for (const auto& c : ds.clips) {
    if (!c.skipped.empty()) {
      json e = {{"file", c.file}, {"reason", c.skipped}};
      if (c.frames > 0) {
        // Too short for a window: no split holds it, but its length and labels say how long
        // that activity lasts in that style (the cells' durations, style::CellTable::frames).
        e["frames"] = c.frames;
        if (!c.labels.content.empty()) e["content"] = c.labels.content;
        if (!c.labels.style.empty()) e["style"] = c.labels.style;
      }
      skipped.push_back(std::move(e));
      continue;
    }
    json e = {{"file", c.file},
              {"split", SplitName(c.split)},
              {"content", c.content},
              {"style", c.style},
              {"frames", c.frames},
              {"windows", c.starts.size()},
              {"source_fps", c.source_fps},
              {"label_source", c.labels.source}};
    if (c.padded > 0) e["padded"] = c.padded;
    if (!c.labels.take.empty()) e["take"] = c.labels.take;
    if (!c.labels.actor.empty()) e["actor"] = c.labels.actor;
    clips.push_back(std::move(e));
  }
  m["clips"] = std::move(clips);
  m["skipped"] = std::move(skipped);
  m["counts"] = counts;
  m["seed"] = ds.seed;
  m["stats"] = StatsJson(ds.stats);
  WriteFileAtomic((fs::path(out_dir) / "manifest.json").string(), m.dump(1) + "\n");
}

}  // namespace mocap
