// mocap tune RUN [--data W] : chooses a run's default transfer (mode and strength) again, as
// `mocap train` does at the end of a run, and stores it in the run (style::ChooseTransfer).
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "command.h"
#include "style/trainer.h"
#include "style_commands.h"
#include "style_recipe.h"

namespace mocap_cli {
namespace {

struct TuneCli {
  std::string run;
  style::ChooseOptions o;
};

int RunTune(const TuneCli& t, const Common& common) {
  auto o = t.o;
  if (common.threads > 0) o.threads = common.threads;
  if (!common.quiet && !common.json)
    std::cerr << "tune: " << t.run << ": choosing the default transfer (about "
              << static_cast<int>(o.seconds) << " s)\n";
  const auto r = style::ChooseTransfer(t.run, o);
  if (common.json) {
    nlohmann::ordered_json j;
    j["run"] = t.run;
    j["transfer"] = RecipeJson(r);
    std::cout << j.dump(2) << "\n";
  } else if (!common.quiet) {
    std::cerr << t.run << ": " << RecipeLine(r) << "\n";
    if (!r.candidates.empty()) {
      std::cerr
          << "  candidates (style hit, content kept, kinematic kept, skating ratio, score):\n";
      for (const auto& c : r.candidates) {
        char line[160];
        std::snprintf(line, sizeof line, "    %-8s %.2f  %.3f  %.3f  %.3f  %.2f  %.3f%s\n",
                      c.mode.c_str(), c.strength, c.style_hit, c.content_kept, c.activity_kept,
                      c.skating_ratio, c.score,
                      c.mode == r.mode && c.strength == r.strength ? "  <- stored" : "");
        std::cerr << line;
      }
    }
  }
  return kOk;
}

const Registrar reg(kTuneCommand.order, [](CLI::App& app, Common& common) {
  auto t = std::make_shared<TuneCli>();
  auto* sub = app.add_subcommand(kTuneCommand.name, kTuneCommand.summary);
  sub->add_option("run", t->run, "run folder (a kind that transfers: model1, model2, adain)")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--data", t->o.data_dir,
                  "windows folder (default: the one the run was trained on)");
  sub->add_option("--modes", t->o.modes,
                  "the modes compared: both, decode or residual (default: the run's, "
                  "`mocap train --select-modes`)")
      ->check(CLI::IsMember({"both", "decode", "residual"}));
  sub->add_option("--tempo", t->o.tempo,
                  "the candidates with the style's tempo: on or off (default: the run's, "
                  "`mocap train --select-tempo`)")
      ->check(CLI::IsMember({"on", "off"}));
  sub->add_option("--seconds", t->o.seconds,
                  "time for the judges and the clip pairs (at least 60 pairs are judged)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--threads", common.threads, "threads (default: the run's)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--seed", t->o.seed, "judges' and pairs' seed (default: the run's seed + 31)");
  sub->add_flag("--json", common.json, "print the choice and every candidate as JSON");
  sub->add_flag("-q,--quiet", common.quiet, "print nothing");
  sub->footer(
      "A run trained with the transfer preset (`mocap train`'s default) has already chosen its\n"
      "transfer; `mocap tune` chooses again, e.g. for a run made before the whole-clip choice,\n"
      "one trained with --no-select-transfer, or on another windows folder. The choice is made\n"
      "on whole validation clips, transferred and written as `mocap transfer` writes them: two\n"
      "small judges trained on real training windows, and the kinematic reading of the motion\n"
      "(no learned model), score decode and residual (or the run's --select-modes) at strengths\n"
      "0.5 to 1.5. The test split is\n"
      "never used. The run's model.pt and checkpoint.pt keep their weights.\n"
      "Example:\n"
      "  mocap tune runs/adain && mocap transfer runs/adain --content walk.bvh --style proud.bvh"
      " -o out.bvh");
  return Command{sub, [t, &common] { return RunTune(*t, common); }};
});

}  // namespace
}  // namespace mocap_cli
