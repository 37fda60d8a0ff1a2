// mocap roundtrip IN.bvh : BVH -> features -> Motion, and how far the way back lands.
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "command.h"
#include "mocap/bvh.h"
#include "mocap/features.h"

namespace mocap_cli {
namespace {

struct RoundTripOptions {
  std::string input;
  std::string layout = "positions70";
  std::string map;
  double fps = 0;
  bool no_pin = false;
};

int RunRoundTrip(const RoundTripOptions& o, const Common& common) {
  mocap::PipelineOptions po;
  po.features.layout = mocap::ParseLayout(o.layout);
  po.features.pin_feet = !o.no_pin;
  po.fps = o.fps;
  if (!o.map.empty()) po.retarget.map = mocap::LoadJointMap(o.map);
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::BvhReadOptions ro;
  ro.require_frames = true;
  mocap::ToSkeletonMotion(mocap::ReadBvhFile(o.input, ro), &s, &m);
  mocap::RetargetReport rr;
  const mocap::RoundTripReport r = mocap::RoundTrip(s, m, po, &rr);
  if (common.json) {
    nlohmann::ordered_json j;
    j["file"] = o.input;
    j["layout"] = std::string(mocap::LayoutName(r.layout));
    j["preset"] = rr.preset;
    j["frames"] = r.frames;
    j["fps"] = r.fps;
    j["mean_cm"] = r.mean_cm;
    j["worst_cm"] = r.worst_cm;
    j["worst_joint"] = r.worst_joint;
    j["worst_frame"] = r.worst_frame;
    j["mean_unpinned_cm"] = r.mean_unpinned_cm;
    j["worst_unpinned_cm"] = r.worst_unpinned_cm;
    j["contact_frames"] = r.contact_frames;
    j["slide_input_cm"] = r.slide_input_cm;
    j["slide_before_cm"] = r.slide_before_cm;
    j["slide_after_cm"] = r.slide_after_cm;
    std::cout << j.dump() << "\n";
  } else if (!common.quiet) {
    std::ostringstream out;
    out << std::fixed << std::setprecision(4);
    out << o.input << ": " << r.frames << " frames at " << std::setprecision(2) << r.fps
        << " fps, layout " << mocap::LayoutName(r.layout) << ", map " << rr.preset << "\n"
        << std::setprecision(4) << "  joint error: mean " << r.mean_cm << " cm, worst "
        << r.worst_cm << " cm (" << r.worst_joint << ", frame " << r.worst_frame << ")\n"
        << "  without pinning: mean " << r.mean_unpinned_cm << " cm, worst " << r.worst_unpinned_cm
        << " cm\n";
    if (r.layout == mocap::Layout::Positions70)
      out << "  foot sliding per contact frame (" << r.contact_frames
          << " contact joint-frames): before pinning " << r.slide_before_cm << " cm, after "
          << r.slide_after_cm << " cm\n";
    std::cout << out.str();
  }
  return kOk;
}

const Registrar reg(40, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<RoundTripOptions>();
  auto* sub = app.add_subcommand(
      "roundtrip", "BVH -> retarget -> features -> Motion: joint error and foot sliding");
  sub->add_option("input", opts->input, "BVH file")->required();
  sub->add_option("--layout", opts->layout, "positions70 (default) or euler70");
  sub->add_option("--map", opts->map, "joint map JSON (default: detect from joint names)");
  sub->add_option("--fps", opts->fps, "resample to this frame rate first (default: keep)");
  sub->add_flag("--no-pin", opts->no_pin, "decode without foot pinning");
  sub->add_flag("--json", common.json,
                "one JSON object: mean_cm, worst_cm, worst_joint, worst_frame, "
                "slide_before_cm, slide_after_cm, ...");
  sub->add_flag("-q,--quiet", common.quiet, "print nothing but errors");
  sub->footer(
      "Examples:\n  mocap roundtrip dataset-2_walk_happy_001.bvh\n"
      "  mocap roundtrip --layout euler70 --json walk.bvh\n"
      "Errors are world joint positions of the decoded motion against the retargeted input\n"
      "(the canonical skeleton of the layout), in cm; sliding is the mean horizontal motion of\n"
      "a contact joint per contact frame.");
  return Command{sub, [opts, &common] { return RunRoundTrip(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
