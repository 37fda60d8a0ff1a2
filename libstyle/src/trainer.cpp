// The training loop: batches, Adam, validation, early stopping, checkpoints, CSV log, plot.
#include "style/trainer.h"

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/Parallel.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <numeric>
#include <random>
#include <sstream>

#include "checkpoint.h"
#include "clip_eval.h"
#include "dist.h"
#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/windows.h"
#include "plot.h"
#include "select.h"
#include "style/data.h"

namespace style {

void SetThreads(int threads) {
  torch::set_num_threads(std::max(1, threads));
  // One inter-op thread: the models run no parallel graph branches, and a second pool would
  // only compete for the cores. Torch allows setting it once, before first use.
  static std::once_flag once;
  std::call_once(once, [] {
    try {
      at::set_num_interop_threads(1);
    } catch (const c10::Error&) {
    }
  });
}

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// A split for training: the windows (memory-mapped or in RAM) and the labels as tensors.
struct Data {
  WindowSource src;
  torch::Tensor style, content;  // N int64
  std::int64_t n() const { return src.count(); }
};

Data OpenData(const WindowsData& d, const std::string& split, bool in_memory) {
  Data t;
  t.src = WindowSource::Open(d, split, in_memory);
  const auto& st = t.src.style();
  const auto& ct = t.src.content();
  t.style = torch::tensor(std::vector<std::int64_t>(st.begin(), st.end()), torch::kLong);
  t.content = torch::tensor(std::vector<std::int64_t>(ct.begin(), ct.end()), torch::kLong);
  return t;
}

// Normalized windows idx[0..n) as an n x T x D tensor.
torch::Tensor Rows(const Data& d, const Normalizer& norm, const std::int64_t* idx, std::int64_t n) {
  auto x = torch::empty({n, d.src.window(), d.src.dims()});
  d.src.Gather(idx, n, norm, x.data_ptr<float>());
  return x;
}

torch::Tensor Range(const Data& d, const Normalizer& norm, std::int64_t begin, std::int64_t end) {
  auto x = torch::empty({end - begin, d.src.window(), d.src.dims()});
  d.src.GatherRange(begin, end, norm, x.data_ptr<float>());
  return x;
}

// This rank's part of a global batch of `rows` rows: [lo, lo + count), as even as possible in
// rank order. An empty part still runs one row, [lo, hi) = [lo, lo + 1), at weight 0, so that
// its generator draws what the others draw. shard slices the batch's noise (none alone).
struct Share {
  std::int64_t lo = 0, hi = 0, count = 0;
  nn::Shard shard;
};
Share ShareOf(std::int64_t rows, const Group& group) {
  Share s;
  s.lo = rows * group.rank() / group.world();
  s.count = rows * (group.rank() + 1) / group.world() - s.lo;
  s.hi = s.lo + std::max<std::int64_t>(1, s.count);
  if (group.active()) s.shard = {s.lo, rows};
  return s;
}

// The batch order of an epoch depends only on the seed and the epoch number, so that a
// resumed run sees the batches an unbroken one would.
std::vector<std::int64_t> EpochOrder(std::uint64_t seed, int epoch, std::int64_t n) {
  std::vector<std::int64_t> p(n);
  std::iota(p.begin(), p.end(), 0);
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(epoch) + 1);
  for (std::int64_t i = n - 1; i > 0; --i) {
    std::uniform_int_distribution<std::int64_t> d(0, i);
    std::swap(p[i], p[d(rng)]);
  }
  return p;
}

Codebook ComputeCodebook(nn::Net& model, const Data& train, const Normalizer& norm) {
  Codebook b;
  const auto& traits = model.traits();
  if (!traits.fits_code_gaussian && !traits.style_code) return b;
  torch::NoGradGuard guard;
  std::vector<torch::Tensor> codes, styles;
  for (std::int64_t i = 0; i < train.n(); i += 256) {
    train.src.PrefetchRange(i + 256, i + 512);
    const auto c =
        model.Encode(Range(train, norm, i, std::min(train.n(), i + 256)), false, nullptr);
    codes.push_back(c.code);
    if (c.style.defined()) styles.push_back(c.style);
  }
  if (traits.fits_code_gaussian) {
    FitGaussian(torch::cat(codes, 0), &b);
  } else {
    const auto s = torch::cat(styles, 0);
    const int k = model.shape.styles;
    b.style_means = torch::zeros({k, s.size(1)});
    b.style_seen = torch::zeros({k});
    for (int j = 0; j < k; ++j) {
      const auto idx = train.style.eq(j).nonzero().flatten();
      if (idx.numel() == 0) continue;
      b.style_means[j] = s.index_select(0, idx).mean(0);
      b.style_seen[j] = 1;
    }
  }
  return b;
}

