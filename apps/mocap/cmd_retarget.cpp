// mocap retarget IN.bvh OUT.bvh : any skeleton onto mocap21 (or mvn23), with the direction error.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "batch.h"
#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/retarget.h"
#include "mocap/scene.h"

namespace mocap_cli {
namespace {

struct RetargetCliOptions {
  std::vector<std::string> files;  // inputs, then the output (unless -o names it)
  std::string output, map, target = "mocap21", order = "ZXY";
  std::string to, to_map;  // --to RIG.bvh and the rig's own map
};

// --to: the rig the output is written on, read once for every input.
struct Rig {
  std::string path;
  mocap::BvhDocument doc;
  mocap::Skeleton skeleton;
  mocap::JointMap map;  // empty: detected from the rig's names
};

// One input onto the target skeleton: the JSON report and the text table.
BatchResult RetargetOne(const mocap::RetargetOptions& ro, const mocap::BvhChannelLayout& layout,
                        const Rig* rig, const std::string& input, const std::string& output) {
  mocap::Skeleton s;
  mocap::Motion m;
  mocap::BvhReadOptions read;
  read.require_frames = true;  // no motion, nothing to retarget: refused at the frame count
  const mocap::BvhDocument doc = mocap::ReadMotionFile(input, read);
  mocap::ToSkeletonMotion(doc, &s, &m);
  mocap::RetargetReport r;
  mocap::Motion out;
  NamingFileOnError(input, &doc, [&] { out = mocap::Retarget(s, m, ro, &r); });
  mocap::RigReport rr;
  if (rig) {
    // On the input's own skeleton its joints mocap21 lacks keep their own rotations, and its
    // own map (--map included) serves the rig unless --to-map names one.
    const bool own = mocap::SameSkeleton(s, rig->skeleton);
    const mocap::JointMap& rig_map = own && rig->map.source.empty() ? ro.map : rig->map;
    mocap::BvhDocument written;
    NamingFileOnError(rig->path, &rig->doc,
                      [&] { written = mocap::ResultOnRig(out, rig->doc, &doc, rig_map, &rr); });
    mocap::WriteBvhFile(written, output);
  } else {
    mocap::WriteBvhFile(mocap::FromSkeletonMotion(mocap::TargetSkeleton(ro.target), out, layout),
                        output);
  }
  BatchResult result;
  {
    auto& j = result.report;
    if (rig)
      j["rig"] = {{"file", rig->path},
                  {"preset", rr.preset},
                  {"up", rr.rig_up},
                  {"alignment", rr.alignment},
                  {"root_scale", rr.root_scale},
                  {"root_carrier", rr.root_carrier},
                  {"own_skeleton", rr.kept_content},
                  {"kept", rr.kept},
                  {"feet_levelled",
                   {{"contact_frames", rr.contact_frames},
                    {"mean_before_m", rr.feet_mean_before},
                    {"mean_after_m", rr.feet_mean_after},
                    {"worst_before_m", rr.feet_off_before},
                    {"worst_after_m", rr.feet_off_after}}}};
    j["input"] = input;
    j["output"] = output;
    j["target"] = mocap::RetargetTargetName(ro.target);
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
    j["raw_mean_deg"] = r.raw_mean_deg;
    j["raw_worst_deg"] = r.raw_worst_deg;
    const mocap::Skeleton target = mocap::TargetSkeleton(ro.target);
    nlohmann::ordered_json map = nlohmann::ordered_json::object();
    for (std::size_t t = 0; t < r.sources.size(); ++t)
      map[target.names[t]] = r.sources[t].empty() ? nlohmann::ordered_json(nullptr)
                                                  : nlohmann::ordered_json(r.sources[t]);
    j["map"] = map;
    j["synthesized"] = r.synthesized;
    j["shape_fitted"] = r.shape_fitted;
    auto& joints = j["joints"];
    for (const auto& e : r.joints)
      joints.push_back({{"joint", e.joint},
                        {"rest_deg", e.rest_deg},
                        {"mean_deg", e.mean_deg},
                        {"worst_deg", e.worst_deg},
                        {"worst_frame", e.worst_frame},
                        {"raw_mean_deg", e.raw_mean_deg},
                        {"raw_worst_deg", e.raw_worst_deg},
                        {"synthesized", e.synthesized}});
  }
  {
    std::ostringstream out_text;
    out_text << std::fixed << std::setprecision(3);
    out_text << input << " -> " << output << " (" << mocap::RetargetTargetName(ro.target)
             << ", map " << r.preset << ", source up " << r.source_up << ", units "
             << r.source_units << ", height " << std::setprecision(2) << r.source_height
             << ", root scale " << std::setprecision(4) << r.root_scale << ", aligned at "
             << r.alignment << ")\n";
    for (const auto& line : r.synthesized) out_text << "synthesized " << line << "\n";
    for (const auto& line : r.shape_fitted) out_text << "shape fit " << line << "\n";
    out_text << "bone direction error, degrees (source bone seen from the target parent):\n"
             << "  rest = constant difference of proportions (mean over the clip); mean, worst =\n"
             << "  the motion's departure from it; raw = plain angle, proportions included\n";
    out_text << "  " << std::left << std::setw(16) << "joint" << std::right << std::setw(9)
             << "rest" << std::setw(9) << "mean" << std::setw(9) << "worst" << std::setw(7)
             << "frame" << std::setw(10) << "raw mean"
             << "\n";
    for (const auto& e : r.joints) {
      out_text << "  " << std::left << std::setw(16) << e.joint << std::right
               << std::setprecision(3);
      if (e.synthesized) {
        out_text << std::setw(9) << "-" << std::setw(9) << "-" << std::setw(9) << "-"
                 << std::setw(7) << "-" << std::setw(10) << "-"
                 << "  (synthesized)\n";
        continue;
      }
      out_text << std::setw(9) << e.rest_deg << std::setw(9) << e.mean_deg << std::setw(9)
               << e.worst_deg << std::setw(7) << e.worst_frame << std::setw(10) << e.raw_mean_deg
               << "\n";
    }
    out_text << "  all bones: mean " << r.mean_deg << ", worst " << r.worst_deg << " ("
             << r.worst_joint << ", frame " << r.worst_frame << "); raw mean " << r.raw_mean_deg
             << ", worst " << r.raw_worst_deg << "\n";
    if (rig)
      out_text << "written on the rig of " << rig->path << " (map " << rr.preset << ", up "
               << rr.rig_up << ", aligned at " << rr.alignment << ", root scale "
               << std::setprecision(4) << rr.root_scale << " through " << rr.root_carrier << "; "
               << rr.kept.size() << " joints not driven keep "
               << (rr.kept_content ? "the input's own rotations" : "the rig's rest pose") << ")\n";
    if (rig && rr.contact_frames > 0)
      out_text << "  feet levelled on " << rr.contact_frames
               << " planted foot frames, off the input's clearance by " << std::setprecision(2)
               << 100 * rr.feet_mean_before << " cm on average (worst " << 100 * rr.feet_off_before
               << ") before, " << 100 * rr.feet_mean_after << " cm (worst "
               << 100 * rr.feet_off_after << ") after\n";
    result.message = out_text.str();
  }
  return result;
}

int RunRetarget(const RetargetCliOptions& o, const Common& common) {
  mocap::RetargetOptions ro;
  ro.target = mocap::ParseRetargetTarget(o.target);
  mocap::BvhChannelLayout layout;
  layout.rotation_order = mocap::EulerOrder::Parse(o.order);
  const auto [inputs, output] = SplitFilesAndOutput("retarget", o.files, o.output);
  if (!o.map.empty()) ro.map = mocap::LoadJointMap(o.map);
  std::unique_ptr<Rig> rig;
  if (!o.to.empty()) {
    if (ro.target != mocap::RetargetTarget::Mocap21)
      throw mocap::UsageError("retarget: --to goes through mocap21; drop --target " + o.target);
    rig = std::make_unique<Rig>();
    rig->path = o.to;
    rig->doc = mocap::ReadMotionFile(o.to);
    mocap::Motion unused;
    mocap::ToSkeletonMotion(rig->doc, &rig->skeleton, &unused);
    if (!o.to_map.empty()) rig->map = mocap::LoadJointMap(o.to_map);
    NamingFileOnError(o.to, &rig->doc, [&] {
      mocap::CheckJointMap(
          rig->map.source.empty() ? mocap::DetectJointMap(rig->skeleton) : rig->map, rig->skeleton);
    });
  } else if (!o.to_map.empty()) {
    throw mocap::UsageError("retarget: --to-map needs --to RIG.bvh");
  }
  const auto one = [&](const BatchJob& j) {
    return RetargetOne(ro, layout, rig.get(), j.in, j.out);
  };
  const OutputPlan plan = PlanOutputs("retarget", inputs, output, {".bvh"}, true);
  if (plan.batch) return RunPlan("retarget", plan, common, one);
  const BatchResult r = one(plan.jobs.front());
  // The report on standard output (JSON, one line, or the table), on standard error when the
  // BVH itself goes to standard output.
  std::ostream& to = output == "-" ? std::cerr : std::cout;
  if (common.json)
    to << r.report.dump() << "\n";
  else if (!common.quiet)
    to << r.message;
  FlushStandardOutput();
  return kOk;
}

const Registrar reg(30, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<RetargetCliOptions>();
  auto* sub = app.add_subcommand("retarget",
                                 "Retarget a BVH onto the canonical mocap21 (or mvn23) skeleton");
  sub->add_option("files", opts->files,
                  "source BVH file(s), then the output (unless -o names it): a BVH ('-' = "
                  "standard output), or for several inputs a folder (out/) or a {stem} pattern")
      ->required()
      ->expected(1, 1 << 20);
  AddOut(sub, &opts->output, "the output (instead of the last file)");
  AddThreads(sub, common);
  sub->add_option("--map", opts->map,
                  "joint map JSON {\"target\": \"mocap21\", \"joints\": {\"Hips\": \"pelvis\", "
                  "...}} (default: a preset detected from the joint names)");
  sub->add_option("--target", opts->target, "mocap21 (default) or mvn23");
  sub->add_option("--to", opts->to,
                  "write onto the skeleton of this BVH instead (its hierarchy, names, offsets, "
                  "units and channels), through mocap21; on the input's own skeleton the input "
                  "comes back");
  sub->add_option("--to-map", opts->to_map,
                  "joint map JSON for the --to skeleton (default: detected from its names)");
  sub->add_option("--order", opts->order, "Euler order of the written channels (default ZXY)");
  AddReportFlags(sub, common, "print the report as JSON");
  sub->footer(
      "Examples:\n  mocap retarget dataset-2_walk_happy_001.bvh walk21.bvh\n"
      "  mocap retarget --map mymap.json --json char.bvh out.bvh\n"
      "  mocap retarget cmu/*.bvh -o canon/ --threads 2 --json > report.json\n"
      "  mocap retarget bandai_walk.bvh walk_on_cmu.bvh --to cmu_01_01.bvh\n"
      "Presets: bandai-namco, cmu, xia, mixamo (any mixamorigN: prefix), zzzark, xsens-mvn,\n"
      "cmu-3dsmax, mocap21; any other human skeleton is matched by meaning (thigh / upleg /\n"
      "hip, shin / knee, collar, lShldr, ...; twist and roll bones passed over). Joints the\n"
      "source lacks (toes, a Chest, a Neck) are synthesized and listed. The report gives, per\n"
      "bone, the source bone seen from the canonical parent joint: its constant difference of\n"
      "proportions (rest) and how far the motion departs from it (mean, worst, worst frame).");
  return Command{sub, [opts, &common] { return RunRetarget(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
