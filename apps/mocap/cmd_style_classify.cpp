// mocap classify RUN_DIR FILE... : the verdict of a trained style or content classifier on
// whole clips (BVH, or T x D .npy feature frames), averaged over the clip's windows.
#include <algorithm>
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "command.h"
#include "mocap/error.h"
#include "style/model.h"
#include "style_clip.h"
#include "style_commands.h"

namespace mocap_cli {
namespace {

struct ClassifyCli {
  std::string run;
  std::vector<std::string> files;
  std::string expect;  // a label every file must get, for scripts
  int hop = 0;
};

int RunClassify(const ClassifyCli& o, const Common& common) {
  const auto model = style::Model::Load(o.run);
  const auto& info = model.info();
  if (!info.traits.classifier)
    throw mocap::UsageError(o.run + " is a " + style::ToString(info.options.kind) +
                            " run, not a classifier (train one with --model classifier)");
  const auto& names = info.options.target == "content" ? info.content_names : info.style_names;
  const int classes = static_cast<int>(names.size());
  if (!o.expect.empty() && std::find(names.begin(), names.end(), o.expect) == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw mocap::UsageError("--expect '" + o.expect + "' is not a label of " + o.run + " (" +
                            known + ")");
  }
  const int hop = o.hop > 0 ? o.hop : std::max(1, info.window / 2);
  nlohmann::ordered_json report = nlohmann::ordered_json::array();
  bool all_expected = true;
  for (const auto& file : o.files) {
    const Clip clip = ReadClip(file, info);
    int count = 0;
    const auto windows =
        style::CutWindows(clip.values, clip.frames, info.dims, info.window, hop, &count);
    std::vector<float> probs;
    model.Classify(windows, &probs);
    std::vector<double> mean(classes, 0.0);
    for (int w = 0; w < count; ++w)
      for (int c = 0; c < classes; ++c)
        mean[c] += probs[static_cast<std::size_t>(w) * classes + c] / count;
    const int best = static_cast<int>(std::max_element(mean.begin(), mean.end()) - mean.begin());
    if (!o.expect.empty() && names[best] != o.expect) {
      all_expected = false;
      // A failed expectation is an error: said on standard error, --quiet or not.
      std::ostringstream why;
      why << "classify: " << file << ": expected '" << o.expect << "', got '" << names[best]
          << "' (" << std::fixed << std::setprecision(2) << mean[best] << " against "
          << mean[std::find(names.begin(), names.end(), o.expect) - names.begin()] << ")\n";
      std::cerr << why.str();
    }
    nlohmann::ordered_json j;
    j["file"] = file;
    j["label"] = names[best];
    j["windows"] = count;
    nlohmann::ordered_json p;
    for (int c = 0; c < classes; ++c) p[names[c]] = mean[c];
    j["probabilities"] = p;
    report.push_back(j);
    if (!common.json && !common.quiet) {
      // Top three classes with their mean probability.
      std::vector<int> order(classes);
      for (int c = 0; c < classes; ++c) order[c] = c;
      std::sort(order.begin(), order.end(), [&](int a, int b) { return mean[a] > mean[b]; });
      std::ostringstream line;
      line << file << ": " << names[best] << "  (";
      for (int k = 0; k < std::min(3, classes); ++k)
        line << (k ? ", " : "") << names[order[k]] << " " << std::fixed << std::setprecision(2)
             << mean[order[k]];
      line << "; " << count << " window" << (count == 1 ? "" : "s") << ")";
      std::cout << line.str() << "\n";
    }
  }
  if (common.json) std::cout << report.dump(2) << "\n";
  return all_expected ? kOk : kBadInput;
}

const Registrar reg(kClassifyCommand.order, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<ClassifyCli>();
  auto* sub = app.add_subcommand(kClassifyCommand.name, kClassifyCommand.summary);
  sub->add_option("run", o->run, "classifier run folder or checkpoint")->required();
  sub->add_option("files", o->files, "clips (.bvh, or T x D .npy feature frames)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--expect", o->expect,
                  "exit 1 unless every clip gets this label (for scripts and tests)");
  sub->add_option("--hop", o->hop, "frames between window starts (default half a window)");
  sub->add_flag("--json", common.json, "print a JSON array, one object per clip");
  sub->add_flag("-q,--quiet", common.quiet, "print nothing (use with --expect)");
  sub->footer(
      "Examples:\n"
      "  mocap classify runs/style-clf out/walk_sad_to_proud.bvh\n"
      "  mocap classify runs/style-clf --expect proud --quiet out.bvh && echo proud\n"
      "Probabilities are averaged over the clip's windows (window and layout of the run).");
  return Command{sub, [o, &common] { return RunClassify(*o, common); }};
});

}  // namespace
}  // namespace mocap_cli