// The training split's cells (style::CellTable) into the codebook of a style-code kind with
// activity labels, unless it holds them already: what the cells' posture moves a transfer by.
// The means are measured on normalized windows (the cell term's, where the model has them) and
// mapped back to physical units.
void AddCells(Codebook* book, const nn::Net& model, const WindowSource& train,
              const Normalizer& norm) {
  if (book->cell_mean.defined() || !model.traits().style_code || model.shape.contents < 1 ||
      model.shape.styles < 1 || train.count() == 0)
    return;
  // The cell term's moments (w_cell) are these, measured before the first step: taken, not
  // measured again.
  const auto m = model.cells.empty()
                     ? nn::MomentsOfCells(train, norm, model.shape.contents, model.shape.styles)
                     : model.cells;
  const auto d = m.mean.size(1);
  auto a = torch::zeros({d}), b = torch::ones({d});
  if (norm.dims() == d) {
    a = torch::tensor(norm.a);
    b = torch::tensor(norm.b);
  }
  book->cell_mean = m.mean * b.unsqueeze(0) + a.unsqueeze(0);
  book->cell_count = m.count.clone();
}

// The cells' clip lengths (style::CellTable::frames), unless the codebook holds them: the median
// frames of each (activity, style) cell's clips over the training split and the clips too short
// for a window (which no split holds; the validation and test clips are not looked at). Left
// out for a manifest that skipped short clips without their lengths: the medians would rest on
// the long clips alone.
void AddCellTimes(Codebook* book, const nn::Net& model, const std::string& data_dir) {
  if (book->cell_frames.defined() || !model.traits().style_code || model.shape.contents < 1 ||
      model.shape.styles < 1)
    return;
  const mocap::WindowsManifest w = mocap::ReadWindowsManifest(data_dir);
  if (!w.short_lengths_known || w.clip_contents.size() != w.clip_files.size()) return;
  const int nc = model.shape.contents, ns = model.shape.styles;
  std::vector<std::vector<int>> lengths(static_cast<std::size_t>(nc) * ns);
  auto add = [&](int content, int style, int frames) {
    if (content >= 0 && content < nc && style >= 0 && style < ns && frames > 0)
      lengths[static_cast<std::size_t>(content) * ns + style].push_back(frames);
  };
  for (std::size_t i = 0; i < w.clip_files.size(); ++i)
    if (w.clip_splits[i] == mocap::Split::Train)
      add(w.clip_contents[i], w.clip_styles[i], w.clip_frames[i]);
  for (std::size_t i = 0; i < w.short_frames.size(); ++i)
    add(w.short_contents[i], w.short_styles[i], w.short_frames[i]);
  if (std::all_of(lengths.begin(), lengths.end(), [](const auto& v) { return v.empty(); }))
    return;  // a manifest without its clips' lengths
  auto frames = torch::zeros({nc * ns});
  auto clips = torch::zeros({nc * ns}, torch::kLong);
  for (std::size_t k = 0; k < lengths.size(); ++k) {
    auto& v = lengths[k];
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    const std::size_t h = v.size() / 2;
    frames[static_cast<std::int64_t>(k)] = v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
    clips[static_cast<std::int64_t>(k)] = static_cast<std::int64_t>(v.size());
  }
  book->cell_frames = frames;
  book->cell_clips = clips;
}

class CsvLog {
 public:
  CsvLog(const std::string& path, const std::vector<std::string>& names, bool resume,
         std::int64_t keep_step, int keep_epoch)
      : path_(path) {
    std::string header = "phase,epoch,step,total";
    for (const auto& n : names) header += "," + n;
    std::string kept = header + "\n";
    if (resume && fs::exists(path)) {
      // Drop what was logged after the checkpoint: those steps are trained again.
      std::istringstream in(mocap::ReadFileToString(path));
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) {
        std::istringstream f(line);
        std::string phase, epoch, step;
        std::getline(f, phase, ',');
        std::getline(f, epoch, ',');
        std::getline(f, step, ',');
        const bool keep =
            phase == "train" ? std::stoll(step) <= keep_step : std::stoi(epoch) < keep_epoch;
        if (keep) kept += line + "\n";
        Remember(line);
      }
    }
    mocap::WriteFileAtomic(path, kept);
    out_.open(path, std::ios::app);
    if (!out_) throw mocap::IoError(path + ": cannot append");
    if (resume) {
      // Rebuild the curves from the rows kept.
      curves_.clear();
      std::istringstream in(kept);
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) Remember(line);
    }
  }
  void Row(const std::string& phase, int epoch, std::int64_t step, double total,
           const std::vector<double>& values) {
    std::ostringstream s;
    s.precision(9);
    s << phase << ',' << epoch << ',' << step << ',' << total;
    for (double v : values) s << ',' << v;
    out_ << s.str() << '\n';
    out_.flush();
    Remember(s.str());
  }
  void Plot(const std::string& png) const {
    std::vector<Curve> c(3);
    c[0] = curves_.count("train_total") ? curves_.at("train_total") : Curve{};
    c[1] = curves_.count("train_rec") ? curves_.at("train_rec") : Curve{};
    c[2] = curves_.count("val_rec") ? curves_.at("val_rec") : Curve{};
    c[0].name = "train total", c[1].name = "train rec", c[2].name = "val rec";
    c[0].r = 40, c[0].g = 90, c[0].b = 200;
    c[1].r = 240, c[1].g = 140, c[1].b = 20;
    c[2].r = 200, c[2].g = 30, c[2].b = 30;
    WriteLossPng(png, c);
  }

 private:
  void Remember(const std::string& line) {
    std::istringstream f(line);
    std::string phase, epoch, step, total, first;
    std::getline(f, phase, ',');
    std::getline(f, epoch, ',');
    std::getline(f, step, ',');
    std::getline(f, total, ',');
    std::getline(f, first, ',');
    if (phase.empty() || step.empty()) return;
    const double x = std::stod(step);
    curves_[phase + "_total"].x.push_back(x);
    curves_[phase + "_total"].y.push_back(std::stod(total));
    if (!first.empty()) {
      curves_[phase + "_rec"].x.push_back(x);
      curves_[phase + "_rec"].y.push_back(std::stod(first));
    }
  }
  std::string path_;
  std::ofstream out_;
  std::map<std::string, Curve> curves_;
};

