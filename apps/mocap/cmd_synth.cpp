// mocap synth -o DIR : procedural labelled sample motion on mocap21, written as BVH.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/error.h"
#include "mocap/synth.h"

namespace mocap_cli {
namespace {

struct SynthCli {
  std::string out = "samples/generated";
  mocap::SynthOptions synth;
};

int RunSynth(const SynthCli& o, const Common& common) {
  o.synth.Validate();
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) throw mocap::IoError(o.out + ": cannot create: " + ec.message());
  const std::vector<mocap::SynthClip> clips = mocap::Synthesize(o.synth);
  const mocap::Skeleton sk = mocap::Mocap21Skeleton();
  long long frames = 0;
  std::vector<std::string> names;
  for (const auto& c : clips) {
    names.push_back(c.name);
    const mocap::BvhDocument doc = mocap::FromSkeletonMotion(sk, c.motion);
    mocap::WriteBvhFile(doc, (std::filesystem::path(o.out) / c.name).string());
    frames += c.motion.num_frames;
  }
  nlohmann::ordered_json report;
  report["out"] = o.out;
  report["clips"] = names;
  report["frames"] = frames;
  report["fps"] = o.synth.fps;
  report["seed"] = o.synth.seed;
  Report(common, report,
         "wrote " + std::to_string(clips.size()) + " clips (" + std::to_string(frames) +
             " frames, " + NumberText(frames / o.synth.fps) + " s at " + NumberText(o.synth.fps) +
             " fps) to " + o.out + "/ as synth_{content}_{style}_{take}.bvh, seed " +
             std::to_string(o.synth.seed));
  return kOk;
}

const Registrar reg(60, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<SynthCli>();
  auto* sub = app.add_subcommand(
      "synth",
      "Procedural labelled sample motion (walk, run, wave, turn x proud, sad, tired, "
      "angry) on mocap21, as BVH");
  sub->add_option("-o,--out", o->out, "output folder")->capture_default_str();
  sub->add_option("--seed", o->synth.seed, "random seed (same seed, same files)")
      ->capture_default_str();
  sub->add_option("--takes", o->synth.takes, "takes per (content, style)")->capture_default_str();
  sub->add_option("--length", o->synth.frames, "frames per clip")->capture_default_str();
  // Its older name, before --frames meant frame numbers everywhere else (hidden).
  sub->add_option("--frames", o->synth.frames, "use --length")->group("");
  sub->add_option("--fps", o->synth.fps, "frame rate")->capture_default_str();
  sub->add_option("--contents", o->synth.contents, "subset of walk, run, wave, turn");
  sub->add_option("--styles", o->synth.styles, "subset of proud, sad, tired, angry");
  AddReportFlags(sub, common, "print a JSON report (out, clips, frames, fps, seed)",
                 "print nothing");
  sub->footer(
      "Examples:\n"
      "  mocap synth -o samples/generated/\n"
      "  mocap synth -o /tmp/s --seed 7 --takes 2 --contents walk --styles sad proud\n"
      "  mocap windows samples/generated/ -o /tmp/win --window 30 --stride 5\n"
      "Files are named synth_{content}_{style}_{take}.bvh, which `mocap windows` labels.");
  return Command{sub, [o, &common] { return RunSynth(*o, common); }};
});

}  // namespace
}  // namespace mocap_cli
