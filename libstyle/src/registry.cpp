// The model kinds: one entry per kind, with its capabilities (style/kinds.h) and its network
// (net.h). Adding a kind is its net_*.cpp file, a ModelKind value and one entry here.
#include <algorithm>

#include "mocap/error.h"
#include "net.h"
#include "nn.h"

namespace style {
namespace nn {
NetPtr MakeAdainNet(const ModelOptions& options, const DataShape& shape);  // net_adain.cpp
}  // namespace nn

namespace {

bool Never(const ModelOptions&) { return false; }
bool Always(const ModelOptions&) { return true; }
bool ClassifierStyle(const ModelOptions& o) { return o.target == "style"; }
bool ClassifierContent(const ModelOptions& o) { return o.target == "content"; }
bool Model2Content(const ModelOptions& o) { return o.w_content_adv > 0 || o.w_content_cls > 0; }
bool AdainContent(const ModelOptions& o) {
  return o.w_content_cls > 0 || o.w_content_adv > 0 || o.w_content_judge > 0 || o.w_realism > 0 ||
         o.w_cell > 0;
}

// RESULTS.md steps 2 and 5 to 8 in one run: the cycle, a 16-dim content code, a stronger
// style adversary, the content head and the residual cycle (the late learning-rate drop and
// the transfer selection are the preset's training part, options.cpp).
void Model2Transfer(ModelOptions* m) {
  m->code = 16;
  m->w_style_adv = 0.1;
  m->w_cycle = 1;
  m->w_content_cls = 1;
  m->cycle_residual = true;
}

void AdainTransfer(ModelOptions* m) {
  m->hidden = 128;
  m->code = 32;
  m->style_code = 16;
  m->w_velocity = 50;
  m->w_style_adv = 0.3;
  m->w_style_cls = 1;
  m->w_cycle = 1;
  m->w_content_cls = 1;
  // The content code less its mean over time only (docs/RESULTS.md, "The content code's
  // normalization"): at the same budget and step count, whole clips take the style 0.91x as
  // often as true clips against 0.88x with instance norm, and keep the kinematic activity with
  // the style for 0.88 of the pairs against 0.83.
  m->content_norm = "mean";
  // The cell term and the ground term (docs/RESULTS.md, "Feet where the features put them"):
  // whole clips take the style 0.98x as often as true clips against 0.93x without them, the
  // same activity kept (0.80x); the ground term keeps a transfer's feet at its source's height,
  // which the cell term, moving each feature's spread, would otherwise push into the floor.
  m->w_cell = 1;
  m->w_ground = 1;
  // The scale and shift read the content code's summary too (docs/RESULTS.md, "A style that
  // sees what the motion does"): at the same 7,000 steps on two threads, two training seeds do
  // both on whole clips in 0.790 and 0.818 of the pairs against 0.772 by the positions70 judges,
  // and 0.655 and 0.658 against 0.613 by the euler70 judges, which the runs never saw.
  m->film_content = true;
}

nn::NetPtr MakeRecurrent(const ModelOptions& o, const DataShape& s) {
  return std::make_shared<nn::SequenceModelImpl>(o, s);
}

struct Entry {
  KindTraits traits;
  nn::NetPtr (*make)(const ModelOptions&, const DataShape&);
};

KindTraits Make(ModelKind kind, const char* name, const char* summary) {
  KindTraits t;
  t.kind = kind;
  t.name = name;
  t.summary = summary;
  t.needs_style = Never;
  t.needs_content = Never;
  return t;
}

const std::vector<Entry>& Entries() {
  static const std::vector<Entry> entries = [] {
    std::vector<Entry> e;
    auto svae = Make(ModelKind::kSvae, "svae", "the paper's variational sequence autoencoder");
    svae.generates = svae.fits_code_gaussian = svae.paper = true;
    e.push_back({svae, MakeRecurrent});
    auto saae = Make(ModelKind::kSaae, "saae", "the paper's adversarial sequence autoencoder");
    saae.generates = saae.paper = true;
    e.push_back({saae, MakeRecurrent});
    auto m1 = Make(ModelKind::kModel1, "model1", "the paper's Model1: decoder given a style label");
    m1.generates = m1.style_label = m1.paper = true;
    m1.needs_style = Always;
    e.push_back({m1, MakeRecurrent});
    auto m2 = Make(ModelKind::kModel2, "model2",
                   "the paper's Model2: a content code and a style code per window");
    m2.generates = m2.style_code = m2.paper = true;
    m2.needs_style = Always;
    m2.needs_content = Model2Content;
    m2.transfer_preset = Model2Transfer;
    e.push_back({m2, MakeRecurrent});
    auto adain = Make(ModelKind::kAdain, "adain",
                      "beyond the paper: a content code every 4 frames, style by AdaIN "
                      "(docs/models.md)");
    adain.style_code = true;
    adain.train_threads = 2;
    adain.needs_style = Always;
    adain.needs_content = AdainContent;
    adain.transfer_preset = AdainTransfer;
    e.push_back({adain, nn::MakeAdainNet});
    auto clf = Make(ModelKind::kClassifier, "classifier",
                    "a recurrent classifier of style or content (--target)");
    clf.classifier = true;
    clf.needs_style = ClassifierStyle;
    clf.needs_content = ClassifierContent;
    e.push_back({clf, MakeRecurrent});
    return e;
  }();
  return entries;
}

const Entry& Find(ModelKind kind) {
  for (const auto& e : Entries())
    if (e.traits.kind == kind) return e;
  throw mocap::UsageError("model kind " + std::to_string(static_cast<int>(kind)) +
                          " is not registered");
}

}  // namespace

const std::vector<KindTraits>& AllKinds() {
  static const std::vector<KindTraits> all = [] {
    std::vector<KindTraits> t;
    for (const auto& e : Entries()) t.push_back(e.traits);
    return t;
  }();
  return all;
}

const KindTraits& Traits(ModelKind kind) { return Find(kind).traits; }

std::string KindList() {
  std::string s;
  const auto& all = AllKinds();
  for (std::size_t i = 0; i < all.size(); ++i)
    s += (i == 0 ? "" : i + 1 == all.size() ? " or " : ", ") + all[i].name;
  return s;
}

std::string ToString(ModelKind k) {
  for (const auto& t : AllKinds())
    if (t.kind == k) return t.name;
  return "?";
}

ModelKind ParseModelKind(const std::string& s) {
  for (const auto& t : AllKinds())
    if (t.name == s) return t.kind;
  throw mocap::UsageError("unknown model '" + s + "' (expected " + KindList() + ")");
}

namespace nn {
NetPtr MakeNet(const ModelOptions& options, const DataShape& shape) {
  return Find(options.kind).make(options, shape);
}
}  // namespace nn

}  // namespace style