// Mean of every term over a split, in batches, without gradients. The noise of the prior
// discriminator comes from its own generator so validation never moves the training stream.
// Distributed: each rank takes its share of every batch and the weighted sums are added up.
std::vector<double> Evaluate(nn::Net& model, const Data& data, const Normalizer& norm, int batch,
                             std::uint64_t seed, Group& group, double* total) {
  torch::NoGradGuard guard;
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  std::vector<double> sums;
  double tsum = 0;
  for (std::int64_t i = 0; i < data.n(); i += batch) {
    const auto end = std::min(data.n(), i + batch);
    const Share sh = ShareOf(end - i, group);
    const double w = static_cast<double>(sh.count) / data.n();
    data.src.PrefetchRange(end + sh.lo, end + sh.hi);  // about this rank's share of the next batch
    auto l = model.ComputeLosses(
        Range(data, norm, i + sh.lo, i + sh.hi), data.style.slice(0, i + sh.lo, i + sh.hi),
        data.content.slice(0, i + sh.lo, i + sh.hi), &gen, false, sh.shard);
    sums.resize(l.terms.size(), 0.0);
    for (std::size_t k = 0; k < l.terms.size(); ++k)
      sums[k] += w * l.terms[k].second.item<double>();
    tsum += w * l.total.item<double>();
  }
  if (group.active()) {
    sums.push_back(tsum);
    group.AllReduceSum(sums);
    tsum = sums.back();
    sums.pop_back();
  }
  *total = tsum;
  return sums;
}

