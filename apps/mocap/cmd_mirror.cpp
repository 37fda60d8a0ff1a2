// mocap mirror IN.bvh -o OUT.bvh : left/right mirror (names and geometry).
#include <iostream>
#include <string>

#include "bvh_layout_of.h"
#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/ops.h"

namespace mocap_cli {
namespace {

struct MirrorOptions {
  std::string input, output;
};

int RunMirror(const MirrorOptions& o, const Common& common) {
  if (o.output.empty()) throw mocap::UsageError("mirror: no output file (-o)");
  OutputFormat("mirror", o.output, {".bvh"}, ".bvh");
  mocap::BvhReadOptions ro;
  ro.require_frames = true;
  const mocap::BvhDocument doc = mocap::ReadBvhFile(o.input, ro);
  mocap::Skeleton s, ms;
  mocap::Motion m, mm;
  mocap::ToSkeletonMotion(doc, &s, &m);
  NamingFileOnError(o.input, &doc, [&] { mocap::Mirror(s, m, &ms, &mm); });
  mocap::BvhDocument out = mocap::FromSkeletonMotion(ms, mm, LayoutOf(doc));
  mocap::RoundBvhValues(&out, mocap::BvhValueDecimals(doc));  // no float noise past the input's
  mocap::WriteBvhFile(out, o.output);
  const auto partners = mocap::MirrorPartners(s);
  int pairs = 0;
  for (int j = 0; j < s.num_joints(); ++j) pairs += partners[j] > j;
  nlohmann::ordered_json report;
  report["in"] = o.input;
  report["out"] = o.output;
  report["frames"] = m.num_frames;
  report["pairs"] = pairs;
  Report(common, report,
         o.output == "-"
             ? std::string()
             : o.input + " -> " + o.output + ": " + std::to_string(m.num_frames) + " frames, " +
                   std::to_string(pairs) + " left/right joint pairs swapped, mirrored across X = 0",
         o.output);
  return kOk;
}

const Registrar reg(50, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<MirrorOptions>();
  auto* sub = app.add_subcommand("mirror", "Mirror a BVH left/right (joint names and geometry)");
  sub->add_option("input", opts->input, "BVH file")->required();
  AddOut(sub, &opts->output, "mirrored BVH ('-' = standard output)");
  AddReportFlags(sub, common, "print a JSON report (in, out, frames, pairs)");
  sub->footer(
      "Example:\n  mocap mirror walk-turn-left.bvh -o walk-turn-right.bvh\n"
      "Joints pair up by name (Left/Right, _L/_R, L/R prefixes); each takes its partner's\n"
      "motion reflected across the X = 0 plane. Mirroring twice gives the input back.");
  return Command{sub, [opts, &common] { return RunMirror(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
