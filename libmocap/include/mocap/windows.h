// Windows and data sets: labelled BVH clips to fixed-length feature windows on disk.
//
// A data set is a list of BVH clips. Each clip gets labels (content = activity, style =
// emotion, and any take / actor field) from its file name or folder path, is read, retargeted
// onto the layout's canonical skeleton, resampled (WindowOptions::fps) and turned into 70-number
// frames (features.h). Windows of `length` frames start every `stride` frames inside one clip
// and never cross clips; a clip shorter than one window is skipped. Clips are split 60/20/20
// into train / val / test by clip (no clip gives windows to two splits), stratified by
// (content, style), falling back to content and then to plain clips where a stratum is too
// small (SplitClips), and seeded. Normalization statistics come from the training windows only.
//
// On disk (docs/formats.md, format "mocap-windows" version 1): OUT/manifest.json and
// OUT/{train,val,test}/{windows,labels,provenance}.npy, float32 N x T x 70 windows in physical
// units (metres, m/s, rad/s, contact flags 0/1 for positions70; degrees for euler70), int32
// N x 2 labels (content, style; -1 = unknown), int32 N x 2 provenance (clip index into the
// manifest's "clips", start frame). euler70 adds root_extra.npy (float32 N x T x 2, the Hips'
// planar velocity in m/s).
//
// Everything is deterministic: the same inputs and seed give the same bytes for any number of
// threads.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mocap/features.h"

