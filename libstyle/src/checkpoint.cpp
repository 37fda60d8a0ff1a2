// Checkpoint files: the archive layout of checkpoint.h.
#include <algorithm>
#include <filesystem>
#include <sstream>

#include "checkpoint.h"
#include "mocap/error.h"
#include "mocap/io.h"

namespace style {
namespace {

namespace fs = std::filesystem;

// The first line of a torch error (the rest is a C++ backtrace).
std::string FirstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

}  // namespace

std::unique_ptr<torch::optim::Adam> MakeOptimizer(nn::Net& model, double lr) {
  return std::make_unique<torch::optim::Adam>(model.parameters(), torch::optim::AdamOptions(lr));
}

void SaveCheckpoint(const std::string& path, const RunMeta& meta, nn::Net& model,
                    torch::optim::Adam* optimizer, const at::Generator* gen,
                    const Codebook& codebook) {
  torch::serialize::OutputArchive root;
  root.write("meta", c10::IValue(ToJson(meta)));
  torch::serialize::OutputArchive m;
  model.save(m);
  root.write("model", m);
  if (optimizer) {
    torch::serialize::OutputArchive o;
    optimizer->save(o);
    root.write("optimizer", o);
  }
  if (gen) root.write("rng", gen->get_state());
  torch::serialize::OutputArchive book;
  if (codebook.code_mean.defined()) book.write("code_mean", codebook.code_mean);
  if (codebook.code_chol.defined()) book.write("code_chol", codebook.code_chol);
  if (codebook.style_means.defined()) book.write("style_means", codebook.style_means);
  if (codebook.style_seen.defined()) book.write("style_seen", codebook.style_seen);
  if (codebook.cell_mean.defined()) book.write("cell_mean", codebook.cell_mean);
  if (codebook.cell_count.defined()) book.write("cell_count", codebook.cell_count);
  if (codebook.cell_frames.defined()) book.write("cell_frames", codebook.cell_frames);
  if (codebook.cell_clips.defined()) book.write("cell_clips", codebook.cell_clips);
  root.write("codebook", book);
  std::ostringstream os;
  root.save_to(os);
  mocap::WriteFileAtomic(path, os.str());
}

std::string CheckpointFile(const std::string& path) {
  if (!fs::is_directory(path)) return path;
  const auto best = fs::path(path) / "model.pt";
  return (fs::exists(best) ? best : fs::path(path) / "checkpoint.pt").string();
}

void FitGaussian(const torch::Tensor& z, Codebook* book) {
  book->code_mean = z.mean(0);
  const auto d = z - book->code_mean;
  const auto cov = torch::matmul(d.t(), d) / std::max<std::int64_t>(1, z.size(0) - 1) +
                   1e-5 * torch::eye(z.size(1));
  book->code_chol = torch::linalg_cholesky(cov);
}

Checkpoint LoadCheckpoint(const std::string& path, bool with_optimizer) {
  if (!fs::is_regular_file(path)) throw mocap::IoError(path + ": no such checkpoint");
  Checkpoint ck;
  torch::serialize::InputArchive root;
  try {
    std::istringstream is(mocap::ReadFileToString(path));
    root.load_from(is);
  } catch (const c10::Error& e) {
    throw mocap::Error(path + ": not a readable checkpoint (corrupt, truncated or not a torch " +
                       "archive): " + FirstLine(e.what()));
  }
  c10::IValue meta;
  bool has_meta = false;
  try {
    has_meta = root.try_read("meta", meta) && meta.isString();
  } catch (const c10::Error&) {
    has_meta = false;
  }
  if (!has_meta) throw mocap::Error(path + ": not a mocap-style checkpoint (no metadata)");
  ck.meta = RunMetaFromJson(meta.toStringRef(), path);
  try {
    ck.model = nn::MakeNet(ck.meta.model, ck.meta.shape);
    ck.model->features = ck.meta.normalizer;
    torch::serialize::InputArchive m;
    root.read("model", m);
    ck.model->load(m);
    if (with_optimizer) {
      ck.optimizer = MakeOptimizer(*ck.model, ck.meta.train.lr);
      torch::serialize::InputArchive o;
      root.read("optimizer", o);
      ck.optimizer->load(o);
      root.read("rng", ck.rng_state);
    }
    torch::serialize::InputArchive book;
    if (root.try_read("codebook", book)) {
      // A fresh tensor for each: try_read into a defined tensor sets it in place, keeping its
      // dtype (the int64 counts would come back as floats).
      auto read = [&](const char* key, torch::Tensor* into) {
        torch::Tensor t;
        if (book.try_read(key, t)) *into = t.clone();
      };
      read("code_mean", &ck.codebook.code_mean);
      read("code_chol", &ck.codebook.code_chol);
      read("style_means", &ck.codebook.style_means);
      read("style_seen", &ck.codebook.style_seen);
      read("cell_mean", &ck.codebook.cell_mean);
      read("cell_count", &ck.codebook.cell_count);
      read("cell_frames", &ck.codebook.cell_frames);
      read("cell_clips", &ck.codebook.cell_clips);
    }
  } catch (const c10::Error& e) {
    throw mocap::Error(path + ": checkpoint tensors do not match its metadata (damaged file?): " +
                       FirstLine(e.what()));
  }
  return ck;
}

}  // namespace style