// FNV-1a over every parameter's float bytes, in registration order.
std::uint64_t WeightsFnv(nn::Net& model) {
  std::uint64_t h = 1469598103934665603ull;
  for (const auto& p : model.parameters()) {
    const auto c = p.detach().contiguous();
    const auto* b = static_cast<const unsigned char*>(c.data_ptr());
    const auto bytes = static_cast<std::size_t>(c.numel()) * c.element_size();
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  return h;
}

// Every rank's weights must be rank 0's, bit for bit (they run the same steps on all-reduced
// gradients); anything else is a bug or a broken peer, and is reported rather than saved.
void CheckInSync(Group& group, std::uint64_t fnv) {
  const auto c = group.CompareWithRoot(static_cast<std::int64_t>(fnv));
  if (c.differing > 0)
    throw mocap::Error("distributed training: the ranks' weights differ at the end (" +
                       std::to_string(c.differing) + " rank(s) out of step with rank 0)");
}

// Setup on every rank, then agreement: if one rank failed to start, all stop with an error
// (the failing rank with its own message) instead of waiting for it at the first step.
template <typename F>
void AgreeOnSetup(Group& group, F&& setup) {
  std::exception_ptr error;
  try {
    setup();
  } catch (...) {
    error = std::current_exception();
  }
  if (group.active()) {
    std::vector<double> failed = {error ? 1.0 : 0.0};
    group.AllReduceSum(failed);
    if (!error && failed[0] > 0)
      throw mocap::Error("distributed training, rank " + std::to_string(group.rank()) +
                         ": another rank failed to start (see its messages)");
  }
  if (error) std::rethrow_exception(error);
}

// Seconds kept at the end of a time budget for choosing the transfer (select.h): 5% of the
// budget, between 20 s and 2 minutes; none without a budget or a choice to make.
double SelectSeconds(const TrainOptions& t) {
  if (!t.select_transfer || !(t.time_budget_min > 0)) return t.select_transfer ? 60 : 0;
  return std::clamp(t.time_budget_min * 60 * 0.05, 20.0, 120.0);
}

void SetLearningRate(torch::optim::Adam& opt, double lr) {
  for (auto& group : opt.param_groups()) {
    auto& o = static_cast<torch::optim::AdamOptions&>(group.options());
    if (o.lr() != lr) o.lr(lr);
  }
}

struct Session {
  RunMeta meta;
  nn::NetPtr model;
  std::unique_ptr<torch::optim::Adam> optimizer;
  at::Generator gen;
  Data train, val;
  Codebook codebook;
  int init_copied = 0;
  std::vector<std::string> init_fresh;
  std::string data_dir;        // the windows folder this invocation reads
  torch::Tensor train_phases;  // the training frames' phases (cell_course), else undefined
};

// The default transfer for the weights of checkpoint file `weights` (`net` holds the same
// weights): on whole validation clips (SelectTransferOnClips) when the windows folder has their
// provenance and enough of them, else on validation windows (SelectTransfer).
TransferRecipe ChooseFor(const std::string& weights, nn::Net& net, const RunMeta& m,
                         const std::string& data_dir, const WindowSource& train,
                         const WindowSource& val, double seconds, std::uint64_t seed, int threads) {
  std::vector<SplitClip> clips;
  try {
    clips = RebuildClips(data_dir, "val", val);
  } catch (const mocap::Error&) {
    clips.clear();  // no provenance (an older or hand-made windows folder): windows it is
  }
  if (clips.size() >= 4) {
    ClipChoiceOptions co;
    co.seconds = seconds;
    co.seed = seed;
    co.threads = threads;
    co.modes = m.train.select_modes;
    co.tempo = m.train.select_tempo;
    const Model model = Model::Load(weights);
    auto r = SelectTransferOnClips(model, clips, train, m.normalizer, co);
    if (r.chosen) return r;
  }
  return SelectTransfer(net, train, val, m.normalizer, seed, seconds);
}

// The cell term's table (w_cell) from the training split, with the cells' course where the run
// asks for it (cell_course with cell_parts > 1): the frames' phases come from the windows'
// provenance and the clips' lengths in the manifest, kept in the session for every step. A
// windows folder without them (hand-made, or older) trains without the course, and says so.
nn::CellMoments CellsOfTraining(Session& s) {
  const RunMeta& m = s.meta;
  const int course = m.model.cell_parts > 1 ? m.model.cell_course : 0;
  if (course > 0) {
    try {
      s.train_phases =
          nn::FramePhases(s.data_dir, "train", s.train.src.count(), s.train.src.window(), course);
    } catch (const mocap::Error& e) {
      std::fprintf(stderr, "mocap train: no course for the cell term (%s)\n", e.what());
      s.train_phases = torch::Tensor();
    }
  }
  return nn::MomentsOfCells(s.train.src, m.normalizer, m.shape.contents, m.shape.styles,
                            m.model.cell_parts, s.train_phases, course);
}

TrainResult Loop(Session& s, const std::string& run_dir, bool resumed, const TrainHooks& hooks,
                 Group& group) {
  RunMeta& m = s.meta;
  const auto& to = m.train;
  SetThreads(to.threads);
  const auto start = Clock::now();
  const bool writer = group.rank() == 0;  // rank 0 alone writes the run folder
  const std::string ckpt = (fs::path(run_dir) / "checkpoint.pt").string();
  const std::string best = (fs::path(run_dir) / "model.pt").string();
  if (m.model.w_cell > 0 && s.model->cells.empty()) s.model->cells = CellsOfTraining(s);
  // The cells' clip lengths do not change with the weights: read from the manifest once (the
  // codebook keeps them from epoch to epoch; a resumed run has them already).
  if (writer) AddCellTimes(&s.codebook, *s.model, s.data_dir);
  const auto names = nn::LossNames(*s.model);
  std::unique_ptr<CsvLog> log;
  if (writer)
    log = std::make_unique<CsvLog>((fs::path(run_dir) / "log.csv").string(), names, resumed,
                                   m.global_step, m.epoch);
  const std::string png = (fs::path(run_dir) / "loss.png").string();
  const auto parameters = s.model->parameters();
  const std::int64_t n = s.train.n();
  const std::int64_t spe = (n + to.batch - 1) / to.batch;
  const std::int64_t planned = static_cast<std::int64_t>(to.epochs) * spe;
  // The step the run ends at by count (the time budget may end it sooner).
  const std::int64_t last_step =
      to.max_steps > 0 ? std::min<std::int64_t>(planned, to.max_steps) : planned;
  std::int64_t run_steps = 0;
  double step_seconds = 0;  // time inside training steps
  TrainResult r;
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  // To whichever end comes first: the planned epochs, --max-steps or the time budget.
  auto eta = [&](double steps_per_second) {
    double t = static_cast<double>(std::max<std::int64_t>(0, last_step - m.global_step)) /
               std::max(1e-9, steps_per_second);
    if (to.time_budget_min > 0) t = std::min(t, std::max(0.0, to.time_budget_min * 60 - elapsed()));
    return t;
  };
  auto save = [&](const std::string& path, bool full) {
    if (!writer) return;
    SaveCheckpoint(path, m, *s.model, full ? s.optimizer.get() : nullptr, full ? &s.gen : nullptr,
                   s.codebook);
  };
  auto plot = [&] {
    if (log) log->Plot(png);
  };
  auto codebook = [&] {
    if (!writer) return;
    const Codebook before = s.codebook;
    s.codebook = ComputeCodebook(*s.model, s.train, m.normalizer);
    s.codebook.cell_mean = before.cell_mean;  // the cells do not change with the weights
    s.codebook.cell_count = before.cell_count;
    s.codebook.cell_frames = before.cell_frames;
    s.codebook.cell_clips = before.cell_clips;
    AddCells(&s.codebook, *s.model, s.train.src, m.normalizer);
  };
  const double t0_elapsed = m.elapsed_s;
  auto finish = [&](const std::string& reason) {
    m.stop_reason = reason;
    m.elapsed_s = t0_elapsed + elapsed();
    r.weights_fnv = WeightsFnv(*s.model);
    CheckInSync(group, r.weights_fnv);
    if (to.select_transfer && writer) {
      // The run's default transfer, chosen for the weights `mocap transfer RUN` uses: model.pt
      // (the best validation epoch) when there is one, else the latest (saved first, so that
      // the choice can load it as `mocap transfer` does).
      const double secs = SelectSeconds(to);
      if (fs::exists(best)) {
        Checkpoint b = LoadCheckpoint(best, false);
        m.transfer = ChooseFor(best, *b.model, m, s.data_dir, s.train.src, s.val.src, secs,
                               to.seed + 31, to.threads);
        b.meta.transfer = m.transfer;
        SaveCheckpoint(best, b.meta, *b.model, nullptr, nullptr, b.codebook);
      } else {
        save(ckpt, true);
        m.transfer = ChooseFor(ckpt, *s.model, m, s.data_dir, s.train.src, s.val.src, secs,
                               to.seed + 31, to.threads);
        s.model->train();
      }
      r.transfer = m.transfer;
    }
    save(ckpt, true);
    plot();
    r.world = group.world();
    r.comm_seconds = group.seconds();
    r.step_seconds = step_seconds;
    for (const auto& p : parameters) r.parameters += p.numel();
    r.init_copied = s.init_copied;
    r.init_fresh = s.init_fresh;
    r.epochs_done = m.epoch;
    r.steps = m.global_step;
    r.best_val = m.best_val;
    r.best_epoch = m.best_epoch;
    r.stop_reason = reason;
    r.seconds = elapsed();
    return r;
  };
  s.model->train();
  while (m.epoch < to.epochs) {
    const auto order =
        to.balance == "cells"
            ? BalancedOrder(to.seed, m.epoch, s.train.src.content(), s.train.src.style())
            : EpochOrder(to.seed, m.epoch, n);
    const auto index = torch::tensor(order);
    for (; m.step_in_epoch < spe; ++m.step_in_epoch) {
      const auto step_start = Clock::now();
      const std::int64_t b0 = m.step_in_epoch * to.batch;
      const std::int64_t rows = std::min(n, b0 + to.batch) - b0;  // the global batch
      const Share sh = ShareOf(rows, group);
      // This rank's share weighs count / rows in the global batch's mean.
      const double w = static_cast<double>(sh.count) / static_cast<double>(rows);
      const auto idx = index.slice(0, b0 + sh.lo, b0 + sh.hi);
      const auto x = Rows(s.train, m.normalizer, order.data() + b0 + sh.lo, sh.hi - sh.lo);
      {
        // Memory-mapped data: this rank's rows of the next batch start loading from disk
        // while this one trains.
        const std::int64_t c0 = b0 + to.batch;
        if (c0 < n) {
          const Share next = ShareOf(std::min(n, c0 + to.batch) - c0, group);
          s.train.src.Prefetch(order.data() + c0 + next.lo, next.count);
        }
      }
      SetLearningRate(*s.optimizer, to.lr * to.LateFactor(elapsed(), m.global_step, last_step));
      if (s.train_phases.defined()) s.model->batch_phases = s.train_phases.index_select(0, idx);
      auto l = s.model->ComputeLosses(x, s.train.style.index_select(0, idx),
                                      s.train.content.index_select(0, idx), &s.gen, true, sh.shard);
      s.model->batch_phases = torch::Tensor();  // validation and the choice read no phases
      s.optimizer->zero_grad();
      if (group.active()) {
        (l.total * w).backward();
        group.AllReduceGradients(parameters);
      } else {
        l.total.backward();
      }
      s.optimizer->step();
      ++m.global_step;
      ++run_steps;
      std::vector<double> values;
      for (const auto& t : l.terms) values.push_back(t.second.item<double>());
      double total = l.total.item<double>();
      bool over_budget =
          to.time_budget_min > 0 && elapsed() > to.time_budget_min * 60 - SelectSeconds(to);
      bool stopped = hooks.stop && hooks.stop->load();
      if (group.active()) {
        // The logged losses are the global batch's (weighted sums of the shares), and a stop
        // on any rank (budget, Ctrl-C) stops them all at the same step.
        std::vector<double> v;
        for (double x1 : values) v.push_back(w * x1);
        v.push_back(w * total);
        v.push_back(over_budget ? 1 : 0);
        v.push_back(stopped ? 1 : 0);
        group.AllReduceSum(v);
        std::copy_n(v.begin(), values.size(), values.begin());
        total = v[values.size()];
        over_budget = v[values.size() + 1] > 0;
        stopped = v[values.size() + 2] > 0;
      }
      step_seconds += std::chrono::duration<double>(Clock::now() - step_start).count();
      if (!std::isfinite(total))
        throw mocap::Error("training diverged (loss is " + std::to_string(total) + " at step " +
                           std::to_string(m.global_step) + "); try a lower --lr");
      if (log) log->Row("train", m.epoch, m.global_step, total, values);
      if (hooks.progress) {
        Progress p;
        p.epoch = m.epoch;
        p.epochs = to.epochs;
        p.step_in_epoch = m.step_in_epoch + 1;
        p.steps_per_epoch = spe;
        p.global_step = m.global_step;
        for (std::size_t k = 0; k < names.size(); ++k) p.losses.emplace_back(names[k], values[k]);
        p.steps_per_second = run_steps / std::max(1e-9, elapsed());
        p.eta_seconds = eta(p.steps_per_second);
        hooks.progress(p);
      }
      const bool last_of_epoch = m.step_in_epoch + 1 == spe;
      std::string reason;
      if (to.max_steps > 0 && m.global_step >= to.max_steps) reason = "max steps";
      if (over_budget) reason = "time budget";
      if (stopped) reason = "stopped";
      if (!reason.empty() && !last_of_epoch) {
        ++m.step_in_epoch;
        codebook();
        s.model->train();
        return finish(reason);
      }
      if (!reason.empty()) {
        // Let the epoch end normally (validation, checkpoint), then stop.
        m.stop_reason = reason;
      }
    }
    // End of epoch: validation, codebook, best model, checkpoint, plot.
    s.model->eval();
    double metric = 0;
    if (s.val.n() > 0) {
      double vtotal = 0;
      const auto v = Evaluate(*s.model, s.val, m.normalizer, to.batch,
                              to.seed + 7919 * (m.epoch + 1), group, &vtotal);
      if (log) log->Row("val", m.epoch, m.global_step, vtotal, v);
      metric = v[0];
      if (hooks.progress) {
        Progress p;
        p.validation = true;
        p.epoch = m.epoch;
        p.epochs = to.epochs;
        p.step_in_epoch = spe;
        p.steps_per_epoch = spe;
        p.global_step = m.global_step;
        for (std::size_t k = 0; k < names.size(); ++k) p.losses.emplace_back(names[k], v[k]);
        p.steps_per_second = run_steps / std::max(1e-9, elapsed());
        p.eta_seconds = eta(p.steps_per_second);
        hooks.progress(p);
      }
    } else {
      double ttotal = 0;
      metric = Evaluate(*s.model, s.train, m.normalizer, to.batch, to.seed + 7919 * (m.epoch + 1),
                        group, &ttotal)[0];
    }
    codebook();
    s.model->train();
    ++m.epoch;
    m.step_in_epoch = 0;
    if (metric < m.best_val) {
      m.best_val = metric;
      m.best_epoch = m.epoch;
      m.bad_epochs = 0;
      save(best, false);
    } else {
      ++m.bad_epochs;
    }
    std::string reason = m.stop_reason;
    m.stop_reason.clear();
    if (reason.empty() && to.patience > 0 && m.bad_epochs >= to.patience) reason = "early stop";
    if (!reason.empty()) return finish(reason);
    m.elapsed_s = t0_elapsed + elapsed();
    save(ckpt, true);
    plot();
  }
  return finish("epochs");
}

void CheckData(const WindowsData& d, const RunMeta& m, const std::string& dir) {
  if (d.dims != m.shape.dims || d.window != m.shape.window || d.layout != m.layout ||
      d.style_names != m.style_names || d.content_names != m.content_names)
    throw mocap::Error(dir + ": windows do not match the checkpoint (layout " +
                       std::string(mocap::LayoutName(d.layout)) + ", " + std::to_string(d.window) +
                       " x " + std::to_string(d.dims) + "; the run has " +
                       std::string(mocap::LayoutName(m.layout)) + ", " +
                       std::to_string(m.shape.window) + " x " + std::to_string(m.shape.dims) +
                       " and its own label lists)");
}

// train --init: copies the parameters of FROM (a run folder or a checkpoint file, as everywhere)
// that the new model has under the same name and shape.
void InitFrom(Session& s, const std::string& from, const WindowsData& d) {
  const fs::path p = CheckpointFile(from);
  const Checkpoint ck = LoadCheckpoint(p.string(), false);
  CheckData(d, ck.meta, p.string());
  if (ck.meta.model.kind != s.meta.model.kind)
    throw mocap::UsageError(p.string() + " holds a " + ToString(ck.meta.model.kind) +
                            "; --init needs a run of the same kind (" +
                            ToString(s.meta.model.kind) + ")");
  if (ck.meta.normalizer.a != d.normalizer.a || ck.meta.normalizer.b != d.normalizer.b)
    throw mocap::UsageError(p.string() + " was trained on other normalization statistics than " +
                            s.meta.data_dir + "; --init needs the same windows folder's");
  const auto source = ck.model->named_parameters();
  torch::NoGradGuard no_grad;
  for (auto& item : s.model->named_parameters()) {
    const auto* t = source.find(item.key());
    if (t != nullptr && t->sizes() == item.value().sizes()) {
      item.value().copy_(*t);
      ++s.init_copied;
    } else {
      s.init_fresh.push_back(item.key());
    }
  }
  if (s.init_copied == 0)
    throw mocap::UsageError(p.string() + ": no parameter matches the new model's (other sizes?)");
  s.meta.init_from = fs::absolute(p).string();
}

}  // namespace

