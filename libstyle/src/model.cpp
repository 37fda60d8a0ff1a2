// Inference with a trained model: generation, reconstruction, transfer, classification. Every
// kind-specific step is a question to the network (net.h) or its traits (style/kinds.h).
#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <filesystem>

#include "checkpoint.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "style/model.h"

namespace style {

struct Model::Impl {
  Checkpoint ck;
  ModelInfo info;

  torch::Tensor ToTensor(const std::vector<float>& windows) const {
    const std::int64_t per = static_cast<std::int64_t>(info.window) * info.dims;
    if (windows.empty() || static_cast<std::int64_t>(windows.size()) % per != 0)
      throw mocap::UsageError("windows must be n x " + std::to_string(info.window) + " x " +
                              std::to_string(info.dims) + " values");
    std::vector<float> norm = windows;
    info.normalizer.Normalize(norm.data(), static_cast<std::int64_t>(norm.size()) / info.dims);
    const std::int64_t n = static_cast<std::int64_t>(windows.size()) / per;
    return torch::from_blob(norm.data(), {n, info.window, info.dims}).clone();
  }
  std::vector<float> FromTensor(const torch::Tensor& t) const {
    const auto c = t.contiguous();
    std::vector<float> out(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    const std::int64_t frames = static_cast<std::int64_t>(out.size()) / info.dims;
    info.normalizer.Denormalize(out.data(), frames);
    // positions70 defines the Hips' x and z in the root frame as 0; the statistics give those
    // constant channels a std of 1, so a network's output there is noise of about 0.1 m.
    if (info.layout == mocap::Layout::Positions70)
      for (std::int64_t f = 0; f < frames; ++f) {
        out[static_cast<std::size_t>(f) * info.dims + 0] = 0.0f;
        out[static_cast<std::size_t>(f) * info.dims + 2] = 0.0f;
      }
    return out;
  }
  const KindTraits& traits() const { return info.traits; }
  void Require(bool ok, const char* what) const {
    if (!ok)
      throw mocap::UsageError(std::string(what) + " needs a different model (this one is " +
                              ToString(info.options.kind) + ")");
  }
  torch::Tensor StyleMean(int style) const {
    const auto& b = ck.codebook;
    if (!b.style_means.defined())
      throw mocap::Error("this checkpoint has no style codes (trained for no full epoch?)");
    if (b.style_seen[style].item<float>() == 0.0f)
      throw mocap::UsageError("style '" + info.style_names[style] +
                              "' had no training windows; no style code to use");
    return b.style_means[style];
  }
  // Runs the encoder in batches of 256 windows.
  template <typename F>
  torch::Tensor Batched(const torch::Tensor& x, F f) const {
    std::vector<torch::Tensor> parts;
    for (std::int64_t i = 0; i < x.size(0); i += 256)
      parts.push_back(f(x.slice(0, i, std::min<std::int64_t>(x.size(0), i + 256))));
    return torch::cat(parts, 0);
  }
};

Model::Model(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;
Model::~Model() = default;

Model Model::Load(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->ck = LoadCheckpoint(CheckpointFile(path), false);
  impl->ck.model->eval();
  const auto& m = impl->ck.meta;
  auto& i = impl->info;
  i.options = m.model;
  i.layout = m.layout;
  i.layout_version = m.layout_version;
  i.fps = m.fps;
  i.window = m.shape.window;
  i.dims = m.shape.dims;
  i.content_names = m.content_names;
  i.style_names = m.style_names;
  i.normalizer = m.normalizer;
  i.epoch = m.epoch;
  i.steps = m.global_step;
  i.traits = Traits(m.model.kind);
  i.transfer = m.transfer;
  const auto& book = impl->ck.codebook;
  if (book.cell_mean.defined() && book.cell_count.defined()) {
    const std::int64_t cells = static_cast<std::int64_t>(m.shape.contents) * m.shape.styles;
    const auto mean = book.cell_mean.to(torch::kFloat).contiguous();
    const auto count = book.cell_count.to(torch::kLong).contiguous();
    if (mean.dim() != 2 || mean.size(0) != cells || mean.size(1) != m.shape.dims ||
        count.numel() != cells)
      throw mocap::Error(path + ": its cells do not match its labels and features (damaged?)");
    i.cells.contents = m.shape.contents;
    i.cells.styles = m.shape.styles;
    i.cells.dims = m.shape.dims;
    i.cells.mean.assign(mean.data_ptr<float>(), mean.data_ptr<float>() + mean.numel());
    i.cells.count.assign(count.data_ptr<std::int64_t>(),
                         count.data_ptr<std::int64_t>() + count.numel());
  }
  if (book.cell_frames.defined() && book.cell_clips.defined() && !i.cells.empty()) {
    const auto frames = book.cell_frames.to(torch::kFloat).contiguous();
    const auto clips = book.cell_clips.to(torch::kLong).contiguous();
    if (frames.numel() != static_cast<std::int64_t>(i.cells.count.size()) ||
        clips.numel() != frames.numel())
      throw mocap::Error(path + ": its cells' lengths do not match its labels (damaged?)");
    i.cells.frames.assign(frames.data_ptr<float>(), frames.data_ptr<float>() + frames.numel());
    i.cells.clips.assign(clips.data_ptr<std::int64_t>(),
                         clips.data_ptr<std::int64_t>() + clips.numel());
  }
  if (!i.cells.empty() && i.layout == mocap::Layout::Positions70 && i.dims >= 63 &&
      i.traits.style_code) {
    // The heads are there when they answer: one window of zeros.
    torch::NoGradGuard guard;
    const auto c = impl->ck.model->Encode(torch::zeros({1, i.window, i.dims}), false, nullptr);
    i.posture_ready =
        impl->ck.model->ContentLogits(c).defined() && impl->ck.model->StyleLogits(c).defined();
    i.tempo_ready = i.posture_ready && !i.cells.frames.empty();
  }
  return Model(std::move(impl));
}

const ModelInfo& Model::info() const { return impl_->info; }

int Model::StyleIndex(const std::string& name) const {
  const auto& names = impl_->info.style_names;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  if (!name.empty() && std::all_of(name.begin(), name.end(), ::isdigit)) {
    const int k = std::stoi(name);
    if (k < static_cast<int>(names.size())) return k;
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw mocap::UsageError("unknown style '" + name + "' (this model knows: " + list + ")");
}

std::vector<float> Model::Generate(int n, int style, std::uint64_t seed) const {
  impl_->Require(impl_->traits().generates, "generation");
  if (n < 1) throw mocap::UsageError("-n must be >= 1");
  const int styles = static_cast<int>(impl_->info.style_names.size());
  if (style >= styles) throw mocap::UsageError("style index out of range");
  torch::NoGradGuard guard;
  auto gen = at::make_generator<at::CPUGeneratorImpl>(seed);
  torch::Tensor code = impl_->ck.model->PriorCodes(n, gen);
  if (impl_->ck.codebook.code_mean.defined())  // SVAE, or any model after FitCodeGaussian
    code = impl_->ck.codebook.code_mean + torch::matmul(code, impl_->ck.codebook.code_chol.t());
  torch::Tensor cond;
  if (impl_->traits().transfers()) {
    if (styles == 0) throw mocap::Error("this model has no style labels");
    torch::Tensor labels;
    if (style >= 0) {
      labels = torch::full({n}, style, torch::kLong);
    } else if (impl_->traits().style_code) {
      // Random among the styles that have a code.
      const auto seen = impl_->ck.codebook.style_seen.nonzero().flatten();
      labels = seen.index_select(0, torch::randint(seen.size(0), {n}, gen));
    } else {
      labels = torch::randint(styles, {n}, gen);
    }
    if (impl_->traits().style_label) {
      cond = impl_->ck.model->LabelCondition(labels);
    } else {
      std::vector<torch::Tensor> rows;
      for (std::int64_t i = 0; i < n; ++i)
        rows.push_back(impl_->StyleMean(static_cast<int>(labels[i].item<std::int64_t>())));
      cond = torch::stack(rows);
    }
  }
  return impl_->FromTensor(impl_->ck.model->Decode(code, cond, impl_->info.window));
}

void Model::FitCodeGaussian(const std::vector<float>& windows) {
  impl_->Require(impl_->traits().generates, "a code distribution");
  torch::NoGradGuard guard;
  auto& model = impl_->ck.model;
  const auto z = impl_->Batched(impl_->ToTensor(windows), [&](const torch::Tensor& b) {
    return model->Encode(b, false, nullptr).code;
  });
  FitGaussian(z, &impl_->ck.codebook);
}

std::vector<float> Model::Reconstruct(const std::vector<float>& windows) const {
  impl_->Require(!impl_->traits().classifier, "reconstruction");
  torch::NoGradGuard guard;
  auto& model = impl_->ck.model;
  const auto x = impl_->ToTensor(windows);
  const auto r = impl_->Batched(x, [&](const torch::Tensor& b) {
    const auto c = model->Encode(b, false, nullptr);
    return model->Decode(c.code, model->OwnCondition(c, b.size(0)), b.size(1));
  });
  return impl_->FromTensor(r);
}

std::vector<float> Model::StyleCodes(const std::vector<float>& windows) const {
  impl_->Require(impl_->traits().style_code, "style codes");
  torch::NoGradGuard guard;
  auto& model = impl_->ck.model;
  const auto s = impl_->Batched(impl_->ToTensor(windows), [&](const torch::Tensor& b) {
    return model->Encode(b, false, nullptr).style;
  });
  return std::vector<float>(s.data_ptr<float>(), s.data_ptr<float>() + s.numel());
}

std::vector<float> Model::TransferToCode(const std::vector<float>& windows,
                                         const std::vector<float>& style_code) const {
  impl_->Require(impl_->traits().style_code, "transfer with a style code");
  const std::int64_t sc = impl_->info.options.style_code;
  const auto x = impl_->ToTensor(windows);
  const auto n = x.size(0);
  const auto given = static_cast<std::int64_t>(style_code.size());
  if (given != sc && given != n * sc)
    throw mocap::UsageError("style code must have " + std::to_string(sc) +
                            " values (or that many per window)");
  torch::NoGradGuard guard;
  auto& model = impl_->ck.model;
  const auto s = torch::tensor(style_code).reshape({given / sc, sc});
  std::int64_t done = 0;  // windows decoded so far (Batched goes in order)
  const auto r = impl_->Batched(x, [&](const torch::Tensor& b) {
    const auto c = model->Encode(b, false, nullptr);
    const auto rows = given == sc ? s.expand({b.size(0), sc}) : s.slice(0, done, done + b.size(0));
    done += b.size(0);
    return model->Decode(c.code, rows, b.size(1));
  });
  return impl_->FromTensor(r);
}

std::vector<float> Model::TransferToStyle(const std::vector<float>& windows, int style) const {
  impl_->Require(impl_->traits().transfers(), "transfer");
  if (style < 0 || style >= static_cast<int>(impl_->info.style_names.size()))
    throw mocap::UsageError("style index out of range");
  if (impl_->traits().style_code) {
    const auto m = impl_->StyleMean(style).contiguous();
    return TransferToCode(windows,
                          std::vector<float>(m.data_ptr<float>(), m.data_ptr<float>() + m.numel()));
  }
  torch::NoGradGuard guard;
  auto& model = impl_->ck.model;
  const auto r = impl_->Batched(impl_->ToTensor(windows), [&](const torch::Tensor& b) {
    const auto c = model->Encode(b, false, nullptr);
    return model->Decode(
        c.code, model->LabelCondition(torch::full({b.size(0)}, style, torch::kLong)), b.size(1));
  });
  return impl_->FromTensor(r);
}

std::vector<float> Model::TransferToStyles(const std::vector<float>& windows,
                                           const std::vector<int>& styles) const {
  const std::size_t per = static_cast<std::size_t>(impl_->info.window) * impl_->info.dims;
  if (styles.size() * per != windows.size())
    throw mocap::UsageError("a transfer to per-window styles needs one style label per window");
  const int count = static_cast<int>(impl_->info.style_names.size());
  for (int s : styles)
    if (s < 0 || s >= count)
      throw mocap::UsageError("a transfer to per-window styles needs every window's style");
  // Grouped by label: one TransferToStyle per style present.
  std::vector<float> out(windows.size());
  for (int s = 0; s < count; ++s) {
    std::vector<float> in;
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < styles.size(); ++i)
      if (styles[i] == s) {
        idx.push_back(i);
        in.insert(in.end(), windows.begin() + i * per, windows.begin() + (i + 1) * per);
      }
    if (idx.empty()) continue;
    const auto y = TransferToStyle(in, s);
    for (std::size_t k = 0; k < idx.size(); ++k)
      std::copy(y.begin() + k * per, y.begin() + (k + 1) * per, out.begin() + idx[k] * per);
  }
  return out;
}

std::vector<float> Model::OwnDecode(const std::vector<float>& windows,
                                    const std::vector<int>& styles) const {
  impl_->Require(impl_->traits().transfers(), "an own-style decode");
  if (!impl_->traits().style_label) return Reconstruct(windows);
  return TransferToStyles(windows, styles);
}

void Model::HeadProbabilities(const std::vector<float>& windows, std::vector<float>* activity,
                              std::vector<float>* style) const {
  torch::NoGradGuard guard;
  auto& model = impl_->ck.model;
  std::vector<torch::Tensor> a, s;
  const auto x = impl_->ToTensor(windows);
  for (std::int64_t i = 0; i < x.size(0); i += 256) {
    const auto c =
        model->Encode(x.slice(0, i, std::min<std::int64_t>(x.size(0), i + 256)), false, nullptr);
    if (activity) a.push_back(model->ContentLogits(c));
    if (style) s.push_back(model->StyleLogits(c));
  }
  auto fill = [](std::vector<torch::Tensor>& logits, std::vector<float>* out) {
    out->clear();
    if (logits.empty() || !logits.front().defined()) return;
    const auto p = torch::softmax(torch::cat(logits, 0), 1).contiguous();
    out->assign(p.data_ptr<float>(), p.data_ptr<float>() + p.numel());
  };
  if (activity) fill(a, activity);
  if (style) fill(s, style);
}

std::vector<int> Model::Classify(const std::vector<float>& windows,
                                 std::vector<float>* probs) const {
  impl_->Require(impl_->traits().classifier, "classification");
  torch::NoGradGuard guard;
  auto& model = impl_->ck.model;
  const auto logits = impl_->Batched(impl_->ToTensor(windows), [&](const torch::Tensor& b) {
    return model->Encode(b, false, nullptr).logits;
  });
  const auto arg = logits.argmax(1).to(torch::kInt);
  if (probs) {
    const auto p = torch::softmax(logits, 1).contiguous();
    probs->assign(p.data_ptr<float>(), p.data_ptr<float>() + p.numel());
  }
  return std::vector<int>(arg.data_ptr<int>(), arg.data_ptr<int>() + arg.numel());
}

}  // namespace style
