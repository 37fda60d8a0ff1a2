// mocap mirror IN.bvh -o OUT.bvh : left/right mirror (names and geometry).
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

struct MirrorOptions {
  std::vector<std::string> inputs;
  std::string output;
};

BatchResult MirrorOne(const std::string& input, const std::string& output) {
  mocap::BvhReadOptions ro;
  ro.require_frames = true;
  const mocap::BvhDocument doc = mocap::ReadMotionFile(input, ro);
  mocap::Skeleton s, ms;
  mocap::Motion m, mm;
  mocap::ToSkeletonMotion(doc, &s, &m);
  NamingFileOnError(input, &doc, [&] { mocap::Mirror(s, m, &ms, &mm); });
  mocap::BvhDocument out = mocap::FromSkeletonMotion(ms, mm, LayoutOf(doc));
  mocap::RoundBvhValues(&out, mocap::BvhValueDecimals(doc));  // no float noise past the input's
  mocap::WriteBvhFile(out, output);
  const auto partners = mocap::MirrorPartners(s);
  int pairs = 0;
  for (int j = 0; j < s.num_joints(); ++j) pairs += partners[j] > j;
  nlohmann::ordered_json report;
  report["in"] = input;
  report["out"] = output;
  report["frames"] = m.num_frames;
  report["pairs"] = pairs;
  return {report, output == "-" ? std::string()
                                : input + " -> " + output + ": " + std::to_string(m.num_frames) +
                                      " frames, " + std::to_string(pairs) +
                                      " left/right joint pairs swapped, mirrored across X = 0"};
}

int RunMirror(const MirrorOptions& o, const Common& common) {
  return RunOneOrBatch("mirror", o.inputs, o.output, {".bvh"}, true, common,
                       [](const BatchJob& j) { return MirrorOne(j.in, j.out); });
}

const Registrar reg(50, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<MirrorOptions>();
  auto* sub = app.add_subcommand("mirror", "Mirror a BVH left/right (joint names and geometry)");
  sub->add_option("inputs", opts->inputs, "BVH file(s)")->required();
  AddOut(sub, &opts->output, BatchOutHelp("mirrored BVH"));
  AddThreads(sub, common);
  AddReportFlags(sub, common, "print a JSON report (in, out, frames, pairs)");
  sub->footer(
      "Examples:\n  mocap mirror walk-turn-left.bvh -o walk-turn-right.bvh\n"
      "  mocap mirror data/*.bvh -o 'mirrored/{stem}_m.bvh' --threads 2\n"
      "Joints pair up by name (Left/Right, _L/_R, L/R prefixes); each takes its partner's\n"
      "motion reflected across the X = 0 plane. Mirroring twice gives the input back.");
  return Command{sub, [opts, &common] { return RunMirror(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
