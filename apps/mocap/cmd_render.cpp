// mocap render IN.bvh... -o OUT.png : a filmstrip of stick figures, one row per input.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/render.h"

namespace mocap_cli {
namespace {

struct RenderCli {
  std::vector<std::string> inputs;
  std::string out;
  mocap::RenderOptions render;
  std::vector<std::string> labels;
  bool no_labels = false;
};

int RunRender(const RenderCli& o, const Common& common) {
  OutputFormat("render", o.out, {".png"}, ".png");
  o.render.Validate();
  if (!o.labels.empty() && o.labels.size() != o.inputs.size())
    throw mocap::UsageError("render: give one --label per input");
  std::vector<mocap::Skeleton> skeletons(o.inputs.size());
  std::vector<mocap::Motion> motions(o.inputs.size());
  std::vector<mocap::RenderRow> rows;
  for (std::size_t i = 0; i < o.inputs.size(); ++i) {
    mocap::BvhReadOptions ro;
    ro.require_frames = true;
    const mocap::BvhDocument doc = mocap::ReadBvhFile(o.inputs[i], ro);
    mocap::ToSkeletonMotion(doc, &skeletons[i], &motions[i]);
    std::string label;
    if (!o.labels.empty())
      label = o.labels[i];
    else if (!o.no_labels && o.inputs.size() > 1)
      label = std::filesystem::path(o.inputs[i]).stem().string();
    rows.push_back({&skeletons[i], &motions[i], label});
  }
  const mocap::Image img = mocap::RenderFilmstrip(rows, o.render);
  mocap::WritePng(o.out, img);
  nlohmann::ordered_json report;
  report["out"] = o.out;
  report["inputs"] = o.inputs;
  report["width"] = img.width;
  report["height"] = img.height;
  report["figures_per_row"] = o.render.frames;
  Report(common, report,
         o.out == "-" ? std::string()
                      : "wrote " + o.out + " (" + std::to_string(img.width) + " x " +
                            std::to_string(img.height) + ")",
         o.out);
  return kOk;
}

const Registrar reg(50, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<RenderCli>();
  auto* sub = app.add_subcommand(
      "render", "Draw BVH motions as a PNG filmstrip of stick figures (side and front views)");
  sub->add_option("inputs", o->inputs, "BVH files, one row each")->required();
  sub->add_option("-o,--out", o->out, "output PNG (.png in any case; '-' = standard output)")
      ->required();
  sub->add_option("--figures", o->render.frames, "figures per row, evenly spaced over the clip")
      ->capture_default_str();
  // Its older name, before --frames meant frame numbers everywhere else (hidden).
  sub->add_option("--frames", o->render.frames, "use --figures")->group("");
  sub->add_option("--height", o->render.panel_height, "pixels of one view panel")
      ->capture_default_str();
  sub->add_option("--label", o->labels, "row labels (default: file names when several)");
  sub->add_flag("--no-labels", o->no_labels, "no row labels");
  AddReportFlags(sub, common, "print a JSON report (out, inputs, width, height)", "print nothing");
  sub->footer(
      "Examples:\n"
      "  mocap render walk.bvh -o walk.png\n"
      "  mocap render content.bvh style.bvh result.bvh -o cmp.png --figures 8 "
      "--label content --label style --label result\n"
      "Left limbs blue, right red; green dots are foot contacts; the grey line is the floor.");
  return Command{sub, [o, &common] { return RunRender(*o, common); }};
});

}  // namespace
}  // namespace mocap_cli
