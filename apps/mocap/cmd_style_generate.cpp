// mocap generate RUN_DIR -n 10 [--style S] -o OUT/ : sample windows from a trained model.
#include <Eigen/Core>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "command.h"
#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/npy.h"
#include "mocap/retarget.h"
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
  int bvh = 0;
  bool decodable = info.dims == mocap::kFeatureDims;
  mocap::Layout layout = mocap::Layout::Positions70;
  try {
    layout = mocap::ParseLayout(info.layout);
  } catch (const mocap::Error&) {
    decodable = false;
  }
  if (decodable && !o.no_bvh) {
    mocap::FeatureOptions fo;
    fo.layout = layout;
    const auto sk = mocap::TargetSkeleton(mocap::LayoutTarget(layout));
    mocap::BvhChannelLayout bl;
    if (layout == mocap::Layout::Euler70) bl.rotation_order = fo.euler_order;
    for (int i = 0; i < o.n; ++i) {
      Eigen::MatrixXf f(info.window, info.dims);
      for (int t = 0; t < info.window; ++t)
        for (int d = 0; d < info.dims; ++d)
          f(t, d) = w[(static_cast<std::size_t>(i) * info.window + t) * info.dims + d];
      const auto motion = mocap::DecodeFeatures(f, info.fps, fo);
      char name[32];
      std::snprintf(name, sizeof name, "gen_%03d.bvh", i);
      mocap::WriteBvhFile(mocap::FromSkeletonMotion(sk, motion, bl),
                          (fs::path(o.out) / name).string());
      ++bvh;
    }
  }
  if (common.json) {
    nlohmann::ordered_json j;
    j["out"] = o.out;
    j["windows"] = o.n;
    j["style"] = style >= 0 ? info.style_names[style] : std::string("random");
    j["bvh"] = bvh;
    std::cout << j.dump(2) << "\n";
  } else if (!common.quiet) {
    std::cerr << "wrote " << wpath << " (" << o.n << " x " << info.window << " x " << info.dims
              << ")";
    if (bvh) std::cerr << " and " << bvh << " BVH files";
    std::cerr << "\n";
  }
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
  sub->add_option("-o,--out", o->out, "output folder: windows.npy, labels.npy, gen_NNN.bvh")
      ->required();
  sub->add_flag("--no-bvh", o->no_bvh, "write the .npy windows only");
  sub->add_flag("--json", common.json, "print a JSON report");
  sub->add_flag("-q,--quiet", common.quiet, "print nothing");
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
