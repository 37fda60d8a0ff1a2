// Training of the sequence models on a windows folder, with checkpoints that resume exactly.
//
// A run folder holds:
//   checkpoint.pt  the latest state (model, Adam, options, layout, normalization statistics,
//                  epoch and step, random generator state), rewritten atomically at the end of
//                  every epoch and when a run stops early (time budget, step limit, stop flag)
//   model.pt       the same format, with the weights of the best validation epoch
//   log.csv        phase,epoch,step,total,<one column per loss term>: a "train" row per step and
//                  a "val" row per epoch (validation means over the val split)
//   loss.png       the loss curves (train total and reconstruction per step, validation per
//                  epoch), log scale
// Same seed and same thread count give the same losses; a resumed run continues with the same
// batches and noise it would have had, so its final weights equal an unbroken run's.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "style/options.h"

namespace style {

struct Progress {
  int epoch = 0;   // 0-based epoch being trained
  int epochs = 0;  // planned epochs
  std::int64_t step_in_epoch = 0, steps_per_epoch = 0, global_step = 0;
  bool validation = false;  // true for the end-of-epoch report (losses are validation means)
  std::vector<std::pair<std::string, double>> losses;
  double steps_per_second = 0;
  double eta_seconds = 0;  // to the planned end, at the current speed
};
using ProgressFn = std::function<void(const Progress&)>;

struct TrainResult {
  int epochs_done = 0;
  std::int64_t steps = 0;
  double best_val = 0;  // best validation reconstruction (classifier: loss)
  int best_epoch = 0;
  std::string stop_reason;  // "epochs", "early stop", "time budget", "max steps", "stopped"
  double seconds = 0;       // of this invocation
};

struct TrainHooks {
  ProgressFn progress;                      // called after every step and every validation
  const std::atomic<bool>* stop = nullptr;  // set it (e.g. on SIGINT) to stop at the next step
};

// Trains a new model from a windows folder into RUN_DIR (created; must not hold a run).
TrainResult Train(const std::string& data_dir, const std::string& run_dir,
                  const ModelOptions& model, const TrainOptions& train,
                  const TrainHooks& hooks = {});

// What `--resume` may change; zero / negative / empty keeps the checkpoint's value.
struct ResumeOptions {
  int epochs = 0;
  double time_budget_min = -1;
  std::int64_t max_steps = -1;  // < 0: no limit (a limit does not carry over)
  int threads = 0;              // a different thread count may change the losses slightly
  std::string data_dir;         // the windows folder, if it moved
};
// Continues RUN_DIR/checkpoint.pt. Throws mocap::Error for a corrupt or foreign checkpoint.
TrainResult Resume(const std::string& run_dir, const ResumeOptions& options = {},
                   const TrainHooks& hooks = {});

// Sets torch's intra-op threads (OpenMP) and, once per process, one inter-op thread.
void SetThreads(int threads);

}  // namespace style
