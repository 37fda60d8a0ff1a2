// mocap decode WINDOWS_DIR_OR_NPY -o OUT.bvh : one window of 70-number frames back to BVH.
#include <Eigen/Core>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/gltf.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "mocap/retarget.h"
#include "mocap/scene.h"
#include "mocap/windows.h"

namespace mocap_cli {
namespace {

namespace fs = std::filesystem;

struct DecodeCli {
  std::string input;
  std::string out;
  std::string split = "test";
  int index = 0;
  std::string layout;  // "" = from the manifest, else positions70
  double fps = 0;      // 0 = from the manifest, else 30
  bool no_pin = false;
  std::string rig;  // --rig FILE.bvh: written on that BVH's skeleton ("" = mocap21)
};

// Frames (T x 70, row-major) of window `index` from an N x T x 70 or T x 70 float array.
std::vector<float> Pick(const mocap::NpyArray& a, int index, int dims, const std::string& what,
                        int* frames, int* count) {
  if (a.type != mocap::NpyType::Float32 && a.type != mocap::NpyType::Float64)
    throw mocap::Error(what + ": want a float32 or float64 array");
  std::int64_t n = 1, t = 0;
  if (a.shape.size() == 3 && a.shape[2] == dims) {
    n = a.shape[0];
    t = a.shape[1];
  } else if (a.shape.size() == 2 && a.shape[1] == dims) {
    t = a.shape[0];
  } else {
    throw mocap::Error(what + ": want N x T x " + std::to_string(dims) + " or T x " +
                       std::to_string(dims));
  }
  *count = static_cast<int>(n);
  if (index < 0 || index >= n)
    throw mocap::UsageError("--index " + std::to_string(index) + " is out of range (" +
                            std::to_string(n) + " windows)");
  *frames = static_cast<int>(t);
  std::vector<float> out(static_cast<std::size_t>(t * dims));
  const std::size_t off = static_cast<std::size_t>(index) * out.size();
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] =
        a.type == mocap::NpyType::Float32 ? a.f32()[off + i] : static_cast<float>(a.f64()[off + i]);
  return out;
}

int RunDecode(const DecodeCli& o, const Common& common) {
  using namespace mocap;
  OutputFormat("decode", o.out, {".bvh", ".glb", ".gltf"}, ".bvh");  // refuses another extension
  FeatureClip clip;
  std::vector<float> rows, extra_rows;
  int frames = 0, count = 0;
  std::string from;
  std::error_code ec;
  if (fs::is_directory(o.input, ec)) {
    const WindowSet w = LoadWindows(o.input, ParseSplit(o.split));
    const WindowsManifest& m = w.manifest;
    clip.layout = m.layout;
    clip.fps = m.fps;
    count = w.count;
    if (o.index < 0 || o.index >= w.count)
      throw UsageError("--index " + std::to_string(o.index) + " is out of range (" +
                       std::to_string(w.count) + " windows in " + o.split + ")");
    frames = m.length;
    rows.assign(w.window(o.index), w.window(o.index) + static_cast<std::size_t>(frames) * m.dims);
    const int ex = RootExtraDims(m.layout);
    if (ex > 0 && !w.root_extra.empty())
      extra_rows.assign(
          w.root_extra.begin() + static_cast<std::ptrdiff_t>(o.index) * frames * ex,
          w.root_extra.begin() + static_cast<std::ptrdiff_t>(o.index + 1) * frames * ex);
    const int c = w.provenance[static_cast<std::size_t>(o.index) * 2];
    from = (c >= 0 && c < static_cast<int>(m.clip_files.size()) ? m.clip_files[c] : "?") +
           " frame " + std::to_string(w.provenance[static_cast<std::size_t>(o.index) * 2 + 1]);
  } else {
    // A bare .npy: layout and rate from a manifest one or two folders up, or the flags.
    const fs::path p(o.input);
    for (const fs::path& dir : {p.parent_path(), p.parent_path().parent_path()}) {
      if (!fs::is_regular_file(dir / "manifest.json", ec)) continue;
      const WindowsManifest m = ReadWindowsManifest(dir.string());
      clip.layout = m.layout;
      clip.fps = m.fps;
      break;
    }
    rows = Pick(ReadNpy(o.input), o.index, kFeatureDims, o.input, &frames, &count);
    const fs::path extra = p.parent_path() / "root_extra.npy";
    const int ex = RootExtraDims(clip.layout);
    if (ex > 0 && fs::is_regular_file(extra, ec)) {
      int f2 = 0, c2 = 0;
      extra_rows = Pick(ReadNpy(extra.string()), o.index, ex, extra.string(), &f2, &c2);
      if (f2 != frames) extra_rows.clear();
    }
    from = o.input + " window " + std::to_string(o.index);
  }
  if (!o.layout.empty()) clip.layout = ParseLayout(o.layout);
  if (o.fps > 0) clip.fps = o.fps;
  if (!(clip.fps > 0)) clip.fps = 30.0;
  if (!HasSkeleton(clip.layout))
    throw UsageError(from + ": the custom layout has no skeleton to decode onto");
  clip.frames = Eigen::Map<const FeatureMatrix>(rows.data(), frames, kFeatureDims);
  const int ex = RootExtraDims(clip.layout);
  if (ex > 0 && extra_rows.size() == static_cast<std::size_t>(frames) * ex)
    clip.root_extra = Eigen::Map<const FeatureMatrix>(extra_rows.data(), frames, ex);
  FeatureOptions fo;
  fo.pin_feet = !o.no_pin;
  DecodeReport report;
  if (o.rig.empty()) {
    WriteFeatureClip(clip, fo, o.out, &report);
  } else {
    const BvhDocument rig = ReadMotionFile(o.rig);
    NamingFileOnError(o.rig, &rig, [&] {
      WriteFeatureClipOnRig(clip, fo, o.out, rig, nullptr, nullptr, &report);
    });
  }
  nlohmann::ordered_json j;
  j["out"] = o.out;
  j["from"] = from;
  j["layout"] = std::string(LayoutName(clip.layout));
  j["frames"] = frames;
  j["fps"] = clip.fps;
  j["windows"] = count;
  j["rig"] = o.rig.empty() ? std::string("canonical") : o.rig;
  j["slide_before_cm"] = report.slide_before_cm;
  j["slide_after_cm"] = report.slide_after_cm;
  j["ik_mean_cm"] = report.ik_mean_cm;
  j["ik_worst_cm"] = report.ik_worst_cm;
  // With `-o -` the BVH is standard output, so Report puts the JSON on standard error.
  Report(common, j,
         "wrote " + o.out + ": " + std::to_string(frames) + " frames at " + NumberText(clip.fps) +
             " fps (" + std::string(LayoutName(clip.layout)) + ", " + from + "); foot sliding " +
             NumberText(report.slide_before_cm) + " -> " + NumberText(report.slide_after_cm) +
             " cm per contact frame",
         o.out);
  return kOk;
}

const Registrar reg(41, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<DecodeCli>();
  auto* sub =
      app.add_subcommand("decode", "One window of 70-number frames back to a BVH or glTF file");
  sub->add_option("input", o->input, "windows folder (mocap windows -o) or an .npy of frames")
      ->required();
  sub->add_option("-o,--out", o->out, "output .bvh ('-' = standard output), .glb or .gltf")
      ->required();
  sub->add_option("--split", o->split, "split of a windows folder: train, val, test")
      ->capture_default_str();
  sub->add_option("-i,--index", o->index, "window index")->capture_default_str();
  sub->add_option("--layout", o->layout, "layout when there is no manifest (default positions70)");
  sub->add_option("--fps", o->fps, "frame rate when there is no manifest (default 30)");
  sub->add_flag("--no-pin", o->no_pin, "do not pin feet on contact frames");
  sub->add_option("--rig", o->rig,
                  "write onto the skeleton of this BVH (positions70; mocap retarget --to) instead "
                  "of mocap21");
  sub->add_flag("--json", common.json,
                "print a JSON report (on standard error when -o - writes the BVH to standard "
                "output)");
  sub->add_flag("-q,--quiet", common.quiet, "print nothing");
  sub->footer(
      "Examples:\n"
      "  mocap decode windows/ --split test --index 3 -o w3.bvh\n"
      "  mocap decode generated.npy --index 0 -o out.bvh --fps 30\n"
      "  mocap decode windows/ --split test --index 3 -o w3.glb\n"
      "An .npy may hold N x T x 70 or T x 70 frames in physical units (not normalized).");
  return Command{sub, [o, &common] { return RunDecode(*o, common); }};
});

}  // namespace
}  // namespace mocap_cli
