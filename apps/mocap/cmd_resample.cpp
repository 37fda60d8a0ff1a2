// mocap resample IN.bvh -o OUT.bvh --fps N : change the frame rate (quaternion slerp).
#include <cmath>
#include <iostream>
#include <string>
#include <vector>

#include "batch.h"
#include "bvh_layout_of.h"
#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/ops.h"
#include "mocap/scene.h"

namespace mocap_cli {
namespace {

struct ResampleOptions {
  std::vector<std::string> inputs;
  std::string output;
  double fps = 0;
  std::string frames;         // 1-based A:B, before resampling
  int first = 0, count = -1;  // the older 0-based spelling (hidden)
};

// One input to one output (OutputFormat already checked).
BatchResult ResampleOne(const ResampleOptions& o, const std::string& input,
                        const std::string& output) {
  mocap::BvhReadOptions ro;
  ro.require_frames = true;
  const mocap::BvhDocument doc = mocap::ReadMotionFile(input, ro);
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(doc, &s, &m);
  int first = o.first;
  if (!o.frames.empty()) {
    if (o.first != 0 || o.count >= 0)
      throw mocap::UsageError("resample: --frames replaces --first and --count; give one");
    const FrameRange r = ParseFrameRange(o.frames, m.num_frames);
    first = r.first;
    m = mocap::Cut(m, r.first, r.count);
  } else if (o.first != 0 || o.count >= 0) {
    m = mocap::Cut(m, o.first, o.count);
  }
  int frames_out = m.num_frames;
  if (mocap::SameFrameRate(doc.frame_time, o.fps)) {
    // The file's own rate: the identity, so the rows (and the frame time) are written as read,
    // not recomputed through quaternions (which would write 86.45840000000001 for 86.4584).
    mocap::WriteBvhFile(mocap::BvhFrameRange(doc, first, first + m.num_frames), output);
  } else {
    const mocap::Motion r = mocap::Resample(m, o.fps);
    frames_out = r.num_frames;
    mocap::BvhDocument out = mocap::FromSkeletonMotion(s, r, LayoutOf(doc));
    mocap::RoundBvhValues(&out, mocap::BvhValueDecimals(doc));  // the input's precision
    mocap::WriteBvhFile(out, output);
  }
  nlohmann::ordered_json report;
  report["in"] = input;
  report["out"] = output;
  report["frames_in"] = m.num_frames;
  report["fps_in"] = m.fps();
  report["frames"] = frames_out;
  report["fps"] = o.fps;
  return {report, output == "-" ? std::string()
                                : input + " -> " + output + ": " + std::to_string(m.num_frames) +
                                      " frames at " + NumberText(m.fps()) + " fps -> " +
                                      std::to_string(frames_out) + " frames at " +
                                      NumberText(o.fps) + " fps"};
}

int RunResample(const ResampleOptions& o, const Common& common) {
  if (!(o.fps > 0) || !std::isfinite(o.fps))
    throw mocap::UsageError("resample: --fps must be positive");
  return RunOneOrBatch("resample", o.inputs, o.output, {".bvh"}, true, common,
                       [&](const BatchJob& j) { return ResampleOne(o, j.in, j.out); });
}

const Registrar reg(51, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<ResampleOptions>();
  auto* sub = app.add_subcommand("resample", "Resample a BVH to another frame rate (and cut)");
  sub->add_option("inputs", opts->inputs, "BVH file(s)")->required();
  AddOut(sub, &opts->output, BatchOutHelp("resampled BVH"));
  AddThreads(sub, common);
  sub->add_option("--fps", opts->fps, "target frame rate")->required();
  sub->add_option("--frames", opts->frames,
                  "keep frames A:B before resampling (1-based, inclusive; A: or :B)");
  // The older 0-based spelling, kept for scripts that use it.
  sub->add_option("--first", opts->first, "0-based first frame (use --frames)")->group("");
  sub->add_option("--count", opts->count, "frames kept (use --frames)")->group("");
  AddReportFlags(sub, common, "print a JSON report (in, out, frames and rates)");
  sub->footer(
      "Examples:\n  mocap resample 01_01.bvh -o 01_01_30fps.bvh --fps 30\n"
      "  mocap resample clip.bvh -o part.bvh --fps 60 --frames 101:300\n"
      "  mocap resample data/*.bvh -o out30/ --fps 30 --threads 2   # out30/NAME.bvh each\n"
      "Rotations are interpolated by quaternion slerp, translations linearly; the output\n"
      "covers the same duration, its values written with the input's decimals. At the file's\n"
      "own rate (within 0.01%, for rounded frame times) the frames are copied as they are.");
  return Command{sub, [opts, &common] { return RunResample(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
