// Names and checks of the model and training options.
#include "style/options.h"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <utility>

#include "mocap/error.h"
#include "style/kinds.h"
#include "style/trainer.h"

namespace style {

std::string ToString(CellType c) { return c == CellType::kGru ? "gru" : "lstm"; }

CellType ParseCellType(const std::string& s) {
  if (s == "lstm") return CellType::kLstm;
  if (s == "gru") return CellType::kGru;
  throw mocap::UsageError("unknown cell '" + s + "' (expected lstm or gru)");
}

const std::vector<TermWeight>& CycleTerms() {
  static const std::vector<TermWeight> terms = {
      {"--w-content-judge", &ModelOptions::w_content_judge},
      {"--w-content-kin", &ModelOptions::w_content_kin},
      {"--w-realism", &ModelOptions::w_realism},
      {"--w-ground", &ModelOptions::w_ground},
      {"--w-cell", &ModelOptions::w_cell}};
  return terms;
}

const std::vector<TermWeight>& PositionTerms() {
  static const std::vector<TermWeight> terms = {{"--w-content-kin", &ModelOptions::w_content_kin},
                                                {"--w-ground", &ModelOptions::w_ground}};
  return terms;
}

void ModelOptions::Validate() const {
  if (layers < 1 || hidden < 1 || code < 1)
    throw mocap::UsageError("layers, hidden and code must be >= 1");
  if (Traits(kind).style_code && style_code < 1) throw mocap::UsageError("style code must be >= 1");
  if (target != "style" && target != "content")
    throw mocap::UsageError("classifier target must be 'style' or 'content'");
  for (int h : prior_hidden)
    if (h < 1) throw mocap::UsageError("discriminator layer sizes must be >= 1");
  for (int h : style_hidden)
    if (h < 1) throw mocap::UsageError("discriminator layer sizes must be >= 1");
  if (w_rec < 0 || w_velocity < 0 || w_prior < 0 || w_style_adv < 0 || w_style_cls < 0 ||
      w_cycle < 0 || w_content_adv < 0 || w_content_cls < 0 || w_content_judge < 0 ||
      w_content_kin < 0 || w_realism < 0 || w_ground < 0 || w_cell < 0)
    throw mocap::UsageError("loss weights must be >= 0");
  if (cell_parts < 1) throw mocap::UsageError("--cell-parts must be >= 1");
  if (cell_course < 0) throw mocap::UsageError("--cell-course must be >= 0");
  if (cycle_residual && !(w_cycle > 0))
    throw mocap::UsageError("--cycle-residual needs the cycle term (--w-cycle > 0)");
  const auto adain_only = [&](const std::string& flag) {
    if (kind != ModelKind::kAdain)
      throw mocap::UsageError(flag + " is adain's (got --model " + ToString(kind) + ")");
  };
  for (const auto& term : CycleTerms()) {
    const std::string flag = term.flag;
    const double weight = this->*term.weight;
    if (weight > 0) adain_only(flag);
    if (weight > 0 && !(w_cycle > 0))
      throw mocap::UsageError(std::string(flag) +
                              " needs the cycle term (--w-cycle > 0), or pass " + flag +
                              " 0 with --w-cycle 0");
  }
  if (content_norm != "instance" && content_norm != "mean" && content_norm != "none")
    throw mocap::UsageError("--content-norm must be instance, mean or none (got '" + content_norm +
                            "')");
  if (film_content) adain_only("--film-content");
  if (film_time) adain_only("--film-time");
}

void TrainOptions::Validate() const {
  if (epochs < 1) throw mocap::UsageError("--epochs must be >= 1");
  if (batch < 1) throw mocap::UsageError("--batch must be >= 1");
  if (!(lr > 0)) throw mocap::UsageError("--lr must be > 0");
  if (threads < 1) throw mocap::UsageError("--threads must be >= 1");
  if (time_budget_min < 0) throw mocap::UsageError("--time-budget must be >= 0");
  if (select_modes != "both" && select_modes != "decode" && select_modes != "residual")
    throw mocap::UsageError("--select-modes must be both, decode or residual");
  if (patience < 0) throw mocap::UsageError("--patience must be >= 0");
  if (!(lr_late > 0) || lr_late > 1) throw mocap::UsageError("--lr-late must be in (0, 1]");
  if (!(lr_late_at >= 0) || lr_late_at > 1)
    throw mocap::UsageError("--lr-late-at must be in [0, 1]");
  if (balance != "none" && balance != "cells")
    throw mocap::UsageError("--balance '" + balance + "': want none or cells");
}

void ApplyPreset(const std::string& preset, ModelOptions* m, TrainOptions* t) {
  const auto& traits = Traits(m->kind);
  if (preset == "paper") {
    if (!traits.paper && !traits.classifier)
      throw mocap::UsageError("--preset paper: " + traits.name +
                              " is not one of the paper's models");
    ModelOptions fresh;
    fresh.kind = m->kind;
    fresh.cell = m->cell;
    fresh.target = m->target;
    *m = fresh;
    *t = TrainOptions{};
    return;
  }
  if (preset != "transfer")
    throw mocap::UsageError("unknown preset '" + preset + "' (expected transfer or paper)");
  if (traits.transfer_preset) traits.transfer_preset(m);
  if (traits.transfers()) {
    t->lr_late = 0.3;
    t->lr_late_at = 0.6;
    t->select_transfer = true;
    if (m->kind == ModelKind::kAdain) {
      t->select_modes = "decode";
      t->select_tempo = true;
    }
    // No early stop on the validation reconstruction; the epochs and the budget end the run. On
    // two quiet threads the one command stopped at epoch 45 of 100 after 17 of its 60 minutes,
    // on a plateau that its late drop breaks (docs/RESULTS.md, "The one command on two
    // threads": "both" 0.748 stopped there, 0.777 run to its 100 epochs).
    t->patience = 0;
  }
}

double TrainOptions::LateFactor(double seconds, std::int64_t step, std::int64_t last_step) const {
  if (lr_late >= 1.0) return 1.0;
  double share =
      static_cast<double>(step) / static_cast<double>(std::max<std::int64_t>(1, last_step));
  if (time_budget_min > 0) share = std::max(share, seconds / (time_budget_min * 60));
  return share >= lr_late_at ? lr_late : 1.0;
}

void DistOptions::Validate() const {
  if (world < 1) throw mocap::UsageError("--world-size (WORLD_SIZE) must be >= 1");
  if (rank < 0 || rank >= world)
    throw mocap::UsageError("--rank (RANK) must be in [0, " + std::to_string(world) + ")");
  if (master_addr.empty()) throw mocap::UsageError("--master-addr (MASTER_ADDR) is empty");
  if (master_port < 1 || master_port > 65535)
    throw mocap::UsageError("--master-port (MASTER_PORT) must be in [1, 65535]");
  if (!(timeout_s > 0)) throw mocap::UsageError("--dist-timeout must be > 0 seconds");
}

namespace {

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const long x = std::strtol(v, &end, 10);
  if (*end != '\0' || x < 0 || x > 1 << 30)
    throw mocap::UsageError(std::string("environment variable ") + name + "='" + v +
                            "' is not a non-negative integer");
  return static_cast<int>(x);
}

}  // namespace

DistOptions DistFromEnvironment(int rank, int world, const std::string& addr, int port,
                                double timeout_s) {
  DistOptions d;
  d.enabled = true;
  d.rank = rank >= 0 ? rank : EnvInt("RANK", 0);
  d.world = world >= 0 ? world : EnvInt("WORLD_SIZE", 1);
  if (!addr.empty()) {
    d.master_addr = addr;
  } else if (const char* a = std::getenv("MASTER_ADDR"); a && *a) {
    d.master_addr = a;
  }
  d.master_port = port >= 0 ? port : EnvInt("MASTER_PORT", 29500);
  d.timeout_s = timeout_s;
  d.Validate();
  return d;
}

}  // namespace style