namespace mocap {

// --- Labels -------------------------------------------------------------------------------

struct ClipLabels {
  std::string content;  // "" = unknown
  std::string style;    // "" = unknown
  std::string take;     // "" when the name has none
  std::string actor;    // "" when the name has none
  std::string source;   // which rule gave them: "pattern", "bandai-namco", "synth", "emilya",
                        // "xia", "json", or "" when nothing matched
  bool labelled() const { return !content.empty() && !style.empty(); }
};

struct LabelOptions {
  // User pattern with the fields {content}, {style}, {take}, {actor} and {*} (ignored), e.g.
  // "{content}_{style}_{take}". It is matched against the file name without ".bvh"; with '/'
  // in it, against as many trailing path components (e.g. "{content}/{style}/{actor}/{*}").
  // A field matches one or more characters other than '/', as few as possible (the last field
  // takes the rest). When set, only the pattern is used. Default: "" (built-in rules).
  std::string pattern;
  // Read a Bandai-Namco label file beside the clip (same name, ".json", {"content": i,
  // "style": j}, names from cfg/content_label.txt and cfg/style_label.txt one or two folders
  // up, else "content<i>") when the name gives no labels. Default: true.
  bool json_labels = true;
  // Throws UsageError when `pattern` is not a valid pattern (an unknown or unclosed field, two
  // fields with nothing between them).
  void Validate() const;
};

// Built-in rules, in order:
//   bandai-namco  dataset-2_{content}_{style}_{take}.bvh (any "dataset-N_" prefix)
//   synth         synth_{content}_{style}_{take}.bvh (mocap synth)
//   emilya        .../{Activity}/{Emotion}/{Actor}/{take}.bvh when Emotion is one of Emilya's
//                 eight (Anger, Anxiety, Joy, Neutral, Panic Fear, Pride, Sadness, Shame)
//   xia           ..._{style}_{content}_{take}.bvh with a Xia style (angry, childlike,
//                 depressed, neutral, old, proud, sexy, strutting) and a numeric take
//   json          the label file beside the clip (LabelOptions::json_labels)
// Throws UsageError on a malformed pattern.
ClipLabels ParseLabels(const std::string& path, const LabelOptions& options = {});
// True for files the authors skipped: Emilya's "*zyx.bvh" copies (same takes, other order).
bool IsSkippedDuplicate(const std::string& path);

// --- Options ------------------------------------------------------------------------------

struct WindowOptions {
  int length = 200;  // frames per window; default 200 (the paper)
  int stride = 20;   // frames between window starts; default 20 (the authors' code)
  double fps = 0.0;  // resample clips to this rate first; 0 = each file's own. Default 0.
  // A clip shorter than a window but at least half as long gives one window, its last frame
  // held to the window's length: the way `mocap transfer` and `classify` read a short clip.
  // Default off (such clips are skipped).
  bool pad_short = false;
  // One more window ending on the clip's last frame where the stride stops short of it (up to
  // stride - 1 frames would otherwise be in no window): the clip's end is trained and judged,
  // and every clip rebuilt from its windows is the whole clip. Default off (the authors' cut).
  bool end_window = false;
  void Validate() const;  // throws UsageError
};

// Start frames of the windows of a clip of `frames` frames (empty when shorter than length,
// {0} for a short clip that pad_short pads; ending with frames - length under end_window).
std::vector<int> WindowStarts(int frames, const WindowOptions& options);

enum class Split : int { Train = 0, Val = 1, Test = 2, None = -1 };
constexpr std::array<Split, 3> kSplits = {Split::Train, Split::Val, Split::Test};
const char* SplitName(Split s);          // "train", "val", "test", "none"
Split ParseSplit(const std::string& s);  // throws UsageError

struct SplitOptions {
  std::uint64_t seed = 1;  // default 1
  double train = 0.6;      // default 0.6
  double val = 0.2;        // default 0.2; test takes the rest
  void Validate() const;
  // The splits these fractions ask for, by Split's value: train always, val and test when
  // their fraction is positive.
  std::array<bool, 3> Wanted() const;
};

// What SplitClips did: how many clips fell back from (content, style) strata.
struct SplitReport {
  int strata = 0;              // (content, style) strata
  int small_strata = 0;        // strata too small to give every wanted split a clip
  int small_strata_clips = 0;  // their clips
  int content_groups = 0;      // contents whose clips from small strata were split together
  int content_clips = 0;       // clips split that way
  int plain_clips = 0;         // clips split without strata (contents still too small)
  std::array<int, 3> clips{};  // clips per split (train, val, test)
  std::vector<Split> empty;    // wanted splits (fraction > 0) left without a clip
  std::string warning;         // one line saying what was done; "" when nothing fell back
};

// Assigns each clip to a split; a split is wanted when its fraction is positive. Clips with
// the same key (content, style) form a stratum; within it, clips are ordered by `names` (so
// the input order does not matter), shuffled by the seed, and cut by the fractions with
// largest-remainder rounding; a stratum of at least 5 clips puts one or more in every split.
// A stratum whose cut leaves a wanted split without a clip falls back: the clips of such
// strata are pooled by content and cut again (one or more in every wanted split when the pool
// has enough clips), and pools still too small are pooled into one group of plain clips, cut
// the same way. Data sets whose strata are all large enough are split exactly as they were
// before the fall-backs. `report` (may be null) says what was done.
std::vector<Split> SplitClips(const std::vector<std::pair<int, int>>& keys,
                              const std::vector<std::string>& names, const SplitOptions& options,
                              SplitReport* report = nullptr);

// --- Statistics ---------------------------------------------------------------------------

struct NormStats {
  std::string kind = "standard";  // "standard" (mean, std) or "minmax" (min, max)
  std::vector<double> a;          // mean or min, 70 numbers
  std::vector<double> b;          // std or max, 70 numbers
};

// Statistics over the frames of the given windows (each window's frames count once per
// window). positions70: mean and std, std floored at 1e-4 and set to 1 (mean 0) for the
// contact flags and to 1 for constant dimensions. euler70: min and max, max = min + 1 where
// they are equal. `frames` points at row-major clip features (frames x 70).
struct WindowRef {
  const float* clip = nullptr;  // row-major frames x 70
  int start = 0;
};
NormStats ComputeStats(Layout layout, const std::vector<WindowRef>& windows, int length);

// --- Building a data set ------------------------------------------------------------------

struct DatasetOptions {
  PipelineOptions pipeline;  // layout, contacts, retargeting (fps is WindowOptions::fps)
  WindowOptions windows;
  LabelOptions labels;
  SplitOptions split;
  // A windows folder whose split to keep: a clip named in its manifest keeps its split there,
  // and the clips it does not name are split among themselves by `split`. So clips added to a
  // library (or padded by pad_short) never move a clip that a model has already seen between
  // train, val and test. Empty (the default): every clip is split by `split`.
  std::string split_from;
  int threads = 0;  // worker threads; 0 = hardware concurrency. Default 0.
  // Called from worker threads (serialized) after each file: (done, total). May be empty.
  std::function<void(int, int)> progress;
};

struct DatasetClip {
  std::string path;  // as found
  std::string file;  // name recorded in the manifest: relative to its input folder
  ClipLabels labels;
  int content = -1;  // index into Dataset::content_names, -1 = unknown
  int style = -1;
  Split split = Split::None;
  int frames = 0;                 // after resampling
  double source_fps = 0.0;        // the file's own
  std::vector<float> features;    // row-major frames x 70
  std::vector<float> root_extra;  // row-major frames x RootExtraDims(layout)
  std::vector<int> starts;        // window start frames
  int padded = 0;                 // frames held at the end (pad_short); features has them
  std::string skipped;            // reason when skipped ("" = used)
};

// CPU seconds spent per stage, summed over threads (independent of how busy the machine is),
// and the wall time of the whole build.
struct StageTimes {
  double read_s = 0;      // BVH text to Skeleton + Motion
  double retarget_s = 0;  // onto the canonical skeleton, resampled
  double features_s = 0;  // 70-number frames
  double wall_s = 0;
  long long source_frames = 0;  // frames read (at the files' own rates)
  long long frames = 0;         // frames after resampling
};

struct Dataset {
  Layout layout = Layout::Positions70;
  WindowOptions windows;
  double fps = 0.0;  // the output rate (0 = mixed: files' own rates differ)
  std::uint64_t seed = 1;
  std::vector<std::string> content_names;  // sorted
  std::vector<std::string> style_names;    // sorted
  std::vector<DatasetClip> clips;          // every file found, sorted by `file`
  NormStats stats;
  StageTimes times;
  SplitReport split_report;  // how the split fell back from (content, style) strata, if it did
  int Count(Split s) const;  // windows in a split
  int UsedClips() const;
};

// BVH files of the inputs: a folder is searched recursively for *.bvh (any case), a file is
// taken as given; sorted by the recorded name. Throws IoError for a missing input.
std::vector<std::pair<std::string, std::string>> CollectBvhFiles(
    const std::vector<std::string>& inputs);

// Reads, labels, featurizes, windows and splits. Files that fail are skipped with the reason
// (never thrown); throws UsageError on bad options.
Dataset BuildDataset(const std::vector<std::string>& inputs, const DatasetOptions& options);

// Writes the windows folder (creating it). Throws IoError / Error when nothing is usable.
void WriteWindows(const Dataset& dataset, const std::string& out_dir);

// --- Reading a windows folder -------------------------------------------------------------

// DIR/manifest.json, read by the one set of rules every reader of a windows folder shares
// (docs/formats.md): format "mocap-windows", version 1, a layout ParseLayout knows, dims 70
// for positions70 and euler70 (any for custom), window >= 1 frames, stats of kind "standard"
// (mean, std) or "minmax" (min, max) of `dims` finite numbers each. Label names and clips may
// be absent (empty); fps is 0 where it is absent or the files' rates were mixed.
struct WindowsManifest {
  std::string dir;
  std::string path;  // DIR/manifest.json
  Layout layout = Layout::Positions70;
  int layout_version = 1;
  double fps = 0.0;
  int length = 0;  // T, frames a window
  int stride = 0;
  int dims = kFeatureDims;  // D, numbers a frame
  std::uint64_t seed = 1;
  std::vector<std::string> content_names;
  std::vector<std::string> style_names;
  std::vector<std::string> clip_files;  // "clips" order, as provenance refers to them
  std::vector<Split> clip_splits;       // each clip's split (None where the manifest has none)
  std::vector<int> clip_frames;         // each clip's own frames, padding not counted (0: absent)
  std::vector<int> clip_contents, clip_styles;  // each clip's labels (-1: unknown)
  // The clips too short for a window, which no split holds (manifests from 2026-12-24 on):
  // their frames and labels (indices into content_names / style_names; -1 where the manifest
  // names none, or a label no kept clip has).
  std::vector<int> short_frames, short_contents, short_styles;
  bool short_lengths_known = true;  // false: it skipped short clips without their lengths
  NormStats stats;
};
// Throws IoError when DIR has no manifest.json, ParseError (naming the file) for anything the
// rules above refuse.
WindowsManifest ReadWindowsManifest(const std::string& dir);

struct WindowSet {
  WindowsManifest manifest;
  Split split = Split::Train;
  int count = 0;                         // N
  std::vector<float> windows;            // N x T x D
  std::vector<float> root_extra;         // N x T x RootExtraDims (euler70), else empty
  std::vector<std::int32_t> labels;      // N x 2 (content, style; -1 unknown)
  std::vector<std::int32_t> provenance;  // N x 2 (clip, start frame)
  const float* window(int i) const {
    return windows.data() + static_cast<std::size_t>(i) * manifest.length * manifest.dims;
  }
};

// Reads the manifest and DIR/<split>/windows.npy, labels.npy and provenance.npy (and
// root_extra.npy for euler70 where present). Throws IoError / ParseError.
WindowSet LoadWindows(const std::string& dir, Split split);

}  // namespace mocap
