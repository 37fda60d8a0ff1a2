// mocap train --model KIND --data WINDOWS_DIR -o RUN_DIR : train a sequence model (libstyle).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include <unistd.h>

#include "command.h"
#include "mocap/error.h"
#include "mocap/windows.h"
#include "style/kinds.h"
#include "style/options.h"
#include "style/trainer.h"
#include "style_commands.h"
#include "style_recipe.h"

namespace mocap_cli {
namespace {

struct TrainCli {
  std::string model, target = "style", data, out, resume, cell = "lstm", init, preset = "transfer";
  // Options the preset may set: each with the copy from the preset's values, applied when the
  // user did not give the option.
  std::vector<std::pair<CLI::Option*, std::function<void(TrainCli&, const style::ModelOptions&,
                                                         const style::TrainOptions&)>>>
      preset_fields;
  style::ModelOptions m;
  style::TrainOptions t;
  bool first_layer_only = false;
  int epochs = 0;
  double budget = -1;
  std::int64_t max_steps = -1;
  bool distributed = false, in_memory = false;
  int rank = -1, world = -1, port = -1;
  std::string addr;
  double dist_timeout = 60;
};

std::atomic<bool> g_stop{false};

extern "C" void OnInterrupt(int) {
  g_stop = true;
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

std::string Clock(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--";
  const long v = static_cast<long>(s + 0.5);
  char buf[32];
  if (v >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", v / 3600, v / 60 % 60, v % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld", v / 60, v % 60);
  return buf;
}

// Progress on standard error. On a terminal, one line redrawn in place; otherwise (a log
// file, a pipe) plain lines without carriage returns or escape codes: the validation of each
// epoch and a step line every 30 seconds.
std::string Number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

class Bar {
 public:
  explicit Bar(bool quiet) : quiet_(quiet), tty_(::isatty(2) != 0) {}
  void operator()(const style::Progress& p) {
    if (quiet_) return;
    const auto now = std::chrono::steady_clock::now();
    std::ostringstream s;
    s.precision(4);
    const char* redraw = tty_ ? "\r" : "";
    const char* clear = tty_ ? "\033[K" : "";
    if (p.validation) {
      s << redraw << "epoch " << p.epoch + 1 << "/" << p.epochs << " validation:";
      for (const auto& [k, v] : p.losses) s << " " << k << " " << v;
      std::cerr << s.str() << clear << "\n";
      return;
    }
    const auto every = tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(30000);
    if (last_.time_since_epoch().count() == 0) last_ = now;  // the first line after `every`
    if ((tty_ && p.step_in_epoch == p.steps_per_epoch) || now - last_ >= every) {
      last_ = now;
    } else {
      return;
    }
    const int width = 20;
    const int fill =
        static_cast<int>(width * p.step_in_epoch / std::max<std::int64_t>(1, p.steps_per_epoch));
    s << redraw << "epoch " << p.epoch + 1 << "/" << p.epochs << " [" << std::string(fill, '#')
      << std::string(width - fill, '.') << "] step " << p.step_in_epoch << "/" << p.steps_per_epoch;
    for (const auto& [k, v] : p.losses) s << " " << k << " " << v;
    s.precision(3);
    s << " | " << p.steps_per_second << " step/s, ETA " << Clock(p.eta_seconds);
    std::cerr << s.str() << clear << (tty_ ? "" : "\n") << std::flush;
  }
  bool tty() const { return tty_; }

 private:
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point last_{};
};

// Whether the option with long name `flag` (e.g. "--w-cycle") was given on the command line.
bool Given(const TrainCli& o, const std::string& flag) {
  for (const auto& [opt, copy] : o.preset_fields)
    if (opt->check_lname(flag.substr(2))) return opt->count() > 0;
  return false;
}

// The preset's terms that this run cannot have, dropped; the same terms given on the command
// line are kept, and refused by the options' and the trainer's checks with a message saying why.
// With --w-cycle 0 the terms on the cycle's transfer go; on windows other than positions70 the
// terms measured in metres on its joints do (a missing or unreadable manifest: the trainer says).
void DropPresetTermsTheRunCannotHave(TrainCli& o) {
  // A term the preset set: nonzero and not given.
  auto from_preset = [&](const style::TermWeight& t) {
    return o.m.*t.weight > 0 && !Given(o, t.flag);
  };
  if (Given(o, "--w-cycle") && !(o.m.w_cycle > 0)) {
    for (const auto& t : style::CycleTerms())
      if (from_preset(t)) o.m.*t.weight = 0;
    if (!Given(o, "--cycle-residual")) o.m.cycle_residual = false;
  }
  const auto& metric = style::PositionTerms();
  if (std::none_of(metric.begin(), metric.end(), from_preset)) return;
  try {
    if (mocap::ReadWindowsManifest(o.data).layout == mocap::Layout::Positions70) return;
  } catch (const mocap::Error&) {
    return;
  }
  for (const auto& t : metric)
    if (from_preset(t)) o.m.*t.weight = 0;
}

int RunTrain(TrainCli& o, const Common& common) {
  style::TrainHooks hooks;
  hooks.in_memory = o.in_memory;
  if (o.distributed) {
    // A peer that dies mid-step closes its socket; writing to it must be an error this rank
    // reports (exit 1), not a SIGPIPE that kills it (exit 141) when the write comes first.
    std::signal(SIGPIPE, SIG_IGN);
    hooks.dist = style::DistFromEnvironment(o.rank, o.world, o.addr, o.port, o.dist_timeout);
  } else if (o.rank >= 0 || o.world >= 0 || !o.addr.empty() || o.port >= 0)
    throw mocap::UsageError(
        "--rank, --world-size, --master-addr and --master-port need --distributed");
  const int rank = hooks.dist.enabled ? hooks.dist.rank : 0;
  // Only rank 0 draws the progress bar; every rank prints its summary.
  Bar bar(common.quiet || common.json || rank != 0);
  hooks.progress = [&bar](const style::Progress& p) { bar(p); };
  hooks.stop = &g_stop;
  std::signal(SIGINT, OnInterrupt);
  style::TrainResult r;
  std::string run = o.out;
  if (!o.resume.empty()) {
    if (!o.init.empty()) throw mocap::UsageError("--init starts a new run; it cannot --resume");
    run = o.resume;
    style::ResumeOptions ro;
    ro.epochs = o.epochs;
    ro.time_budget_min = o.budget;
    ro.max_steps = o.max_steps;
    ro.threads = common.threads;
    ro.data_dir = o.data;
    r = style::Resume(run, ro, hooks);
  } else {
    // The product's transfer model (docs/RESULTS.md: it beats Model2 at the same budget).
    if (o.model.empty()) o.model = "adain";
    if (o.data.empty() || o.out.empty()) throw mocap::UsageError("--data and -o are required");
    o.m.kind = style::ParseModelKind(o.model);
    o.m.cell = style::ParseCellType(o.cell);
    o.m.target = o.target;
    o.m.condition_every_layer = !o.first_layer_only;
    {
      style::ModelOptions pm;
      pm.kind = o.m.kind;
      pm.cell = o.m.cell;
      pm.target = o.m.target;
      style::TrainOptions pt;
      style::ApplyPreset(o.preset, &pm, &pt);
      for (auto& [opt, copy] : o.preset_fields)
        if (opt->count() == 0) copy(o, pm, pt);
      DropPresetTermsTheRunCannotHave(o);
    }
    if (o.epochs > 0) o.t.epochs = o.epochs;
    if (o.budget >= 0) o.t.time_budget_min = o.budget;
    if (o.max_steps >= 0) o.t.max_steps = o.max_steps;
    o.t.threads =
        common.threads > 0
            ? common.threads
            : std::max(1, std::min<int>(style::Traits(o.m.kind).train_threads,
                                        static_cast<int>(std::thread::hardware_concurrency())));
    hooks.init_from = o.init;
    r = style::Train(o.data, run, o.m, o.t, hooks);
  }
  std::signal(SIGINT, SIG_DFL);
  if (common.json) {
    nlohmann::ordered_json j;
    j["run"] = run;
    j["epochs"] = r.epochs_done;
    j["steps"] = r.steps;
    j["best_val"] = r.best_val;
    j["best_epoch"] = r.best_epoch;
    j["stop"] = r.stop_reason;
    j["seconds"] = r.seconds;
    j["step_seconds"] = r.step_seconds;
    j["world"] = r.world;
    j["comm_seconds"] = r.comm_seconds;
    j["parameters"] = r.parameters;
    if (!o.init.empty())
      j["init"] = {{"from", o.init}, {"copied", r.init_copied}, {"fresh", r.init_fresh}};
    if (hooks.dist.enabled) j["rank"] = rank;
    char fnv[17];
    std::snprintf(fnv, sizeof fnv, "%016llx", static_cast<unsigned long long>(r.weights_fnv));
    j["weights_fnv"] = fnv;
    if (r.transfer.chosen) j["transfer"] = RecipeJson(r.transfer);
    std::cout << j.dump(2) << "\n";
  } else if (!common.quiet) {
    std::cerr << (bar.tty() ? "\r\033[K" : "")
              << (r.world > 1
                      ? "rank " + std::to_string(rank) + " of " + std::to_string(r.world) + ": "
                      : std::string())
              << run << ": " << r.epochs_done << " epochs, " << r.steps << " steps in "
              << Clock(r.seconds) << " (" << r.stop_reason << "); "
              << (std::isfinite(r.best_val) ? "best validation " + Number(r.best_val) +
                                                  " at epoch " + std::to_string(r.best_epoch)
                                            : std::string("no epoch finished, so no validation yet "
                                                          "(the run's model is checkpoint.pt)"))
              << "\n";
    if (r.transfer.chosen) std::cerr << "  " << RecipeLine(r.transfer) << "\n";
    if (!o.init.empty()) {
      std::cerr << "  started from " << o.init << ": " << r.init_copied << " parameters copied";
      for (std::size_t i = 0; i < r.init_fresh.size(); ++i)
        std::cerr << (i == 0 ? "; fresh: " : ", ") << r.init_fresh[i];
      std::cerr << "\n";
    }
  }
  return kOk;
}

const Registrar reg(kTrainCommand.order, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<TrainCli>();
  // An option whose default comes from --preset (style::ApplyPreset).
  auto model_field = [o](auto member, CLI::Option* opt) {
    o->preset_fields.emplace_back(
        opt, [member](TrainCli& t, const style::ModelOptions& pm, const style::TrainOptions&) {
          t.m.*member = pm.*member;
        });
    return opt;
  };
  auto train_field = [o](auto member, CLI::Option* opt) {
    o->preset_fields.emplace_back(
        opt, [member](TrainCli& t, const style::ModelOptions&, const style::TrainOptions& pt) {
          t.t.*member = pt.*member;
        });
    return opt;
  };
  auto* sub = app.add_subcommand(kTrainCommand.name, kTrainCommand.summary);
  sub->add_option("--model", o->model, style::KindList() + " (default adain, the transfer model)");
  sub->add_option("--preset", o->preset,
                  "defaults for the kind: transfer (the best transfer recipe; docs/models.md) or "
                  "paper (the paper's settings, for its tables); flags given override it")
      ->capture_default_str();
  sub->add_option("--target", o->target, "classifier: style or content")->capture_default_str();
  sub->add_option("--data", o->data, "windows folder (mocap windows -o)");
  sub->add_option("-o,--out", o->out, "run folder to create");
  sub->add_option("--resume", o->resume,
                  "continue the run in this folder exactly (--time-budget and --max-steps are "
                  "this command's own: the first run's do not carry over)");
  sub->add_option("--epochs", o->epochs, "epochs (default 100)");
  sub->add_option("--time-budget", o->budget, "stop after this many minutes (with a checkpoint)");
  sub->add_option("--max-steps", o->max_steps, "stop after this many steps in all");
  train_field(&style::TrainOptions::patience,
              sub->add_option(
                  "--patience", o->t.patience,
                  "early stop after N epochs without a better validation reconstruction (0 = off; "
                  "default 10, 0 in the transfer preset)"));
  train_field(&style::TrainOptions::batch,
              sub->add_option("--batch", o->t.batch, "windows per step"));
  train_field(&style::TrainOptions::lr, sub->add_option("--lr", o->t.lr, "Adam learning rate"));
  sub->add_option("--seed", o->t.seed, "random seed")->capture_default_str();
  sub->add_option("--threads", common.threads,
                  "torch intra-op threads (default: the kind's fastest, 1 for the LSTM kinds, 2 "
                  "for adain)");
  sub->add_option("--cell", o->cell, "lstm or gru")->capture_default_str();
  model_field(&style::ModelOptions::layers,
              sub->add_option("--layers", o->m.layers, "recurrent layers"));
  model_field(&style::ModelOptions::hidden,
              sub->add_option("--hidden", o->m.hidden, "units per recurrent layer"));
  model_field(&style::ModelOptions::code,
              sub->add_option("--code", o->m.code, "content code size"));
  model_field(&style::ModelOptions::style_code,
              sub->add_option("--style-dim", o->m.style_code, "Model2 style code size (2, 3, 5)"));
  sub->add_flag("--first-layer-only", o->first_layer_only,
                "feed the code to the first decoder layer only");
  model_field(&style::ModelOptions::w_rec,
              sub->add_option("--w-rec", o->m.w_rec, "reconstruction weight"));
  model_field(&style::ModelOptions::w_velocity,
              sub->add_option("--w-vel", o->m.w_velocity, "velocity term weight"));
  model_field(&style::ModelOptions::w_prior,
              sub->add_option("--w-prior", o->m.w_prior, "prior adversary (SVAE: KL) weight"));
  model_field(
      &style::ModelOptions::w_style_adv,
      sub->add_option("--w-style-adv", o->m.w_style_adv, "reversed style discriminator weight"));
  model_field(&style::ModelOptions::w_style_cls,
              sub->add_option("--w-style-cls", o->m.w_style_cls, "Model2 style classifier weight"));
  model_field(
      &style::ModelOptions::w_cycle,
      sub->add_option("--w-cycle", o->m.w_cycle,
                      "Model2 transfer-consistency weight (beyond the paper; default 0 = off)")
          ->check(CLI::NonNegativeNumber));
  model_field(&style::ModelOptions::w_content_adv,
              sub->add_option("--w-content-adv", o->m.w_content_adv,
                              "Model2 and adain: reversed content discriminator on the style code "
                              "(beyond the paper; default 0 = off; needs content labels)")
                  ->check(CLI::NonNegativeNumber));
  model_field(
      &style::ModelOptions::w_content_cls,
      sub->add_option(
             "--w-content-cls", o->m.w_content_cls,
             "Model2 content classifier on the content code, and with --w-cycle on the "
             "transferred window's (beyond the paper; default 0 = off; needs content labels)")
          ->check(CLI::NonNegativeNumber));
  model_field(
      &style::ModelOptions::w_content_judge,
      sub->add_option("--w-content-judge", o->m.w_content_judge,
                      "adain with --w-cycle: a content judge, learned from real windows only, "
                      "must read each transferred window as its source's activity (beyond the "
                      "paper; default 0 = off; needs content labels)")
          ->check(CLI::NonNegativeNumber));
  model_field(
      &style::ModelOptions::w_content_kin,
      sub->add_option("--w-content-kin", o->m.w_content_kin,
                      "adain with --w-cycle: each transfer keeps its hands' height above the "
                      "shoulders (within 5 cm) and their sideways speed (within 1 cm a frame), "
                      "measured on the motion by no learned model (beyond the paper; default 0 "
                      "= off; positions70 windows)")
          ->check(CLI::NonNegativeNumber));
  model_field(
      &style::ModelOptions::w_realism,
      sub->add_option("--w-realism", o->m.w_realism,
                      "adain with --w-cycle: a discriminator given the (activity, style) cell "
                      "learns real windows against transfers, and each transfer must pass for a "
                      "real window of its source's activity in its partner's style (beyond the "
                      "paper; default 0 = off; needs content labels)")
          ->check(CLI::NonNegativeNumber));
  model_field(
      &style::ModelOptions::w_ground,
      sub->add_option("--w-ground", o->m.w_ground,
                      "adain with --w-cycle: each transfer's lowest foot stays within 1 cm of its "
                      "source's height, frame by frame, so that it stands where the source stands "
                      "(beyond the paper; 1 in adain's transfer preset, which drops it for "
                      "windows other than positions70 and with --w-cycle 0; else 0 = off)")
          ->check(CLI::NonNegativeNumber));
  model_field(
      &style::ModelOptions::w_cell,
      sub->add_option("--w-cell", o->m.w_cell,
                      "adain with --w-cycle: each transfer moves its source's per-feature mean "
                      "and spread over the window as real windows of its activity move between "
                      "its style and the partner's (the training split's cells; beyond the "
                      "paper; 1 in adain's transfer preset, which drops it with --w-cycle 0; "
                      "else 0 = off; needs content labels)")
          ->check(CLI::NonNegativeNumber));
  model_field(&style::ModelOptions::cell_parts,
              sub->add_option("--cell-parts", o->m.cell_parts,
                              "with --w-cell: match the window's mean in this many equal "
                              "stretches of its frames, each against the cells' mean over the "
                              "same stretch, so that a style's offset follows the course of the "
                              "motion (arms down at a raise's ends) instead of a constant shift "
                              "(beyond the paper; default 1 = the whole window; with "
                              "--cell-course no better than another training seed, "
                              "docs/RESULTS.md)")
                  ->check(CLI::PositiveNumber));
  model_field(&style::ModelOptions::cell_course,
              sub->add_option("--cell-course", o->m.cell_course,
                              "with --cell-parts > 1: each stretch's target comes from the "
                              "cells' course, their frames' mean at each of this many equal "
                              "shares of their clips' length, read at the phases of the "
                              "window's own frames (a raise's end against the ends of real "
                              "raises; needs the windows' provenance; beyond the paper; "
                              "default 0 = off)")
                  ->check(CLI::NonNegativeNumber));
  model_field(
      &style::ModelOptions::cycle_residual,
      sub->add_flag("--cycle-residual", o->m.cycle_residual,
                    "Model2 with --w-cycle: the cycle transfers residually, as transfer --residual "
                    "does (beyond the paper)"));
  model_field(&style::ModelOptions::content_norm,
              sub->add_option("--content-norm", o->m.content_norm,
                              "adain: normalize the content code over time by instance (mean "
                              "and scale), mean (mean only; the transfer preset) or none"));
  model_field(&style::ModelOptions::film_content,
              sub->add_flag("--film-content,!--no-film-content", o->m.film_content,
                            "adain: the decoder's scale and shift come from the style code and a "
                            "summary of the content code, so that a style's posture can differ "
                            "by activity (a feminine raise is not a feminine wave; on in adain's "
                            "transfer preset, --no-film-content turns it off)"));
  model_field(
      &style::ModelOptions::film_time,
      sub->add_flag(
          "--film-time", o->m.film_time,
          "adain: part of the decoder's scale and shift varies along the "
          "window, from the content code every 4 frames beside the style code, "
          "so that a style can hold the arms differently while a motion swings "
          "and while it rests (starts as the plain FiLM; off: it did no better than another "
          "training seed, docs/RESULTS.md)"));
  train_field(&style::TrainOptions::lr_late,
              sub->add_option("--lr-late", o->t.lr_late,
                              "learning-rate factor late in training (1 = none; transfer preset "
                              "0.3)"));
  train_field(&style::TrainOptions::lr_late_at,
              sub->add_option("--lr-late-at", o->t.lr_late_at,
                              "share of the run after which --lr-late applies: of the time "
                              "budget or of the epochs' steps, whichever is further along "
                              "(default 0.6)"));
  train_field(&style::TrainOptions::balance,
              sub->add_option("--balance", o->t.balance,
                              "rows of an epoch: none (each window once; the paper) or cells "
                              "(each (content, style) cell the same share, no window more than "
                              "4 times an epoch on average; short clips weigh as long ones)"));
  train_field(&style::TrainOptions::select_transfer,
              sub->add_flag("--select-transfer,!--no-select-transfer", o->t.select_transfer,
                            "choose the run's default transfer mode and strength on the "
                            "validation split at the end (on with the transfer preset)"));
  train_field(&style::TrainOptions::select_modes,
              sub->add_option("--select-modes", o->t.select_modes,
                              "the modes that choice compares: both (decode and residual), "
                              "decode or residual (adain's transfer preset: decode; "
                              "docs/RESULTS.md says why)")
                  ->check(CLI::IsMember({"both", "decode", "residual"})));
  train_field(&style::TrainOptions::select_tempo,
              sub->add_flag("--select-tempo,!--no-select-tempo", o->t.select_tempo,
                            "that choice, and the run's transfer, take the style's tempo (the "
                            "content clip played faster as the training clips of its activity "
                            "last in the two styles; adain's transfer preset: on)"));
  sub->add_option("--init", o->init,
                  "start from the weights of this run (its model.pt) or checkpoint file: "
                  "parameters matching by name and shape are copied, new heads start fresh; "
                  "optimizer and steps start afresh (fine-tuning with other terms or --lr)");
  sub->add_flag("--in-memory", o->in_memory,
                "read the windows into RAM (default: memory-map them, so data larger than RAM "
                "trains)");
  sub->add_flag("--distributed", o->distributed,
                "data-parallel training over processes with c10d/Gloo (docs/scaling.md)");
  sub->add_option("--rank", o->rank, "this process's rank (default: $RANK, else 0)");
  sub->add_option("--world-size", o->world, "number of ranks (default: $WORLD_SIZE, else 1)");
  sub->add_option("--master-addr", o->addr,
                  "rank 0's address (default: $MASTER_ADDR, else 127.0.0.1)");
  sub->add_option("--master-port", o->port,
                  "rank 0's store port (default: $MASTER_PORT, else 29500)");
  sub->add_option("--dist-timeout", o->dist_timeout,
                  "seconds to wait for a peer before stopping with an error")
      ->capture_default_str();
  sub->add_flag("--json", common.json, "print a JSON summary on stdout (no progress bar)");
  sub->add_flag("-q,--quiet", common.quiet, "no progress bar");
  sub->footer(
      "Examples:\n"
      "  mocap train --model model2 --data windows/ -o runs/m2 --epochs 50 --time-budget 30\n"
      "  mocap train --model classifier --target content --data windows/ -o runs/cls\n"
      "  mocap train --resume runs/m2 --epochs 80\n"
      "  mocap train --model model2 --init runs/m2 --lr 3e-4 --w-content-cls 1 --data windows/ "
      "-o runs/m2-ft\n"
      "  # two ranks on one machine (or MASTER_ADDR=host0 on several):\n"
      "  mocap train --distributed --rank 0 --world-size 2 --model model2 --data w/ -o runs/d &\n"
      "  mocap train --distributed --rank 1 --world-size 2 --model model2 --data w/ -o runs/d\n"
      "RUN_DIR gets checkpoint.pt (latest, resumable), model.pt (best validation), log.csv\n"
      "(every loss term per step, validation per epoch) and loss.png. Ctrl-C stops after the\n"
      "current step with a checkpoint. Same seed and --threads: same losses.\n"
      "Distributed: --batch is the global batch, split across the ranks; rank 0 writes RUN_DIR;\n"
      "--resume needs every rank to see the same run folder. Exit 1 if a peer fails.");
  return Command{sub, [o, &common] { return RunTrain(*o, common); }};
});

}  // namespace
}  // namespace mocap_cli