TrainResult Train(const std::string& data_dir, const std::string& run_dir,
                  const ModelOptions& model, const TrainOptions& train, const TrainHooks& hooks) {
  model.Validate();
  train.Validate();
  Group group(hooks.dist);
  Session s;
  AgreeOnSetup(group, [&] {
    if (group.rank() == 0 && fs::exists(fs::path(run_dir) / "checkpoint.pt"))
      throw mocap::UsageError(run_dir + " already holds a run (use --resume, or another -o)");
    const WindowsData d = LoadWindowsManifest(data_dir);
    if (d.window < 2)
      throw mocap::UsageError(data_dir +
                              ": the models need windows of at least 2 frames (these "
                              "have " +
                              std::to_string(d.window) + ")");
    auto& m = s.meta;
    m.model = model;
    m.train = train;
    m.shape.dims = d.dims;
    m.shape.window = d.window;
    m.shape.styles = static_cast<int>(d.style_names.size());
    m.shape.contents = static_cast<int>(d.content_names.size());
    m.data_dir = fs::absolute(data_dir).string();
    s.data_dir = data_dir;
    m.layout = d.layout;
    m.layout_version = d.layout_version;
    m.fps = d.fps;
    m.stride = d.stride;
    m.content_names = d.content_names;
    m.style_names = d.style_names;
    m.normalizer = d.normalizer;
    s.train = OpenData(d, "train", hooks.in_memory);
    s.val = OpenData(d, "val", hooks.in_memory);
    if (s.train.n() == 0)
      throw mocap::Error(data_dir + ": no training windows (train/windows.npy)");
    const auto& traits = Traits(model.kind);
    const bool needs_style = traits.needs_style(model);
    const bool needs_content = traits.needs_content(model);
    auto require = [&](bool content) {
      const auto& labels = content ? s.train.src.content() : s.train.src.style();
      if (std::none_of(labels.begin(), labels.end(), [](int v) { return v >= 0; }) ||
          (content ? m.shape.contents : m.shape.styles) < 2)
        throw mocap::UsageError(ToString(model.kind) + " needs " + (content ? "content" : "style") +
                                " labels (at least two) in the training windows" +
                                (content && !traits.classifier ? " for its content terms" : ""));
    };
    if (needs_style) require(false);
    if (needs_content) require(true);
    for (const auto& term : PositionTerms())
      if (const std::string flag = term.flag;
          model.*term.weight > 0 && d.layout != mocap::Layout::Positions70)
        throw mocap::UsageError(flag +
                                " measures joints in metres: it needs positions70 windows (these "
                                "are " +
                                std::string(mocap::LayoutName(d.layout)) + "; pass " + flag +
                                " 0)");
    SetThreads(train.threads);
    {
      // The default generator initializes the weights; one model at a time per process.
      static std::mutex init;
      std::lock_guard<std::mutex> lock(init);
      torch::manual_seed(train.seed);
      s.model = nn::MakeNet(model, m.shape);
      s.model->features = m.normalizer;
    }
    if (!hooks.init_from.empty()) InitFrom(s, hooks.init_from, d);
    s.optimizer = MakeOptimizer(*s.model, train.lr);
    s.gen = at::make_generator<at::CPUGeneratorImpl>(train.seed + 1);
    if (group.rank() == 0) fs::create_directories(run_dir);
  });
  // Same seed gives the same weights everywhere; the broadcast makes sure of it.
  group.BroadcastTensors(s.model->parameters());
  return Loop(s, run_dir, false, hooks, group);
}

