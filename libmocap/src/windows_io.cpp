// Reading a windows folder: the manifest's one set of rules, and a split's arrays
// (mocap/windows.h, docs/formats.md).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "mocap/windows.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::vector<double> Numbers(const json& stats, const char* key, int dims, const std::string& path) {
  const auto v = stats.at(key).get<std::vector<double>>();
  if (static_cast<int>(v.size()) != dims)
    throw ParseError(path, 0, 0,
                     std::string("manifest: stats.") + key + " must hold " + std::to_string(dims) +
                         " numbers, not " + std::to_string(v.size()));
  for (double x : v)
    if (!std::isfinite(x))
      throw ParseError(path, 0, 0, std::string("manifest: stats.") + key + " is not finite");
  return v;
}

std::vector<std::string> Names(const json& labels, const char* key) {
  if (!labels.contains(key)) return {};
  return labels.at(key).get<std::vector<std::string>>();
}

}  // namespace

WindowsManifest ReadWindowsManifest(const std::string& dir) {
  WindowsManifest w;
  w.dir = dir;
  w.path = (fs::path(dir) / "manifest.json").string();
  std::error_code ec;
  if (!fs::is_regular_file(w.path, ec))
    throw IoError(dir + ": not a windows folder (no manifest.json; see `mocap windows`)");
  json m;
  try {
    m = json::parse(ReadFileToString(w.path));
  } catch (const json::parse_error& e) {
    throw ParseError(w.path, 0, 0, std::string("not valid JSON: ") + e.what());
  }
  const std::string& path = w.path;
  try {
    if (!m.is_object() || m.value("format", std::string()) != "mocap-windows")
      throw ParseError(path, 0, 0, "not a mocap-windows manifest (format)");
    if (m.value("version", 0) != 1)
      throw ParseError(path, 0, 0,
                       "manifest version " + m.value("version", json()).dump() +
                           " is not supported (this build reads version 1)");
    try {
      w.layout = ParseLayout(m.at("layout").get<std::string>());
    } catch (const UsageError& e) {
      throw ParseError(path, 0, 0, std::string("manifest: ") + e.what());
    }
    w.layout_version = m.value("layout_version", 1);
    w.fps = m.value("fps", 0.0);
    w.length = m.at("window").get<int>();
    w.stride = m.value("stride", 0);
    w.dims = m.value("dims", kFeatureDims);
    w.seed = m.value("seed", std::uint64_t{1});
    if (m.contains("labels")) {
      w.content_names = Names(m["labels"], "content");
      w.style_names = Names(m["labels"], "style");
    }
    if (m.contains("clips"))
      for (const auto& c : m.at("clips")) {
        w.clip_files.push_back(c.at("file").get<std::string>());
        const std::string split = c.value("split", std::string());
        try {
          w.clip_splits.push_back(split.empty() ? Split::None : ParseSplit(split));
        } catch (const UsageError& e) {
          throw ParseError(path, 0, 0, "manifest: clip " + w.clip_files.back() + ": " + e.what());
        }
        w.clip_frames.push_back(c.value("frames", 0));
        w.clip_contents.push_back(c.value("content", -1));
        w.clip_styles.push_back(c.value("style", -1));
      }
    if (m.contains("skipped") && m.at("skipped").is_array())
      for (const auto& c : m.at("skipped")) {
        if (!c.is_object()) continue;
        if (!c.contains("frames")) {
          // A manifest written before the short clips' lengths were kept.
          if (c.value("reason", std::string()).rfind("shorter than", 0) == 0)
            w.short_lengths_known = false;
          continue;
        }
        auto index = [&](const char* key, const std::vector<std::string>& names) {
          const std::string name = c.value(key, std::string());
          const auto it = std::find(names.begin(), names.end(), name);
          return name.empty() || it == names.end() ? -1 : static_cast<int>(it - names.begin());
        };
        w.short_frames.push_back(c.value("frames", 0));
        w.short_contents.push_back(index("content", w.content_names));
        w.short_styles.push_back(index("style", w.style_names));
      }
    if (w.length < 1) throw ParseError(path, 0, 0, "manifest: window must be >= 1 frames");
    if (w.dims < 1) throw ParseError(path, 0, 0, "manifest: dims must be >= 1");
    if (HasSkeleton(w.layout) && w.dims != kFeatureDims)
      throw ParseError(path, 0, 0,
                       "manifest: " + std::string(LayoutName(w.layout)) + " has " +
                           std::to_string(kFeatureDims) + " dims, not " + std::to_string(w.dims));
    if (!(w.fps >= 0) || !std::isfinite(w.fps))
      throw ParseError(path, 0, 0, "manifest: fps must be a finite number >= 0");
    const json& st = m.at("stats");
    w.stats.kind = st.at("kind").get<std::string>();
    if (w.stats.kind == "standard") {
      w.stats.a = Numbers(st, "mean", w.dims, path);
      w.stats.b = Numbers(st, "std", w.dims, path);
    } else if (w.stats.kind == "minmax") {
      w.stats.a = Numbers(st, "min", w.dims, path);
      w.stats.b = Numbers(st, "max", w.dims, path);
    } else {
      throw ParseError(path, 0, 0,
                       "manifest: unknown stats kind '" + w.stats.kind + "' (standard or minmax)");
    }
  } catch (const json::exception& e) {
    throw ParseError(path, 0, 0, std::string("manifest: ") + e.what());
  }
  return w;
}

