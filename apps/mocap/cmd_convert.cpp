// mocap convert IN... OUT : BVH to BVH with a chosen rotation order, precision, scale and
// frames, or BVH to glTF 2.0 (.glb / .gltf + .bin), several inputs as one animation each.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "batch.h"
#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/character.h"
#include "mocap/error.h"
#include "mocap/gltf.h"
#include "mocap/retarget.h"
#include "mocap/scene.h"

namespace mocap_cli {
namespace {

struct ConvertOptions {
  std::vector<std::string> files;  // inputs, then the output last (unless -o names it)
  std::string out;                 // -o/--out
  bool step = false;               // glTF: STEP interpolation
  bool no_mesh = false;            // glTF: joints only
  double units = 0;                // glTF: metres per file unit (0 = guess from the skeleton)
  std::string order;               // empty: keep each joint's channels as read
  int precision = 0;               // 0: shortest exact
  double scale = 1.0;
  std::string frames;     // "A:B", 1-based inclusive; "A:" or ":B" open-ended
  std::string onto;       // --onto CHARACTER.glb
  std::string map;        // --map: the inputs' joint map (with --onto)
  std::string onto_map;   // --onto-map: the character's joint map
  std::string animation;  // --animation: the new animation's name (one input)
};

// --onto: the character, read once for every input.
struct Character {
  std::unique_ptr<mocap::GltfCharacter> glb;
  mocap::RetargetOptions retarget;  // the inputs' map (--map) onto mocap21
};

// The character's report as JSON and one line of text.
void ReportCharacter(const std::vector<mocap::CharacterReport>& reports,
                     const mocap::GltfCharacter& character, BatchResult* result) {
  auto& j = result->report;
  const auto& r0 = reports.front();
  j["character"] = {{"file", character.path()},
                    {"map", r0.preset},
                    {"joints", character.skeleton().num_joints()},
                    {"height", r0.height},
                    {"root_carrier", r0.root_carrier},
                    {"root_scale", r0.root_scale},
                    {"alignment", r0.alignment},
                    {"driven", r0.driven},
                    {"kept", r0.kept},
                    {"reparented", r0.reparented}};
  auto& anims = j["animations"];
  anims = nlohmann::ordered_json::array();
  for (const auto& r : reports)
    anims.push_back({{"name", r.animation},
                     {"index", r.animation_index},
                     {"frames", r.frames},
                     {"channels", r.channels},
                     {"contact_frames", r.contact_frames},
                     {"foot_off_ground_mean", r.foot_lift_mean},
                     {"foot_off_ground_worst", r.foot_lift_worst},
                     {"foot_off_ground_before_mean", r.foot_lift_before_mean},
                     {"foot_off_ground_before_worst", r.foot_lift_before_worst}});
  std::string names;
  for (const auto& r : reports) names += (names.empty() ? "\"" : ", \"") + r.animation + "\"";
  result->message =
      "wrote " + j["out"].get<std::string>() + ": " + character.path() + " with " +
      std::to_string(reports.size()) + " new animation" + (reports.size() == 1 ? " " : "s ") +
      names + " (map " + r0.preset + ", " + std::to_string(r0.driven.size()) + " joints driven, " +
      std::to_string(r0.kept.size()) + " at rest; the body moves through " + r0.root_carrier + ")";
}

// Reads one input and applies the frame range, scale and order options; the reader's warnings
// are added to `warnings`.
mocap::BvhDocument ReadAndEdit(const std::string& input, const ConvertOptions& o,
                               std::vector<std::string>* warnings) {
  mocap::Warnings read_warnings;
  mocap::BvhReadOptions ro;
  ro.warnings = &read_warnings;
  ro.require_frames = true;  // neither a BVH nor a glTF output of no frames is any use
  mocap::BvhDocument doc = mocap::ReadMotionFile(input, ro);
  for (const auto& w : read_warnings) warnings->push_back(w.ToString());
  if (!o.frames.empty()) {
    const FrameRange r = ParseFrameRange(o.frames, doc.num_frames);
    doc = mocap::BvhFrameRange(doc, r.first, r.first + r.count);
  }
  if (o.scale != 1.0) mocap::ScaleBvh(&doc, o.scale);
  if (!o.order.empty()) {
    // Through the model: every joint's rotations rewritten in one order, angles continuous.
    mocap::BvhChannelLayout layout;
    layout.rotation_order = mocap::EulerOrder::Parse(o.order);
    for (const auto& j : doc.joints)
      if (j.parent >= 0)
        for (auto c : j.channels) layout.all_translation |= !mocap::IsRotation(c);
    mocap::Skeleton sk;
    mocap::Motion m;
    mocap::ToSkeletonMotion(doc, &sk, &m);
    doc = mocap::FromSkeletonMotion(sk, m, layout);
  }
  return doc;
}

bool SameHierarchy(const mocap::Skeleton& a, const mocap::Skeleton& b) {
  return a.names == b.names && a.parents == b.parents;
}

// `inputs` to `output`: one input to BVH, one or more to glTF (an animation each).
BatchResult ConvertOne(const ConvertOptions& o, const std::vector<std::string>& inputs,
                       const std::string& output, const std::string& format,
                       const Character* character) {
  BatchResult result;
  auto& report = result.report;
  report["out"] = output;
  report["inputs"] = inputs;
  report["format"] = format.substr(1);
  if (format == ".bvh") {
    mocap::BvhWriteOptions wo;
    wo.precision = o.precision;
    const mocap::BvhDocument doc = ReadAndEdit(inputs[0], o, &result.warnings);
    mocap::WriteBvhFile(doc, output, wo);
    report["frames"] = doc.num_frames;
    report["joints"] = doc.joints.size();
    return result;
  }
  if (character) {
    // Each input onto mocap21, then onto the character as a new animation.
    std::vector<mocap::GltfClip> clips;
    for (const auto& in : inputs) {
      const mocap::BvhDocument doc = ReadAndEdit(in, o, &result.warnings);
      mocap::Skeleton sk;
      mocap::Motion m;
      mocap::ToSkeletonMotion(doc, &sk, &m);
      mocap::GltfClip clip;
      NamingFileOnError(in, &doc,
                        [&] { clip.motion = mocap::Retarget(sk, m, character->retarget); });
      clip.name = !o.animation.empty() ? o.animation
                  : in == "-"          ? "stdin"
                                       : std::filesystem::path(in).stem().string();
      clips.push_back(std::move(clip));
    }
    std::vector<mocap::CharacterReport> reports;
    character->glb->AnimateToFile(clips, output, &reports);
    ReportCharacter(reports, *character->glb, &result);
    report["frames"] = clips.front().motion.num_frames;
    return result;
  }
  // glTF: one skeleton, one animation per input (named after the file).
  mocap::Skeleton skeleton;
  std::vector<mocap::GltfClip> clips;
  for (const auto& in : inputs) {
    mocap::Skeleton sk;
    mocap::GltfClip clip;
    mocap::ToSkeletonMotion(ReadAndEdit(in, o, &result.warnings), &sk, &clip.motion);
    clip.name = in == "-" ? "stdin" : std::filesystem::path(in).stem().string();
    if (clips.empty()) {
      skeleton = sk;
    } else if (!SameHierarchy(sk, skeleton)) {
      throw mocap::Error(in + ": its hierarchy differs from " + inputs[0] +
                         "'s; one glTF file holds one skeleton");
    }
    clips.push_back(std::move(clip));
  }
  mocap::GltfOptions go;
  go.units_to_metres = o.units > 0 ? o.units : mocap::GuessUnitsToMetres(skeleton);
  if (o.step) go.interpolation = mocap::GltfInterpolation::kStep;
  go.mesh = !o.no_mesh;
  mocap::ExportGltfFile(output, skeleton, clips, go);
  report["animations"] = clips.size();
  report["frames"] = clips.front().motion.num_frames;
  report["joints"] = skeleton.num_joints();
  report["units_to_metres"] = go.units_to_metres;
  result.message = "wrote " + output + ": " + std::to_string(clips.size()) + " animation" +
                   (clips.size() == 1 ? "" : "s") + ", " + std::to_string(skeleton.num_joints()) +
                   " joints, units x" + NumberText(go.units_to_metres) + " to metres";
  return result;
}

int RunConvert(const ConvertOptions& o, const Common& common) {
  const auto [inputs, output] = SplitFilesAndOutput("convert", o.files, o.out);
  std::unique_ptr<Character> character;
  std::vector<std::string> formats = {".bvh", ".glb", ".gltf"};
  if (!o.onto.empty()) {
    if (o.step || o.no_mesh || o.units > 0)
      throw mocap::UsageError(
          "convert: --step, --no-mesh and --units shape a glTF made from the skeleton; --onto "
          "keeps the character's own");
    if (!o.order.empty() || o.precision != 0)
      throw mocap::UsageError(
          "convert: --order and --precision are BVH output options; --onto "
          "writes a .glb");
    if (!o.animation.empty() && inputs.size() > 1 && !IsBatchOutput(output))
      throw mocap::UsageError(
          "convert: --animation names one new animation; several inputs are named after their "
          "files");
    character = std::make_unique<Character>();
    if (!o.map.empty()) character->retarget.map = mocap::LoadJointMap(o.map);
    mocap::CharacterOptions co;
    if (!o.onto_map.empty()) co.map = mocap::LoadJointMap(o.onto_map);
    character->glb = std::make_unique<mocap::GltfCharacter>(mocap::GltfCharacter::Read(o.onto, co));
    formats = {".glb"};
  } else if (!o.map.empty() || !o.onto_map.empty() || !o.animation.empty()) {
    throw mocap::UsageError(
        "convert: --map, --onto-map and --animation go with --onto CHARACTER.glb");
  }
  if (IsBatchOutput(output))
    return RunBatch("convert", PlanBatch("convert", inputs, output, formats), common.threads,
                    common, [&](const BatchJob& j) {
                      return ConvertOne(o, {j.in}, j.out, OutputFormat("convert", j.out, formats),
                                        character.get());
                    });
  const std::string format = OutputFormat("convert", output, formats, character ? ".glb" : ".bvh");
  if (format == ".bvh" && inputs.size() != 1)
    throw mocap::UsageError(
        "convert: several inputs need a .glb or .gltf output (one animation each), or an "
        "output folder (out/) or {stem} pattern for a file each");
  ReportOne(common, ConvertOne(o, inputs, output, format, character.get()), output);
  return kOk;
}

const Registrar reg(12, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<ConvertOptions>();
  auto* sub = app.add_subcommand("convert",
                                 "Rewrite a BVH file (rotation order, precision, "
                                 "scale, frame range) or export BVH to glTF 2.0");
  sub->add_option("files", opts->files,
                  "input BVH file(s) ('-' = standard input), then the output, its format by "
                  "its extension in any case: .bvh ('-' = standard output), .glb or .gltf "
                  "(several inputs: one animation each); or a folder (out/, NAME.bvh each) or a "
                  "pattern with {stem} (out/{stem}.glb) for a file per input")
      ->required()
      ->expected(1, 1 << 20);
  AddOut(sub, &opts->out, "the output (instead of the last file)");
  AddThreads(sub, common);
  sub->add_option("--order", opts->order,
                  "rewrite every joint's rotation channels in this Euler order (XYZ, XZY, YXZ, "
                  "YZX, ZXY, ZYX); angles stay continuous between frames");
  sub->add_option("--precision", opts->precision,
                  "significant digits (default 0 = shortest text that reads back exactly)")
      ->check(CLI::Range(0, 17));
  sub->add_option("--scale", opts->scale,
                  "multiply offsets and translations (e.g. 0.01 for cm to m)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--frames", opts->frames, "keep frames A:B (1-based, inclusive; A: or :B)");
  sub->add_flag("--step", opts->step, "glTF: STEP interpolation (default LINEAR)");
  sub->add_flag("--no-mesh", opts->no_mesh, "glTF: joints only, no skinned body");
  sub->add_option(
         "--units", opts->units,
         "glTF: metres per file unit (default: guessed from the figure's size: m, CMU units "
         "(1/0.45 inch), inches, cm or mm)")
      ->check(CLI::PositiveNumber);
  sub->add_option(
      "--onto", opts->onto,
      "animate this skinned glTF character (.glb, or .gltf with its files): each input, "
      "retargeted, becomes a "
      "new animation on its joints; meshes, materials, skins and its own animations "
      "stay as they are, byte for byte. The output is a .glb");
  sub->add_option("--onto-map", opts->onto_map,
                  "with --onto: the character's joint map (JSON, as for retarget --map), for "
                  "names no preset or matching by meaning knows (samples/maps/ has some)");
  sub->add_option("--map", opts->map,
                  "with --onto: the inputs' joint map (default: detected from their names)");
  sub->add_option("--animation", opts->animation,
                  "with --onto: the new animation's name (default: the input's file stem)");
  AddReportFlags(sub, common, "print a JSON report (out, inputs, format, frames, joints, ...)",
                 "no warnings, no message");
  sub->footer(
      "Examples:\n  mocap convert in.bvh out.bvh --order ZXY --precision 6\n"
      "  mocap convert in.bvh - --frames 1:100 --scale 0.01 | mocap info -\n"
      "  mocap convert walk.bvh run.bvh character.glb   # one animation per input\n"
      "  mocap convert walk.bvh -o walk.glb --json\n"
      "  mocap convert data/*.bvh -o 'glb/{stem}.glb' --threads 2   # a file per input\n"
      "  mocap convert walk.bvh --onto hero.glb -o hero_walk.glb   # animate your character\n"
      "  mocap convert walk.bvh --onto CesiumMan.glb --onto-map samples/maps/cesium-man.json "
      "-o out.glb\n"
      "glTF output: metres, Y up, a skinned body per bone, one node per joint. With --onto: the\n"
      "character's own file, units and axes, with the motion on its joints (README, \"Your own\n"
      "character\"). A character that does not stand as a humanoid (a quadruped) is refused\n"
      "unless --onto-map maps it.");
  return Command{sub, [opts, &common] { return RunConvert(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