TrainResult Resume(const std::string& run_dir, const ResumeOptions& ro, const TrainHooks& hooks) {
  Group group(hooks.dist);
  Session s;
  AgreeOnSetup(group, [&] {
    const std::string ckpt = (fs::path(run_dir) / "checkpoint.pt").string();
    Checkpoint ck = LoadCheckpoint(ckpt, true);
    s.meta = ck.meta;
    auto& m = s.meta;
    if (ro.epochs > 0) m.train.epochs = ro.epochs;
    // Limits belong to the invocation that set them: a plain --resume runs on to the epochs
    // (a kept budget stopped `--resume RUN --epochs 200` at once, issue 16).
    m.train.time_budget_min = ro.time_budget_min >= 0 ? ro.time_budget_min : 0;
    m.train.max_steps = ro.max_steps >= 0 ? ro.max_steps : 0;
    if (ro.threads > 0) m.train.threads = ro.threads;
    m.train.Validate();
    const std::string dir = ro.data_dir.empty() ? m.data_dir : ro.data_dir;
    const WindowsData d = LoadWindowsManifest(dir);
    CheckData(d, m, dir);
    s.data_dir = dir;
    s.model = ck.model;
    s.optimizer = std::move(ck.optimizer);
    s.gen = at::make_generator<at::CPUGeneratorImpl>(m.train.seed + 1);
    s.gen.set_state(ck.rng_state);
    s.codebook = ck.codebook;
    // The checkpoint's statistics, not the folder's: the model was trained on them.
    s.train = OpenData(d, "train", hooks.in_memory);
    s.val = OpenData(d, "val", hooks.in_memory);
    if (s.train.n() == 0) throw mocap::Error(dir + ": no training windows (train/windows.npy)");
  });
  auto& m = s.meta;
  if (group.active()) {
    // Every rank must resume the same checkpoint (a shared folder or copies of rank 0's).
    const auto c = group.CompareWithRoot(m.global_step);
    if (c.differing > 0)
      throw mocap::Error(
          "distributed resume: the ranks' checkpoints are at different steps (rank " +
          std::to_string(group.rank()) + " at " + std::to_string(m.global_step) + ", rank 0 at " +
          std::to_string(c.root) + "); give every rank the same run folder");
  }
  m.stop_reason.clear();
  if (m.epoch >= m.train.epochs) {
    TrainResult r;
    r.epochs_done = m.epoch;
    r.steps = m.global_step;
    r.best_val = m.best_val;
    r.best_epoch = m.best_epoch;
    r.stop_reason = "epochs";
    r.weights_fnv = WeightsFnv(*s.model);
    r.world = group.world();
    return r;
  }
  return Loop(s, run_dir, true, hooks, group);
}