WindowSet LoadWindows(const std::string& dir, Split split) {
  WindowSet w;
  w.manifest = ReadWindowsManifest(dir);
  w.split = split;
  const int T = w.manifest.length, D = w.manifest.dims;
  const std::string sdir = (fs::path(dir) / SplitName(split)).string();
  // The windows go straight from the file into place (no whole-file copy: a training set can be
  // hundreds of megabytes).
  const std::string wpath = sdir + "/windows.npy";
  const NpyHeader wh = ReadNpyHeader(wpath);
  if (wh.type != NpyType::Float32 || wh.shape.size() != 3 || wh.shape[1] != T || wh.shape[2] != D)
    throw ParseError(wpath, 0, 0,
                     "want float32 N x " + std::to_string(T) + " x " + std::to_string(D));
  w.count = static_cast<int>(wh.shape[0]);
  const std::size_t values = static_cast<std::size_t>(wh.shape[0]) * T * D;
  {
    std::error_code size_ec;
    const auto bytes = fs::file_size(wpath, size_ec);
    if (size_ec || bytes != wh.data_offset + values * sizeof(float))
      throw ParseError(wpath, 0, 0, "npy data size does not match its shape");
    std::ifstream in(wpath, std::ios::binary);
    in.seekg(static_cast<std::streamoff>(wh.data_offset));
    w.windows.resize(values);
    in.read(reinterpret_cast<char*>(w.windows.data()),
            static_cast<std::streamsize>(values * sizeof(float)));
    if (!in) throw IoError(wpath + ": read failed");
  }
  auto pairs = [&](const std::string& name, std::vector<std::int32_t>* out) {
    const NpyArray a = ReadNpy(sdir + "/" + name);
    if (a.type != NpyType::Int32 || a.shape.size() != 2 || a.shape[0] != w.count || a.shape[1] != 2)
      throw ParseError(sdir + "/" + name, 0, 0, "want int32 " + std::to_string(w.count) + " x 2");
    out->assign(a.i32(), a.i32() + a.size());
  };
  pairs("labels.npy", &w.labels);
  pairs("provenance.npy", &w.provenance);
  const int extra = RootExtraDims(w.manifest.layout);
  std::error_code ec;
  if (extra > 0 && fs::is_regular_file(sdir + "/root_extra.npy", ec)) {
    const NpyArray x = ReadNpy(sdir + "/root_extra.npy");
    if (x.type != NpyType::Float32 || x.shape.size() != 3 || x.shape[0] != w.count ||
        x.shape[1] != T || x.shape[2] != extra)
      throw ParseError(sdir + "/root_extra.npy", 0, 0, "shape does not match windows.npy");
    w.root_extra.assign(x.f32(), x.f32() + x.size());
  }
  return w;
}

}  // namespace mocap
