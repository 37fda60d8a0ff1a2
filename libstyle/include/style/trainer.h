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
  // To the first of the planned epochs, TrainOptions::max_steps and the time budget's end (the
  // transfer choice included), at the current speed.
  double eta_seconds = 0;
};
using ProgressFn = std::function<void(const Progress&)>;

struct TrainResult {
  int epochs_done = 0;
  std::int64_t steps = 0;
  double best_val = 0;  // best validation reconstruction (classifier: loss)
  int best_epoch = 0;
  std::string stop_reason;  // "epochs", "early stop", "time budget", "max steps", "stopped"
  double seconds = 0;       // of this invocation
  double step_seconds = 0;  // of `seconds`, in training steps (no validation, codebook, saving)
  // FNV-1a of every parameter's bytes at the end: equal on all ranks of a distributed run
  // (checked before returning), and a quick way to compare two runs bit for bit.
  std::uint64_t weights_fnv = 0;
  int world = 1;                // ranks that trained
  double comm_seconds = 0;      // of `seconds`, spent in collectives (waits for peers included)
  std::int64_t parameters = 0;  // trainable numbers in the model
  // With TrainHooks::init_from: parameters copied from it, and those left as initialized.
  int init_copied = 0;
  std::vector<std::string> init_fresh;
  // With TrainOptions::select_transfer: the transfer chosen on the validation split.
  TransferRecipe transfer;
};

// Data-parallel training across processes (and machines) with torch's c10d and the Gloo
// backend. Every rank runs the same command on the same windows folder (a shared or copied
// one); each step's global batch of TrainOptions::batch windows is split evenly across the
// ranks, each rank computes the gradient of its share, and the gradients are averaged with an
// all-reduce (weighted by the share, so that the step equals a single-process step on the whole
// batch up to float rounding). Noise is drawn for the whole batch and sliced, so the ranks'
// generators stay in step. Rank 0 alone writes the run folder (checkpoints, log, plot);
// validation is split across ranks and summed. docs/scaling.md.
struct DistOptions {
  bool enabled = false;
  int rank = 0;
  int world = 1;
  std::string master_addr = "127.0.0.1";  // rank 0's address (it hosts the TCP store)
  int master_port = 29500;
  // A peer that does not answer within this many seconds (dead, hung, unreachable) stops every
  // rank with a mocap::Error; a peer that exits closes its sockets and stops them at once.
  double timeout_s = 60;
  void Validate() const;  // throws mocap::UsageError
};
// Fills the unset fields from RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT (torchrun's names);
// an option given explicitly (>= 0 / non-empty) wins. Throws mocap::UsageError on bad values.
DistOptions DistFromEnvironment(int rank, int world, const std::string& addr, int port,
                                double timeout_s);

struct TrainHooks {
  ProgressFn progress;                      // called after every step and every validation
  const std::atomic<bool>* stop = nullptr;  // set it (e.g. on SIGINT) to stop at the next step
  DistOptions dist;                         // single process unless dist.enabled
  // Windows are memory-mapped unless this is set: then the splits are read into RAM.
  bool in_memory = false;
  // Train only: start from the weights of another run (its folder, whose model.pt is read, or
  // checkpoint.pt before its first epoch ends; or a checkpoint file) instead of a random
  // initialization: fine-tuning with other loss terms, a lower --lr or new heads. Parameters are
  // matched by name and shape; the rest (new heads) keep their fresh initialization and are listed
  // in TrainResult::init_fresh. The optimizer, step count and time budget start afresh. The model
  // kind, data layout, labels and normalization statistics must be the run's.
  std::string init_from;
};

// Trains a new model from a windows folder into RUN_DIR (created; must not hold a run).
TrainResult Train(const std::string& data_dir, const std::string& run_dir,
                  const ModelOptions& model, const TrainOptions& train,
                  const TrainHooks& hooks = {});

// What `--resume` may change; zero / negative / empty keeps the checkpoint's value.
struct ResumeOptions {
  int epochs = 0;
  // Limits are this invocation's: < 0 gives none (the first run's budget and step limit do not
  // carry over), so a resume without them runs to the epochs.
  double time_budget_min = -1;  // minutes of this invocation
  std::int64_t max_steps = -1;
  int threads = 0;       // a different thread count may change the losses slightly
  std::string data_dir;  // the windows folder, if it moved
};
// Continues RUN_DIR/checkpoint.pt. Throws mocap::Error for a corrupt or foreign checkpoint.
TrainResult Resume(const std::string& run_dir, const ResumeOptions& options = {},
                   const TrainHooks& hooks = {});

// Chooses a run's default transfer again, as a run does at the end of training
// (TrainOptions::select_transfer): on whole validation clips, judged as `mocap transfer` writes
// them, when the windows folder has their provenance, else on validation windows. For a run
// chosen before the whole-clip choice existed, or trained without a choice. The choice is
// stored in the run's model.pt and checkpoint.pt (each rewritten atomically, weights and
// optimizer state unchanged) and returned. Throws mocap::Error for a missing or foreign run,
// mocap::UsageError for a kind that does not transfer.
struct ChooseOptions {
  std::string data_dir;    // the windows folder; empty: the run's own
  double seconds = 180;    // judges and clip pairs together (at least 60 pairs are judged)
  int threads = 0;         // 0: the run's
  std::uint64_t seed = 0;  // 0: the run's (its training seed + 31, as at the end of training)
  std::string modes;  // both, decode or residual; empty: the run's (TrainOptions::select_modes)
  std::string tempo;  // on or off; empty: the run's (TrainOptions::select_tempo)
};
TransferRecipe ChooseTransfer(const std::string& run_dir, const ChooseOptions& options = {});

// Sets torch's intra-op threads (OpenMP) and, once per process, one inter-op thread.
void SetThreads(int threads);

}  // namespace style
