// mocap view A.glb [B.bvh ...] -o view.html : one self-contained HTML page that plays the clips
// side by side (mocap/viewer.h).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli_kit.h"
#include "command.h"
#include "mocap/error.h"
#include "mocap/io.h"
#include "mocap/viewer.h"

namespace mocap_cli {
namespace {

struct ViewCli {
  std::vector<std::string> inputs;
  std::vector<std::string> labels;
  std::string out;
  std::string title;
  std::string three;
  double units = 0;
};

int RunView(const ViewCli& o, const Common& common) {
  if (!o.labels.empty() && o.labels.size() != o.inputs.size())
    throw mocap::UsageError("view: give one --label per input");
  OutputFormat("view", o.out, {".html", ".htm"}, ".html");
  mocap::ViewerOptions vo;
  vo.three_dir = mocap::FindThreeJs(o.three);  // before reading clips: a missing three fails fast
  std::vector<mocap::ViewClip> clips;
  nlohmann::ordered_json report, list = nlohmann::ordered_json::array();
  std::string names;
  for (std::size_t i = 0; i < o.inputs.size(); ++i) {
    const std::string& in = o.inputs[i];
    const std::string label =
        o.labels.empty() ? std::filesystem::path(in).stem().string() : o.labels[i];
    clips.push_back(mocap::ReadViewClip(in, label, o.units));
    list.push_back({{"file", in}, {"label", label}, {"bytes", clips.back().bytes.size()}});
    names += (names.empty() ? "" : ", ") + label;
  }
  vo.title = o.title.empty() ? names : o.title;
  const std::string page = mocap::ViewerPage(clips, vo);
  mocap::WriteFileAtomic(o.out, page);
  if (o.out == "-") FlushStandardOutput();
  report["out"] = o.out;
  report["clips"] = list;
  report["bytes"] = page.size();
  report["three"] = vo.three_dir;
  report["three_version"] = mocap::ThreeJsVersion(vo.three_dir);
  Report(common, report,
         o.out == "-" ? ""
                      : "wrote " + o.out + ": " + std::to_string(clips.size()) + " clip" +
                            (clips.size() == 1 ? "" : "s") + ", " +
                            std::to_string(page.size() / 1024) + " KiB; open it in a browser",
         o.out);
  return kOk;
}

const Registrar reg(52, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<ViewCli>();
  auto* sub = app.add_subcommand(
      "view", "Write one HTML page that plays BVH or glTF clips side by side in a browser");
  sub->add_option("inputs", o->inputs, "clips: .bvh, .glb or .gltf files, left to right")
      ->required();
  AddOut(sub, &o->out, "the page (.html; '-' = standard output)")->required();
  sub->add_option("--label", o->labels, "a label per clip (default: the file names)");
  sub->add_option("--title", o->title, "the page's title (default: the labels)");
  sub->add_option("--units", o->units,
                  "BVH inputs: metres per file unit (default: guessed from the figure's size)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--three", o->three,
                  "three.js's package folder (default: $MOCAP_THREE_DIR, the installed "
                  "share/mocap/three, or tools/node_modules/three of the source tree)");
  AddReportFlags(sub, common, "print a JSON report (out, clips, bytes, three)", "print nothing");
  sub->footer(
      "Examples:\n"
      "  mocap view walk.bvh -o walk.html\n"
      "  mocap view content.bvh style.bvh result.bvh -o cmp.html --label content "
      "--label style --label result\n"
      "  mocap transfer RUN --content a.bvh --style b.bvh -o out.bvh --view out.html\n"
      "The page holds the clips and three.js (no network needed): play/pause (space), a\n"
      "timeline scrubber, speed, camera orbit (drag), mesh/bone/joint toggles, a label per "
      "clip.");
  return Command{sub, [o, &common] { return RunView(*o, common); }};
});

}  // namespace
}  // namespace mocap_cli
