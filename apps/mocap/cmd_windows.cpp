// mocap windows DIR_OR_FILES... -o OUT/ : BVH clips to labelled feature windows on disk.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "batch.h"
#include "command.h"
#include "mocap/windows.h"

namespace mocap_cli {
namespace {

struct WindowsCli {
  std::vector<std::string> inputs;
  std::string out;
  std::string layout = "positions70";
  int window = 200;
  int stride = 20;
  double fps = 0;
  std::uint64_t seed = 1;
  std::string split = "60/20/20";
  std::string pattern;
  bool no_json_labels = false;
  bool pad_short = false;
  bool end_window = false;
  std::string split_from;
};

// "TRAIN/VAL/TEST" in percent (summing to 100) or as fractions (summing to 1).
void ParseSplitFractions(const std::string& text, mocap::SplitOptions* split) {
  const auto bad = [&](const std::string& why) {
    return mocap::UsageError("--split '" + text + "': " + why +
                             " (want TRAIN/VAL/TEST percentages summing to 100, e.g. 60/20/20, "
                             "or 80/20/0 for no test split)");
  };
  double v[3];
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = i < 2 ? text.find('/', pos) : text.size();
    if (end == std::string::npos) throw bad("three numbers needed");
    const std::string part = text.substr(pos, end - pos);
    std::size_t used = 0;
    try {
      v[i] = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (part.empty() || used != part.size() || !std::isfinite(v[i]) || v[i] < 0)
      throw bad("'" + part + "' is not a number >= 0");
    pos = end + 1;
  }
  const double sum = v[0] + v[1] + v[2];
  double scale = 0;
  if (std::fabs(sum - 100) < 1e-6)
    scale = 100;
  else if (std::fabs(sum - 1) < 1e-9)
    scale = 1;
  else
    throw bad("the parts sum to " + std::to_string(sum));
  if (!(v[0] > 0)) throw bad("the training split cannot be empty");
  split->train = v[0] / scale;
  split->val = v[1] / scale;
  if (v[2] == 0) split->val = 1.0 - split->train;  // exactly no test split
}

std::string Rate(double frames, double seconds) {
  std::ostringstream s;
  if (seconds <= 0) return "-";
  s << std::fixed << std::setprecision(0) << frames / seconds;
  return s.str();
}

int RunWindows(const WindowsCli& o, const Common& common) {
  using namespace mocap;
  DatasetOptions opts;
  opts.pipeline.features.layout = ParseLayout(o.layout);
  opts.windows.length = o.window;
  opts.windows.stride = o.stride;
  opts.windows.fps = o.fps;
  opts.windows.pad_short = o.pad_short;
  opts.windows.end_window = o.end_window;
  opts.split.seed = o.seed;
  opts.split_from = o.split_from;
  ParseSplitFractions(o.split, &opts.split);
  opts.labels.pattern = o.pattern;
  opts.labels.json_labels = !o.no_json_labels;
  opts.threads = common.threads;
  opts.windows.Validate();
  ProgressBar bar(!common.quiet, "files");
  opts.progress = [&bar](int done, int total) { bar.Update(done, total); };
  const auto t0 = std::chrono::steady_clock::now();
  const Dataset ds = BuildDataset(o.inputs, opts);
  const auto t1 = std::chrono::steady_clock::now();
  const bool usable = ds.UsedClips() > 0;
  const SplitReport& sr = ds.split_report;
  if (usable && !sr.warning.empty() && !common.quiet)
    std::cerr << "mocap windows: warning: split: " << sr.warning << "\n";
  if (usable && !sr.empty.empty()) {
    // A wanted split without a clip would give a folder that trains or evaluates on nothing.
    std::string names;
    for (Split s : sr.empty) names += std::string(names.empty() ? "" : " and ") + SplitName(s);
    std::cerr << "mocap windows: the " << names << " split" << (sr.empty.size() > 1 ? "s" : "")
              << " would be empty: " << ds.UsedClips() << " usable clip"
              << (ds.UsedClips() == 1 ? "" : "s") << " gave train " << sr.clips[0] << ", val "
              << sr.clips[1] << ", test " << sr.clips[2]
              << " clips; add clips, or ask for no such split with --split (e.g. --split 80/20/0 "
                 "for no test split); nothing written\n";
    return kBadInput;
  }
  if (usable) WriteWindows(ds, o.out);
  const auto t2 = std::chrono::steady_clock::now();
  const double build_s = std::chrono::duration<double>(t1 - t0).count();
  const double write_s = std::chrono::duration<double>(t2 - t1).count();
  const double wall_s = std::chrono::duration<double>(t2 - t0).count();

  // Summary.
  std::map<std::string, std::vector<std::string>> skipped;  // reason -> files
  int unlabelled = 0;
  for (const auto& c : ds.clips) {
    if (!c.skipped.empty()) {
      // Group by the reason without a leading file path.
      std::string reason = c.skipped;
      if (reason.rfind(c.path, 0) == 0) reason = reason.substr(c.path.size());
      while (!reason.empty() && (reason[0] == ':' || reason[0] == ' ')) reason.erase(0, 1);
      skipped[reason].push_back(c.file);
    } else if (c.content < 0 || c.style < 0) {
      ++unlabelled;
    }
  }
  // Windows per split and label.
  const int nc = static_cast<int>(ds.content_names.size());
  const int ns = static_cast<int>(ds.style_names.size());
  std::vector<std::array<int, 3>> by_content(static_cast<std::size_t>(nc + 1), {0, 0, 0});
  std::vector<std::array<int, 3>> by_style(static_cast<std::size_t>(ns + 1), {0, 0, 0});
  std::array<int, 3> clips_per_split{0, 0, 0};
  int padded = 0, ended = 0;  // ended: clips given a window ending on their last frame
  for (const auto& c : ds.clips) {
    if (!c.skipped.empty()) continue;
    padded += c.padded > 0;
    ended += c.starts.size() > 1 && c.starts.back() % o.stride != 0;
    const int s = static_cast<int>(c.split);
    const int n = static_cast<int>(c.starts.size());
    clips_per_split[static_cast<std::size_t>(s)]++;
    by_content[static_cast<std::size_t>(c.content < 0 ? nc : c.content)]
              [static_cast<std::size_t>(s)] += n;
    by_style[static_cast<std::size_t>(c.style < 0 ? ns : c.style)][static_cast<std::size_t>(s)] +=
        n;
  }
  const auto& t = ds.times;
  if (common.json) {
    nlohmann::ordered_json j;
    j["out"] = o.out;
    j["files"] = ds.clips.size();
    j["clips"] = ds.UsedClips();
    j["unlabelled"] = unlabelled;
    j["padded"] = padded;
    j["end_windows"] = ended;
    j["windows"] = {{"train", ds.Count(Split::Train)},
                    {"val", ds.Count(Split::Val)},
                    {"test", ds.Count(Split::Test)}};
    j["clips_per_split"] = {
        {"train", clips_per_split[0]}, {"val", clips_per_split[1]}, {"test", clips_per_split[2]}};
    j["split"] = {{"train", opts.split.train},
                  {"val", opts.split.val},
                  {"test", std::max(0.0, 1.0 - opts.split.train - opts.split.val)},
                  {"strata", sr.strata},
                  {"small_strata", sr.small_strata},
                  {"clips_by_content", sr.content_clips},
                  {"plain_clips", sr.plain_clips}};
    j["warnings"] = nlohmann::ordered_json::array();
    if (!sr.warning.empty()) j["warnings"].push_back("split: " + sr.warning);
    nlohmann::ordered_json lc, ls;
    for (int i = 0; i <= nc; ++i) {
      const auto& v = by_content[static_cast<std::size_t>(i)];
      if (i == nc && v[0] + v[1] + v[2] == 0) continue;
      lc[i == nc ? std::string("(unknown)") : ds.content_names[static_cast<std::size_t>(i)]] = v;
    }
    for (int i = 0; i <= ns; ++i) {
      const auto& v = by_style[static_cast<std::size_t>(i)];
      if (i == ns && v[0] + v[1] + v[2] == 0) continue;
      ls[i == ns ? std::string("(unknown)") : ds.style_names[static_cast<std::size_t>(i)]] = v;
    }
    j["windows_per_content"] = lc;
    j["windows_per_style"] = ls;
    nlohmann::ordered_json sk = nlohmann::ordered_json::object();
    for (const auto& [reason, files] : skipped) sk[reason] = files;
    j["skipped"] = sk;
    j["seconds"] = {{"read", t.read_s},      {"retarget", t.retarget_s}, {"features", t.features_s},
                    {"build_wall", build_s}, {"write_wall", write_s},    {"wall", wall_s}};
    j["frames"] = {{"source", t.source_frames}, {"output", t.frames}};
    j["frames_per_s"] = {{"read", t.read_s > 0 ? t.source_frames / t.read_s : 0.0},
                         {"retarget", t.retarget_s > 0 ? t.frames / t.retarget_s : 0.0},
                         {"features", t.features_s > 0 ? t.frames / t.features_s : 0.0},
                         {"overall_wall", wall_s > 0 ? t.source_frames / wall_s : 0.0}};
    std::cout << j.dump(2) << "\n";
  } else if (!common.quiet) {
    std::ostream& os = std::cout;
    os << "clips: " << ds.UsedClips() << " used of " << ds.clips.size() << " files";
    if (unlabelled) os << " (" << unlabelled << " without labels)";
    if (padded) os << "; " << padded << " short clip" << (padded == 1 ? "" : "s") << " padded";
    if (o.end_window) os << "; " << ended << " given a window ending on their last frame";
    os << "\nwindows (" << o.window << " frames, stride " << o.stride << ", "
       << (ds.fps > 0 ? std::to_string(static_cast<int>(ds.fps + 0.5)) + " fps" : "mixed fps")
       << ", " << o.layout << "): train " << ds.Count(Split::Train) << " (" << clips_per_split[0]
       << " clips), val " << ds.Count(Split::Val) << " (" << clips_per_split[1] << "), test "
       << ds.Count(Split::Test) << " (" << clips_per_split[2] << ")\n";
    auto table = [&](const char* title, const std::vector<std::string>& names,
                     const std::vector<std::array<int, 3>>& rows) {
      os << title << ":\n";
      for (std::size_t i = 0; i < rows.size(); ++i) {
        const auto& v = rows[i];
        if (i == names.size() && v[0] + v[1] + v[2] == 0) continue;
        os << "  " << std::left << std::setw(22) << (i < names.size() ? names[i] : "(unknown)")
           << std::right << std::setw(7) << v[0] << std::setw(7) << v[1] << std::setw(7) << v[2]
           << "\n";
      }
    };
    os << "  " << std::left << std::setw(22) << "" << std::right << std::setw(7) << "train"
       << std::setw(7) << "val" << std::setw(7) << "test"
       << "\n";
    table("windows per content", ds.content_names, by_content);
    table("windows per style", ds.style_names, by_style);
    if (!skipped.empty()) {
      os << "skipped:\n";
      for (const auto& [reason, files] : skipped) {
        os << "  " << files.size() << " clip" << (files.size() == 1 ? "" : "s") << ", " << reason
           << ": " << files[0];
        for (std::size_t i = 1; i < files.size() && i < 3; ++i) os << ", " << files[i];
        if (files.size() > 3) os << ", ...";
        os << "\n";
      }
    }
    os << std::fixed << std::setprecision(2) << "time: " << wall_s << " s wall (build " << build_s
       << " s, write " << write_s << " s); per stage (CPU seconds, frames/s): read " << t.read_s
       << " s " << Rate(t.source_frames, t.read_s) << ", retarget " << t.retarget_s << " s "
       << Rate(t.frames, t.retarget_s) << ", features " << t.features_s << " s "
       << Rate(t.frames, t.features_s) << "\n";
    if (usable) os << "wrote " << o.out << "/manifest.json\n";
  }
  if (!usable) {
    std::cerr << "mocap windows: no usable clips in the input\n";
    return kBadInput;
  }
  return kOk;
}

const Registrar reg(40, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<WindowsCli>();
  auto* sub = app.add_subcommand(
      "windows", "BVH clips to labelled 70-number feature windows (NumPy .npy + manifest.json)");
  sub->add_option("inputs", o->inputs, "BVH files and folders (searched recursively)")->required();
  sub->add_option("-o,--out", o->out, "output folder")->required();
  sub->add_option("--layout", o->layout, "feature layout: positions70 or euler70")
      ->capture_default_str();
  sub->add_option("--window", o->window, "frames per window")->capture_default_str();
  sub->add_option("--stride", o->stride, "frames between window starts")->capture_default_str();
  sub->add_option("--fps", o->fps, "resample to this rate first (0 = each file's own)")
      ->capture_default_str();
  sub->add_option("--seed", o->seed, "seed of the split")->capture_default_str();
  sub->add_option("--split", o->split,
                  "TRAIN/VAL/TEST percentages of the clips; a 0 asks for that split to be empty "
                  "(e.g. 80/20/0), otherwise an empty split is an error")
      ->capture_default_str();
  sub->add_option("--pattern", o->pattern,
                  "label pattern instead of the built-in rules, e.g. '{content}_{style}_{take}' "
                  "or '{content}/{style}/{actor}/{*}'");
  sub->add_flag("--no-json-labels", o->no_json_labels,
                "ignore Bandai-Namco label files (.json beside a clip)");
  sub->add_flag("--pad-short", o->pad_short,
                "a clip shorter than a window but at least half as long gives one window, its "
                "last frame held (as transfer and classify read a short clip); the manifest "
                "gives each such clip's held frames as \"padded\"");
  sub->add_flag("--end-window", o->end_window,
                "one more window ending on each clip's last frame where the stride stops short "
                "of it, so that no frame is left out (up to stride - 1 a clip otherwise): the "
                "clips' ends are trained and judged as `mocap transfer` meets them");
  sub->add_option("--split-from", o->split_from,
                  "keep the split of this earlier windows folder: its clips stay in their "
                  "split, the clips it does not name are split among themselves");
  sub->add_option("-j,--threads", common.threads, "worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  sub->add_flag("--json", common.json, "print the summary as JSON on standard output");
  sub->add_flag("-q,--quiet", common.quiet, "no progress bar and no summary");
  sub->footer(
      "Examples:\n"
      "  mocap windows data/bandai/ -o windows/ --window 60 --stride 10 --fps 30\n"
      "  mocap windows samples/generated/ -o win/ --window 30 --stride 5\n"
      "  python3 -c \"import numpy as np, json; w = np.load('windows/train/windows.npy'); "
      "print(w.shape)\"\n"
      "Labels come from the file name (Bandai-Namco dataset-2_{content}_{style}_{take}, synth_*,\n"
      "Xia {style}_{content}_{take}), Emilya folders {Activity}/{Emotion}/{Actor}/, a .json label\n"
      "file beside the clip, or --pattern. Windows never cross clips; the split is by clip,\n"
      "stratified by (content, style); where a stratum has too few clips to give every split\n"
      "one, its clips are split by content, then as plain clips (with a warning). Statistics\n"
      "come from the training split only.\n"
      "Exit status 1 when no clip is usable, or when a split not asked to be empty (--split)\n"
      "would get no clip.");
  return Command{sub, [o, &common] { return RunWindows(*o, common); }};
});

}  // namespace
}  // namespace mocap_cli
