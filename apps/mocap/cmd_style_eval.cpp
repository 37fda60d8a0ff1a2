// mocap eval RUN_DIR... --data WINDOWS --style-classifier RUN --content-classifier RUN -o OUT:
// the paper's tables (docs/spec.md section 5) for trained models.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.h"
#include "mocap/error.h"
#include "style/evaluate.h"
#include "style/trainer.h"
#include "style_commands.h"

namespace mocap_cli {
namespace {

struct EvalCli {
  std::vector<std::string> runs;
  std::string data, style_clf, content_clf, out;
  style::EvalOptions e;
};

int RunEval(EvalCli& o, const Common& common) {
  o.e.compute.threads = common.threads;
  style::SetThreads(common.threads > 0 ? common.threads : 1);
  if (!common.quiet)
    o.e.progress = [](const std::string& s) { std::cerr << "eval: " << s << "\n"; };
  o.e.Validate();
  const auto data = style::LoadWindows(o.data);
  const auto ev = style::Evaluate(data, o.runs, o.style_clf, o.content_clf, o.e);
  std::vector<std::string> files;
  if (!o.out.empty()) files = style::WriteEvaluation(o.out, ev);
  if (common.json) {
    std::cout << style::EvaluationJson(ev);
  } else if (!common.quiet) {
    std::cout << style::EvaluationTable(ev);
  }
  if (!common.quiet && !files.empty())
    std::cerr << "eval: wrote " << files.size() << " files to " << o.out << "\n";
  return kOk;
}

const Registrar reg(kEvalCommand.order, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<EvalCli>();
  auto* sub = app.add_subcommand(kEvalCommand.name, kEvalCommand.summary);
  sub->add_option("runs", o->runs, "model run folders (svae, saae, model1, model2, adain)")
      ->required();
  sub->add_option("--data", o->data, "windows folder the models were trained on")->required();
  sub->add_option("--split", o->e.split, "split to evaluate: test or val")->capture_default_str();
  sub->add_option("--style-classifier", o->style_clf, "run folder of a style classifier")
      ->required();
  sub->add_option("--content-classifier", o->content_clf, "run folder of a content classifier")
      ->required();
  sub->add_option("-o,--out", o->out, "output folder: eval.json, eval.md, PNG plots");
  sub->add_option("--seed", o->e.seed, "seed of generation and transfer pairs")
      ->capture_default_str();
  sub->add_option("--n-generate", o->e.n_generate, "windows generated from the prior")
      ->capture_default_str()
      ->check(CLI::Range(3, 1000000));
  sub->add_option("--n-test", o->e.n_test, "test windows scored by the likelihood")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  sub->add_option("--likelihood-every", o->e.likelihood_every,
                  "frame step for the likelihood (0 = T/10: 20 for 200-frame windows)")
      ->capture_default_str();
  sub->add_option("--distance-every", o->e.distance_every, "frame step for G2T / T2G")
      ->capture_default_str();
  sub->add_flag("--residual", o->e.residual,
                "also score each Model1 / Model2 with the residual transfer (a NAME+residual row)");
  sub->add_option("--prior", o->e.prior,
                  "what the likelihood's windows are sampled from: model (the paper's) or fitted "
                  "(a Gaussian fitted to the training codes, for every model)")
      ->capture_default_str();
  sub->add_option("--strength", o->e.strength,
                  "share of the style change the transfers apply (1 = the model's)")
      ->capture_default_str();
  sub->add_flag("--run-transfer", o->e.run_transfer,
                "window rows use each run's stored transfer mode and strength (what `mocap "
                "transfer RUN` does) instead of the decode at --strength");
  sub->add_option("--clip-pairs", o->e.clip_pairs,
                  "whole-clip pairs transferred through TransferClip and judged on the whole clip "
                  "(0 = none)")
      ->capture_default_str();
  sub->add_option("--clip-mode", o->e.clip_mode,
                  "whole-clip transfer: run (the run's stored mode and strength), decode or "
                  "residual")
      ->capture_default_str();
  sub->add_option("--clip-strength", o->e.clip_strength,
                  "whole-clip strength (default: the run's)");
  sub->add_flag("--clip-posture", o->e.clip_posture,
                "whole clips transferred with the cells' posture (mocap transfer --posture)");
  sub->add_option("--clip-tempo", o->e.clip_tempo,
                  "whole clips with the style's tempo (mocap transfer --tempo): each content "
                  "clip played faster as the training data's clips of its activity last in the "
                  "two styles, then judged at its new length: run (the run's stored choice), on "
                  "or off")
      ->capture_default_str()
      ->check(CLI::IsMember({"run", "on", "off"}));
  sub->add_option("--threads", common.threads, "threads (default: all cores for the metrics)");
  sub->add_flag("--json", common.json, "print eval.json on standard output instead of the table");
  sub->add_flag("-q,--quiet", common.quiet,
                "print nothing but --json (no table, no progress; the files of -o are written)");
  sub->footer(
      "Example:\n"
      "  mocap eval runs/svae runs/saae runs/model1 runs/model2-5 --data win/ \\\n"
      "      --style-classifier runs/style-clf --content-classifier runs/content-clf -o eval/\n"
      "Transfer pairs each test window with a test window of another style (seeded, the same\n"
      "pairs for every model); G2T/T2G of Model1/Model2 use the transferred windows, of\n"
      "SVAE/SAAE the prior samples. Likelihood and distances are on normalized windows.");
  return Command{sub, [o, &common] { return RunEval(*o, common); }};
});

}  // namespace
}  // namespace mocap_cli
