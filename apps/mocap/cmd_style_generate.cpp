// mocap generate RUN_DIR -n 10 [--style S] -o OUT/ : sample windows from a trained model.
#include <Eigen/Core>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/npy.h"
#include "mocap/retarget.h"
#include "mocap/scene.h"
#include "style/model.h"
#include "style_commands.h"

namespace mocap_cli {
namespace {

namespace fs = std::filesystem;

struct GenerateCli {
  std::string run, out, style;
  int n = 10;
  std::uint64_t seed = 1;
  bool no_bvh = false;
  std::string rig;  // --rig FILE.bvh: the BVH files on that skeleton ("" = mocap21)
};

int RunGenerate(const GenerateCli& o, const Common& common) {
  const auto model = style::Model::Load(o.run);
  const auto& info = model.info();
  const int style = o.style.empty() ? -1 : model.StyleIndex(o.style);
  const auto w = model.Generate(o.n, style, o.seed);
  fs::create_directories(o.out);
  const std::string wpath = (fs::path(o.out) / "windows.npy").string();
  mocap::WriteNpy(wpath, mocap::NpyType::Float32, {o.n, info.window, info.dims}, w.data());
  std::vector<std::int32_t> labels(2 * o.n, -1);
  for (int i = 0; i < o.n; ++i) labels[2 * i + 1] = style;
  mocap::WriteNpy((fs::path(o.out) / "labels.npy").string(), mocap::NpyType::Int32, {o.n, 2},
                  labels.data());
  std::unique_ptr<mocap::BvhDocument> rig;
  if (!o.rig.empty()) {
    if (o.no_bvh) throw mocap::UsageError("generate: --rig writes BVH files; drop --no-bvh");
    rig = std::make_unique<mocap::BvhDocument>(mocap::ReadMotionFile(o.rig));
  }
  int bvh = 0;
  if (mocap::HasSkeleton(info.layout) && !o.no_bvh) {
    for (int i = 0; i < o.n; ++i) {
      mocap::FeatureClip fc;
      fc.layout = info.layout;
      fc.fps = info.fps;
      fc.frames = Eigen::Map<const mocap::FeatureMatrix>(
          w.data() + static_cast<std::size_t>(i) * info.window * info.dims, info.window, info.dims);
      char name[32];
      std::snprintf(name, sizeof name, "gen_%03d.bvh", i);
      const std::string path = (fs::path(o.out) / name).string();
      if (rig)
        NamingFileOnError(o.rig, rig.get(), [&] {
          mocap::WriteFeatureClipOnRig(fc, mocap::FeatureOptions{}, path, *rig, nullptr);
        });
      else
        mocap::WriteFeatureClip(fc, mocap::FeatureOptions{}, path);
      ++bvh;
    }
  }
  nlohmann::ordered_json j;
  j["out"] = o.out;
  j["windows"] = o.n;
  j["style"] = style >= 0 ? info.style_names[style] : std::string("random");
  j["bvh"] = bvh;
  j["rig"] = o.rig.empty() ? std::string("canonical") : o.rig;
  Report(common, j,
         "wrote " + wpath + " (" + std::to_string(o.n) + " x " + std::to_string(info.window) +
             " x " + std::to_string(info.dims) + ")" +
             (bvh ? " and " + std::to_string(bvh) + " BVH files" : std::string()));
  return kOk;
}

const Registrar reg(kGenerateCommand.order, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<GenerateCli>();
  auto* sub = app.add_subcommand(kGenerateCommand.name, kGenerateCommand.summary);
  sub->add_option("run", o->run, "run folder (mocap train -o) or checkpoint file")->required();
  sub->add_option("-n", o->n, "windows to generate")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  sub->add_option("--style", o->style, "style name or index (Model1, Model2; default random)");
  sub->add_option("--seed", o->seed, "random seed")->capture_default_str();
  AddOut(sub, &o->out, "output folder: windows.npy, labels.npy, gen_NNN.bvh")->required();
  sub->add_flag("--no-bvh", o->no_bvh, "write the .npy windows only");
  sub->add_option("--rig", o->rig,
                  "write the BVH files onto the skeleton of this BVH (positions70; mocap "
                  "retarget --to) instead of mocap21");
  AddReportFlags(sub, common, "print a JSON report");
  sub->footer(
      "Examples:\n"
      "  mocap generate runs/m2 -n 10 --style happy -o gen/\n"
      "  mocap generate runs/svae -n 100 --no-bvh -o gen/\n"
      "Windows are in physical units, like a windows folder's; BVH files are decoded on the\n"
      "layout's canonical skeleton when the layout is positions70 or euler70.");
  return Command{sub, [o, &common] { return RunGenerate(*o, common); }};
});

}  // namespace
}  // namespace mocap_cli
