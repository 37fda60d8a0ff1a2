// mocap render IN.bvh... -o OUT.png : a filmstrip of stick figures, one row per input.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "batch.h"
#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/render.h"
#include "mocap/scene.h"

namespace mocap_cli {
namespace {

struct RenderCli {
  std::vector<std::string> inputs;
  std::string out;
  mocap::RenderOptions render;
  std::vector<std::string> labels;
  bool no_labels = false;
  bool title_given = false;
};

// `inputs` as the rows of one filmstrip written to `out`.
BatchResult RenderOne(const RenderCli& o, const std::vector<std::string>& inputs,
                      const std::vector<std::string>& labels, const std::string& out) {
  std::vector<mocap::Skeleton> skeletons(inputs.size());
  std::vector<mocap::Motion> motions(inputs.size());
  std::vector<mocap::RenderRow> rows;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    mocap::BvhReadOptions ro;
    ro.require_frames = true;
    const mocap::BvhDocument doc = mocap::ReadMotionFile(inputs[i], ro);
    mocap::ToSkeletonMotion(doc, &skeletons[i], &motions[i]);
    std::string label;
    if (!labels.empty())
      label = labels[i];
    else if (!o.no_labels && inputs.size() > 1)
      label = std::filesystem::path(inputs[i]).stem().string();
    rows.push_back({&skeletons[i], &motions[i], label});
  }
  mocap::RenderOptions ro = o.render;
  if (!o.title_given) {
    // The file names, or their count when they would not fit.
    std::string names;
    for (const auto& in : inputs)
      names += (names.empty() ? "" : ", ") + std::filesystem::path(in).filename().string();
    ro.title = names.size() <= 72 ? names : std::to_string(inputs.size()) + " clips";
  }
  const mocap::Image img = mocap::RenderFilmstrip(rows, ro);
  mocap::WritePng(out, img);
  BatchResult result;
  auto& report = result.report;
  report["out"] = out;
  report["inputs"] = inputs;
  report["width"] = img.width;
  report["height"] = img.height;
  report["figures_per_row"] = o.render.frames;
  if (out != "-")
    result.message = "wrote " + out + " (" + std::to_string(img.width) + " x " +
                     std::to_string(img.height) + ")";
  return result;
}

int RunRender(const RenderCli& o, const Common& common) {
  o.render.Validate();
  if (!o.labels.empty() && o.labels.size() != o.inputs.size())
    throw mocap::UsageError("render: give one --label per input");
  if (IsBatchOutput(o.out))  // a filmstrip per input, with its own --label if given
    return RunBatch("render", PlanBatch("render", o.inputs, o.out, {".png"}), common.threads,
                    common, [&](const BatchJob& j) {
                      return RenderOne(o, {j.in},
                                       o.labels.empty()
                                           ? std::vector<std::string>{}
                                           : std::vector<std::string>{o.labels[j.index]},
                                       j.out);
                    });
  OutputFormat("render", o.out, {".png"}, ".png");
  ReportOne(common, RenderOne(o, o.inputs, o.labels, o.out), o.out);
  return kOk;
}

const Registrar reg(50, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<RenderCli>();
  auto* sub = app.add_subcommand(
      "render", "Draw BVH motions as a PNG filmstrip of stick figures (side and front views)");
  sub->add_option("inputs", o->inputs, "BVH files, one row each")->required();
  AddOut(sub, &o->out,
         "output PNG (.png in any case; '-' = standard output); a folder (out/) or a pattern "
         "with {stem} (out/{stem}.png) for a filmstrip per input")
      ->required();
  AddThreads(sub, common);
  sub->add_option("--figures", o->render.frames, "figures per row, evenly spaced over the clip")
      ->capture_default_str();
  // Its older name, before --frames meant frame numbers everywhere else (hidden).
  sub->add_option("--frames", o->render.frames, "use --figures")->group("");
  sub->add_option("--height", o->render.panel_height, "pixels of one view panel")
      ->capture_default_str();
  sub->add_option("--label", o->labels, "row labels (default: file names when several)");
  auto* title = sub->add_option("--title", o->render.title,
                                "title of the header strip (default: the file names; '' for none)");
  sub->add_flag("--no-labels", o->no_labels, "no row labels");
  AddReportFlags(sub, common, "print a JSON report (out, inputs, width, height)", "print nothing");
  sub->footer(
      "Examples:\n"
      "  mocap render walk.bvh -o walk.png\n"
      "  mocap render content.bvh style.bvh result.bvh -o cmp.png --figures 8 "
      "--label content --label style --label result\n"
      "  mocap render data/*.bvh -o strips/ --threads 2     # strips/NAME.png each\n"
      "Left limbs blue, right red; green dots are foot contacts; the grey line is the floor.");
  return Command{sub, [o, &common, title] {
                   o->title_given = title->count() > 0;
                   return RunRender(*o, common);
                 }};
});

}  // namespace
}  // namespace mocap_cli