TransferRecipe ChooseTransfer(const std::string& run_dir, const ChooseOptions& o) {
  const std::string ckpt = (fs::path(run_dir) / "checkpoint.pt").string();
  const std::string best = (fs::path(run_dir) / "model.pt").string();
  if (!fs::exists(ckpt) && !fs::exists(best))
    throw mocap::Error(run_dir + ": not a run folder (no checkpoint.pt or model.pt)");
  const bool has_best = fs::exists(best);
  Checkpoint b = LoadCheckpoint(has_best ? best : ckpt, false);
  if (!Traits(b.meta.model.kind).transfers())
    throw mocap::UsageError(run_dir + " is a " + ToString(b.meta.model.kind) +
                            " run, which does not transfer");
  if (!o.modes.empty()) {
    b.meta.train.select_modes = o.modes;
    b.meta.train.Validate();
  }
  if (o.tempo == "on" || o.tempo == "off")
    b.meta.train.select_tempo = o.tempo == "on";
  else if (!o.tempo.empty())
    throw mocap::UsageError("tune: --tempo is on or off, not '" + o.tempo + "'");
  const auto& m = b.meta;
  const std::string dir = o.data_dir.empty() ? m.data_dir : o.data_dir;
  const WindowsData d = LoadWindowsManifest(dir);
  CheckData(d, m, dir);
  const int threads = o.threads > 0 ? o.threads : m.train.threads;
  SetThreads(threads);
  const auto train = WindowSource::Open(d, "train", false);
  const auto val = WindowSource::Open(d, "val", false);
  // A run trained before the cells were stored gets them now, before the choice loads it.
  const bool had_cells = b.codebook.cell_mean.defined() && b.codebook.cell_frames.defined();
  AddCells(&b.codebook, *b.model, train, m.normalizer);
  AddCellTimes(&b.codebook, *b.model, dir);
  auto with_cells = [&](Checkpoint& c) {
    if (!c.codebook.cell_mean.defined()) {
      c.codebook.cell_mean = b.codebook.cell_mean;
      c.codebook.cell_count = b.codebook.cell_count;
    }
    if (!c.codebook.cell_frames.defined()) {
      c.codebook.cell_frames = b.codebook.cell_frames;
      c.codebook.cell_clips = b.codebook.cell_clips;
    }
  };
  if (!had_cells && (b.codebook.cell_mean.defined() || b.codebook.cell_frames.defined())) {
    if (has_best) {
      SaveCheckpoint(best, b.meta, *b.model, nullptr, nullptr, b.codebook);
    } else {
      Checkpoint c = LoadCheckpoint(ckpt, true);
      with_cells(c);
      auto gen = at::make_generator<at::CPUGeneratorImpl>(c.meta.train.seed + 1);
      gen.set_state(c.rng_state);
      SaveCheckpoint(ckpt, c.meta, *c.model, c.optimizer.get(), &gen, c.codebook);
    }
  }
  const auto recipe = ChooseFor(has_best ? best : ckpt, *b.model, m, dir, train, val, o.seconds,
                                o.seed > 0 ? o.seed : m.train.seed + 31, threads);
  b.meta.transfer = recipe;
  if (has_best) SaveCheckpoint(best, b.meta, *b.model, nullptr, nullptr, b.codebook);
  if (fs::exists(ckpt)) {
    // The latest state keeps its weights, optimizer and generator; only the choice (and cells
    // a run lacked) change.
    Checkpoint c = LoadCheckpoint(ckpt, true);
    with_cells(c);
    c.meta.transfer = recipe;
    c.meta.train.select_modes = b.meta.train.select_modes;
    c.meta.train.select_tempo = b.meta.train.select_tempo;
    auto gen = at::make_generator<at::CPUGeneratorImpl>(c.meta.train.seed + 1);
    gen.set_state(c.rng_state);
    SaveCheckpoint(ckpt, c.meta, *c.model, c.optimizer.get(), &gen, c.codebook);
  }
  return recipe;
}

}  // namespace style
