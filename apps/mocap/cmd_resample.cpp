// mocap resample IN.bvh -o OUT.bvh --fps N : change the frame rate (quaternion slerp).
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
  if (!(o.fps > 0)) throw mocap::UsageError("resample: --fps must be positive");
  const mocap::BvhDocument doc = mocap::ReadBvhFile(o.input);
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(doc, &s, &m);
  if (o.first != 0 || o.count >= 0) m = mocap::Cut(m, o.first, o.count);
  const mocap::Motion r = mocap::Resample(m, o.fps);
  mocap::WriteBvhFile(mocap::FromSkeletonMotion(s, r, LayoutOf(doc)), o.output);
  if (!common.quiet && o.output != "-")
    std::cout << o.input << " -> " << o.output << ": " << m.num_frames << " frames at " << m.fps()
              << " fps -> " << r.num_frames << " frames at " << o.fps << " fps\n";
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
      "covers the same duration.");
  return Command{sub, [opts, &common] { return RunResample(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
