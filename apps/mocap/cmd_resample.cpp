// mocap resample IN.bvh -o OUT.bvh --fps N : change the frame rate (quaternion slerp).
#include <cmath>
#include <iostream>
#include <string>

#include "bvh_layout_of.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/ops.h"

namespace mocap_cli {
namespace {

struct ResampleOptions {
  std::string input, output;
  double fps = 0;
  int first = 0, count = -1;
};

int RunResample(const ResampleOptions& o, const Common& common) {
  if (o.output.empty()) throw mocap::UsageError("resample: no output file (-o)");
  if (!(o.fps > 0) || !std::isfinite(o.fps))
    throw mocap::UsageError("resample: --fps must be positive");
  OutputFormat("resample", o.output, {".bvh"}, ".bvh");
  mocap::BvhReadOptions ro;
  ro.require_frames = true;
  const mocap::BvhDocument doc = mocap::ReadBvhFile(o.input, ro);
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(doc, &s, &m);
  if (o.first != 0 || o.count >= 0) m = mocap::Cut(m, o.first, o.count);
  int frames_out = m.num_frames;
  if (mocap::SameFrameRate(doc.frame_time, o.fps)) {
    // The file's own rate: the identity, so the rows (and the frame time) are written as read,
    // not recomputed through quaternions (which would write 86.45840000000001 for 86.4584).
    mocap::WriteBvhFile(mocap::BvhFrameRange(doc, o.first, o.first + m.num_frames), o.output);
  } else {
    const mocap::Motion r = mocap::Resample(m, o.fps);
    frames_out = r.num_frames;
    mocap::BvhDocument out = mocap::FromSkeletonMotion(s, r, LayoutOf(doc));
    mocap::RoundBvhValues(&out, mocap::BvhValueDecimals(doc));  // the input's precision
    mocap::WriteBvhFile(out, o.output);
  }
  if (!common.quiet && o.output != "-") {
    std::cout << o.input << " -> " << o.output << ": " << m.num_frames << " frames at " << m.fps()
              << " fps -> " << frames_out << " frames at " << o.fps << " fps\n";
    FlushStandardOutput();
  }
  return kOk;
}

const Registrar reg(51, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<ResampleOptions>();
  auto* sub = app.add_subcommand("resample", "Resample a BVH to another frame rate (and cut)");
  sub->add_option("input", opts->input, "BVH file")->required();
  sub->add_option("-o,--output", opts->output, "resampled BVH ('-' = standard output)");
  sub->add_option("--fps", opts->fps, "target frame rate")->required();
  sub->add_option("--first", opts->first, "first frame kept before resampling (default 0)");
  sub->add_option("--count", opts->count, "frames kept before resampling (default: all)");
  sub->add_flag("-q,--quiet", common.quiet, "print nothing but errors");
  sub->footer(
      "Examples:\n  mocap resample 01_01.bvh -o 01_01_30fps.bvh --fps 30\n"
      "  mocap resample clip.bvh -o part.bvh --fps 60 --first 100 --count 200\n"
      "Rotations are interpolated by quaternion slerp, translations linearly; the output\n"
      "covers the same duration, its values written with the input's decimals. At the file's\n"
      "own rate (within 0.01%, for rounded frame times) the frames are copied as they are.");
  return Command{sub, [opts, &common] { return RunResample(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
