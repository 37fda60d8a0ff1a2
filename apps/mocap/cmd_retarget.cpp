// mocap retarget IN.bvh OUT.bvh : any skeleton onto mocap21 (or mvn23), with the direction error.
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "command.h"
#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/retarget.h"

namespace mocap_cli {
namespace {

struct RetargetCliOptions {
  std::string input, output, map, target = "mocap21", order = "ZXY";
};

int RunRetarget(const RetargetCliOptions& o, const Common& common) {
  mocap::RetargetOptions ro;
  ro.target = mocap::ParseRetargetTarget(o.target);
  mocap::BvhChannelLayout layout;
  layout.rotation_order = mocap::EulerOrder::Parse(o.order);
  if (!o.map.empty()) ro.map = mocap::LoadJointMap(o.map);
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(o.input), &s, &m);
  mocap::RetargetReport r;
  const mocap::Motion out = mocap::Retarget(s, m, ro, &r);
  mocap::WriteBvhFile(mocap::FromSkeletonMotion(mocap::TargetSkeleton(ro.target), out, layout),
                      o.output);
  if (common.json) {
    nlohmann::ordered_json j;
    j["input"] = o.input;
    j["output"] = o.output;
    j["target"] = o.target;
    j["preset"] = r.preset;
    j["source_units"] = r.source_units;
    j["source_height"] = r.source_height;
    j["source_up"] = r.source_up;
    j["root_scale"] = r.root_scale;
    j["alignment"] = r.alignment;
    j["mean_deg"] = r.mean_deg;
    j["worst_deg"] = r.worst_deg;
    j["worst_joint"] = r.worst_joint;
    j["worst_frame"] = r.worst_frame;
    auto& joints = j["joints"];
    for (const auto& e : r.joints)
      joints.push_back({{"joint", e.joint},
                        {"mean_deg", e.mean_deg},
                        {"worst_deg", e.worst_deg},
                        {"worst_frame", e.worst_frame}});
    std::cout << j.dump() << "\n";
  } else if (!common.quiet) {
    std::ostringstream out_text;
    out_text << std::fixed << std::setprecision(3);
    out_text << o.input << " -> " << o.output << " (" << o.target << ", map " << r.preset
             << ", source up " << r.source_up << ", units " << r.source_units << ", height "
             << std::setprecision(2) << r.source_height << ", root scale " << std::setprecision(4)
             << r.root_scale << ", aligned at " << r.alignment << ")\n"
             << "bone direction error, degrees (target bone parent -> joint vs source):\n";
    out_text << "  " << std::left << std::setw(16) << "joint" << std::right << std::setw(10)
             << "mean" << std::setw(10) << "worst" << std::setw(8) << "frame\n";
    for (const auto& e : r.joints)
      out_text << "  " << std::left << std::setw(16) << e.joint << std::right << std::setw(10)
               << std::setprecision(3) << e.mean_deg << std::setw(10) << e.worst_deg << std::setw(8)
               << e.worst_frame << "\n";
    out_text << "  all bones: mean " << r.mean_deg << ", worst " << r.worst_deg << " ("
             << r.worst_joint << ", frame " << r.worst_frame << ")\n";
    std::cout << out_text.str();
  }
  return kOk;
}

const Registrar reg(30, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<RetargetCliOptions>();
  auto* sub = app.add_subcommand("retarget",
                                 "Retarget a BVH onto the canonical mocap21 (or mvn23) skeleton");
  sub->add_option("input", opts->input, "source BVH")->required();
  sub->add_option("output", opts->output, "retargeted BVH ('-' = standard output)");
  sub->add_option("-o,--output", opts->output, "same as the second argument");
  sub->add_option("--map", opts->map,
                  "joint map JSON {\"target\": \"mocap21\", \"joints\": {\"Hips\": \"pelvis\", "
                  "...}} (default: a preset detected from the joint names)");
  sub->add_option("--target", opts->target, "mocap21 (default) or mvn23");
  sub->add_option("--order", opts->order, "Euler order of the written channels (default ZXY)");
  sub->add_flag("--json", common.json, "print the report as JSON");
  sub->add_flag("-q,--quiet", common.quiet, "print nothing but errors");
  sub->footer(
      "Examples:\n  mocap retarget dataset-2_walk_happy_001.bvh walk21.bvh\n"
      "  mocap retarget --map mymap.json --json char.bvh out.bvh\n"
      "Presets: bandai-namco, cmu, xia, mixamo (any mixamorigN: prefix), zzzark, xsens-mvn,\n"
      "cmu-3dsmax, mocap21. The report gives, per joint, the angle between the canonical bone\n"
      "and the source bone it follows (mean, worst, worst frame).");
  return Command{sub, [opts, &common] {
                   if (opts->output.empty()) throw mocap::UsageError("retarget: no output file");
                   return RunRetarget(*opts, common);
                 }};
});

}  // namespace
}  // namespace mocap_cli
