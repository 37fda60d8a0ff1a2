// mocap transfer RUN_DIR --content A.bvh --style B.bvh|NAME -o OUT.bvh|.glb|.npy : put the
// style of one clip (Model2) or a named style (Model1, Model2) on another clip.
#include <glob.h>

#include <Eigen/Core>
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "batch.h"
#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/character.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/gltf.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "mocap/retarget.h"
#include "mocap/scene.h"
#include "mocap/viewer.h"
#include "style/model.h"
#include "style_clip.h"
#include "style_commands.h"

namespace mocap_cli {
namespace {

namespace fs = std::filesystem;

struct TransferCli {
  std::string run, style, out, content_style;
  std::string view;                   // --view PAGE.html: content, style and result side by side
  std::string rig = "content";        // --rig: content, canonical or a BVH file
  std::string onto, onto_map;         // --onto CHARACTER.glb and its joint map
  std::vector<std::string> contents;  // files, folders (their .bvh and .npy) or glob patterns
  int hop = 0;
  bool no_pin = false, residual = false, decode = false, no_stance_root = false;
  bool posture = false, tempo = false, no_tempo = false;
  double strength = 1.0;
  bool strength_given = false;
};

// --content values as files: a folder gives its .bvh and .npy files, a pattern with * ? or [
// the files it matches (quoted, so that the shell leaves it), each sorted by name.
std::vector<std::string> ContentFiles(const std::vector<std::string>& contents) {
  std::vector<std::string> files;
  for (const auto& c : contents) {
    std::vector<std::string> found;
    std::error_code ec;
    if (fs::is_directory(c, ec)) {
      for (const auto& e : fs::directory_iterator(c)) {
        std::string ext = e.path().extension().string();
        for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        if (e.is_regular_file() && (ext == ".bvh" || ext == ".npy")) found.push_back(e.path());
      }
      if (found.empty()) throw mocap::UsageError("--content " + c + ": no .bvh or .npy files");
    } else if (c.find_first_of("*?[") != std::string::npos && !fs::exists(c, ec)) {
      glob_t g{};
      if (::glob(c.c_str(), 0, nullptr, &g) == 0)
        for (std::size_t i = 0; i < g.gl_pathc; ++i) found.push_back(g.gl_pathv[i]);
      ::globfree(&g);
      if (found.empty()) throw mocap::UsageError("--content '" + c + "': no file matches");
    } else {
      found.push_back(c);
    }
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

int RunTransfer(const TransferCli& o, const Common& common) {
  const std::vector<std::string> contents = ContentFiles(o.contents);
  const std::vector<std::string> formats =
      o.onto.empty() ? std::vector<std::string>{".bvh", ".glb", ".gltf", ".npy"}
                     : std::vector<std::string>{".glb"};
  const OutputPlan plan = PlanOutputs("transfer", contents, o.out, formats, true);
  const auto model = style::Model::Load(o.run);
  const auto& info = model.info();
  if (!info.traits.transfers())
    throw mocap::UsageError("transfer needs a run of a kind that transfers (this one is " +
                            info.traits.name + ")");
  if (o.residual && o.decode) throw mocap::UsageError("--residual and --decode exclude each other");
  if (o.posture && !info.posture_ready)
    throw mocap::UsageError(
        "--posture needs a positions70 run with activity and style heads that holds its "
        "training split's cells (adain or model2 with a content head; `mocap tune RUN` adds the "
        "cells to a run trained before they were stored)");
  const int hop = o.hop > 0 ? o.hop : std::max(1, info.window / 2);
  Clip style_clip;
  int style = -1;
  const bool style_is_file = fs::is_regular_file(o.style);
  if (info.traits.style_code && style_is_file) {
    style_clip = ReadClip(o.style, info);
  } else {
    if (style_is_file)
      throw mocap::UsageError(info.traits.name + " takes a style name (--style NAME), not a clip");
    style = model.StyleIndex(o.style);
  }
  // The run's stored transfer (chosen on its validation split) unless a flag says otherwise.
  auto to = style::ClipTransferOptions::FromRun(info);
  const bool from_run = !o.residual && !o.decode && !o.strength_given && !o.tempo && !o.no_tempo;
  to.hop = hop;
  if (o.residual) to.residual = true;
  if (o.decode) to.residual = false;
  if (o.strength_given) to.strength = o.strength;
  to.posture = o.posture;
  if (o.tempo && o.no_tempo) throw mocap::UsageError("--tempo and --no-tempo exclude each other");
  if (o.tempo) to.tempo = true;
  if (o.no_tempo) to.tempo = false;
  if (o.tempo && !info.tempo_ready)
    throw mocap::UsageError(
        "--tempo needs a positions70 run with activity and style heads that holds its cells' "
        "clip lengths (`mocap tune RUN --data W` adds them to an older run, with W made by "
        "`mocap windows` from 2026-12-24 on)");
  to.stance_root = !o.no_stance_root;
  if ((to.residual || to.strength != 1.0) && info.traits.style_label) {
    if (o.content_style.empty())
      throw mocap::UsageError(
          "--residual or --strength with a Model1 run needs --content-style NAME");
    to.content_style = model.StyleIndex(o.content_style);
  }
  std::string three_dir;
  if (!o.view.empty()) {
    if (plan.batch || plan.jobs.size() != 1)
      throw mocap::UsageError(
          "transfer: --view shows one transfer; for several, run `mocap view` on the outputs");
    OutputFormat("transfer --view", o.view, {".html", ".htm"});
    if (!mocap::HasSkeleton(info.layout))
      throw mocap::UsageError("transfer: --view needs a run whose features decode to a skeleton");
    three_dir = mocap::FindThreeJs();  // before the transfer, so that a missing three fails fast
  }
  // The skeleton a BVH or glTF result is written on: the content clip's own (a .npy content has
  // none: canonical), mocap21 itself, or another BVH's, read once. Through mocap21 only: a
  // layout on mvn23 (euler70) is written on mvn23.
  const bool rig_layout = mocap::DecodesOntoAnyRig(info.layout);
  const bool rig_named = o.rig != "content" && o.rig != "canonical";
  if (rig_named && !rig_layout)
    throw mocap::UsageError("transfer: --rig FILE needs a run whose features decode onto mocap21");
  const bool on_canonical = o.rig == "canonical" || !rig_layout;
  mocap::BvhDocument rig_file;
  if (rig_named) rig_file = mocap::ReadMotionFile(o.rig);
  // --onto: the user's glTF character, read (and its map checked) once for every content clip.
  std::unique_ptr<mocap::GltfCharacter> character;
  if (!o.onto.empty()) {
    if (!rig_layout)
      throw mocap::UsageError("transfer: --onto needs a run whose features decode onto mocap21");
    if (o.rig != "content")
      throw mocap::UsageError("transfer: --onto writes on the character's skeleton; drop --rig");
    mocap::CharacterOptions co;
    if (!o.onto_map.empty()) co.map = mocap::LoadJointMap(o.onto_map);
    character = std::make_unique<mocap::GltfCharacter>(mocap::GltfCharacter::Read(o.onto, co));
  } else if (!o.onto_map.empty()) {
    throw mocap::UsageError("transfer: --onto-map goes with --onto CHARACTER.glb");
  }
  const auto one = [&](const BatchJob& job) {
    const std::string& output = job.out;
    const std::string format = OutputFormat("transfer", output, formats, ".bvh");
    const bool content_bvh = !EndsWith(job.in, ".npy");
    // The content clip's document: read once, retimed with it (the joints a rig keeps).
    mocap::BvhDocument content_doc;
    if (content_bvh) content_doc = mocap::ReadMotionFile(job.in);
    Clip content = content_bvh ? ClipFromDocument(content_doc, info) : ReadClip(job.in, info);
    const int source_frames = content.frames;
    double tempo = 1.0;
    if (to.tempo) {
      tempo = style::TempoFactor(model, content.values, content.frames, style_clip.values,
                                 style_clip.frames, style, hop);
      if (tempo != 1.0) {
        if (content_bvh) {
          // Through the document, so that its features, canonical motion and the joints a rig
          // keeps all agree.
          content_doc = mocap::RetimeDocument(content_doc, tempo);
          content = ClipFromDocument(content_doc, info);
        } else {
          content = RetimeFeatureClip(content, tempo, info);
        }
      }
    }
    const auto out = style::TransferClip(model, content.values, content.frames, style_clip.values,
                                         style_clip.frames, style, to);
    mocap::FeatureClip fc;
    mocap::FeatureOptions fo;
    mocap::FeatureMatrix content_frames;  // a residual result's pin reference (below)
    if (mocap::HasSkeleton(info.layout)) {
      fc.layout = info.layout;
      fc.fps = info.fps;
      fc.frames = Eigen::Map<const mocap::FeatureMatrix>(out.data(), content.frames, info.dims);
      // The root path of the content clip (euler70 keeps it beside the features).
      fc.root_extra = content.features.root_extra;
      fc.start = content.features.start;
      fo.layout = info.layout;
      fo.pin_feet = !o.no_pin;
      fo.pin_max_correction = mocap::kModelPinReach;
      // Positions do not fix how a bone turns about itself: the result's take the content's.
      if (info.layout == mocap::Layout::Positions70 &&
          content.canonical.num_frames == content.frames)
        fo.twist_reference = &content.canonical;
      // A residual result is the content clip plus a change: its pins take out the sliding the
      // change adds and keep the content's own (at strength 0 the clip comes back unmoved).
      if (info.layout == mocap::Layout::Positions70 && to.residual) {
        content_frames = Eigen::Map<const mocap::FeatureMatrix>(content.values.data(),
                                                                content.frames, info.dims);
        fo.pin_reference = &content_frames;
      }
    }
    mocap::Motion written;
    // The result's skeleton (the canonical one unless written on a rig) and its metres per unit.
    mocap::Skeleton written_skeleton;
    if (mocap::HasSkeleton(info.layout))
      written_skeleton = mocap::TargetSkeleton(mocap::LayoutTarget(info.layout));
    double written_units = 1.0;
    std::string rig_used = "canonical";
    if (format == ".npy") {
      mocap::WriteNpy(output, mocap::NpyType::Float32, {content.frames, info.dims}, out.data());
      if (!o.view.empty()) written = mocap::FeaturesToMotion(fc, fo);
    } else if (character) {
      // Decoded on mocap21, then onto the character as its new animation.
      written = mocap::FeaturesToMotion(fc, fo);
      const std::string style_label =
          style_is_file ? fs::path(o.style).stem().string() : info.style_names[style];
      character->AnimateToFile(
          {{fs::path(job.in).stem().string() + " in the style of " + style_label, written}},
          output);
      rig_used = "onto " + o.onto;
    } else if (on_canonical || (o.rig == "content" && !content_bvh)) {
      written = mocap::WriteFeatureClip(fc, fo, output);
    } else {
      const mocap::BvhDocument& rig = o.rig == "content" ? content_doc : rig_file;
      NamingFileOnError(o.rig == "content" ? job.in : o.rig, &rig, [&] {
        written =
            mocap::WriteFeatureClipOnRig(fc, fo, output, rig, &content_doc, &written_skeleton);
      });
      written_units = mocap::GuessUnitsToMetres(written_skeleton);
      rig_used = o.rig == "content" ? "content" : o.rig;
    }
    const std::string style_name = style >= 0 ? info.style_names[style] : o.style;
    if (!o.view.empty()) {
      // The content and style clips as read (BVH; a .npy one decoded onto the canonical
      // skeleton), and the result as written, left to right.
      const mocap::Skeleton canonical = mocap::TargetSkeleton(mocap::LayoutTarget(info.layout));
      auto shown = [&](const std::string& path, const Clip& clip, const std::string& label) {
        if (!EndsWith(path, ".npy")) return mocap::ReadViewClip(path, label);
        mocap::FeatureClip f = fc;
        f.frames =
            Eigen::Map<const mocap::FeatureMatrix>(clip.values.data(), clip.frames, info.dims);
        f.root_extra = clip.features.root_extra;
        f.start = clip.features.start;
        mocap::FeatureOptions own = fo;
        own.twist_reference = nullptr;  // the clip's own frames: no transfer, no content twist
        return mocap::ViewClipFromMotion(canonical, mocap::FeaturesToMotion(f, own), label, 1.0);
      };
      std::vector<mocap::ViewClip> clips;
      clips.push_back(shown(job.in, content, "content: " + fs::path(job.in).stem().string()));
      if (style_is_file)
        clips.push_back(shown(o.style, style_clip, "style: " + fs::path(o.style).stem().string()));
      clips.push_back(mocap::ViewClipFromMotion(
          written_skeleton, written,
          "result: " + (style_is_file ? "in the style of " + fs::path(o.style).stem().string()
                                      : style_name + " style"),
          written_units));
      mocap::ViewerOptions vo;
      vo.three_dir = three_dir;
      vo.title = "transfer: " + fs::path(job.in).stem().string() + " in the style of " +
                 (style_is_file ? fs::path(o.style).stem().string() : style_name);
      mocap::WriteFileAtomic(o.view, mocap::ViewerPage(clips, vo));
    }
    const char* mode = to.residual ? "residual" : "decode";
    nlohmann::ordered_json j;
    j["in"] = job.in;
    j["out"] = output;
    j["frames"] = content.frames;
    j["style"] = style_name;
    j["hop"] = hop;
    j["transfer"] = mode;
    j["rig"] = character ? "canonical" : rig_used;
    if (character) j["onto"] = o.onto;
    j["strength"] = to.strength;
    j["posture"] = to.posture;
    j["tempo"] = tempo;  // the result lasts this times the content clip (1 without --tempo)
    j["content_frames"] = source_frames;
    j["transfer_from"] =
        from_run ? (info.transfer.chosen ? "run (chosen on validation)" : "run (defaults)")
                 : "flags";
    if (!o.view.empty()) j["view"] = o.view;
    BatchResult result;
    result.report = std::move(j);
    result.message = "wrote " + output + ": " + std::to_string(content.frames) + " frames, in " +
                     job.in + ", style " + style_name + ", " + mode + " at strength " +
                     NumberText(to.strength) + (to.posture ? " with the cells' posture" : "") +
                     (to.tempo ? ", the style's tempo x" + NumberText(tempo) + " (from " +
                                     std::to_string(source_frames) + " frames)"
                               : "") +
                     (from_run ? " (the run's)" : "") + " (windows of " +
                     std::to_string(info.window) + " every " + std::to_string(hop) +
                     " frames, blended), on the " +
                     (character                 ? "character " + o.onto
                      : rig_used == "content"   ? std::string("content clip's own skeleton")
                      : rig_used == "canonical" ? std::string("canonical skeleton")
                                                : "skeleton of " + rig_used) +
                     (o.view.empty() ? "" : "; the page " + o.view);
    return result;
  };
  return RunPlan("transfer", plan, common, one);
}

const Registrar reg(kTransferCommand.order, [](CLI::App& app, Common& common) {
  auto o = std::make_shared<TransferCli>();
  auto* sub = app.add_subcommand(kTransferCommand.name, kTransferCommand.summary);
  sub->add_option("run", o->run,
                  "run folder or checkpoint of a kind that transfers (model1, model2, adain)")
      ->required();
  sub->add_option("--content", o->contents,
                  "clip whose content is kept (.bvh or T x D .npy); several clips, a folder or a "
                  "quoted pattern ('data/*walk*.bvh') with an output folder or {stem} pattern")
      ->required()
      ->expected(1, 1 << 20);
  sub->add_option(
         "--style", o->style,
         "Model2: clip whose style is used (.bvh/.npy) or a style name; Model1: a style name")
      ->required();
  AddOut(sub, &o->out, BatchOutHelp("output .bvh, .glb, .gltf or .npy (feature frames)"))
      ->required();
  sub->add_option("--hop", o->hop, "frames between window starts (default half a window)");
  sub->add_flag("--residual", o->residual,
                "residual transfer: content clip + decode(new style) - decode(own style), which "
                "keeps the detail the model does not reproduce (docs/models.md); default: the "
                "run's stored mode");
  sub->add_flag("--decode", o->decode, "the plain decode (the paper's transfer)");
  sub->add_flag("--tempo", o->tempo,
                "the style's tempo: the model's heads read the content clip's activity and both "
                "styles, and the content clip is played faster by the ratio of how long the "
                "training data's clips of that activity last in the two styles (never slower); "
                "the result is then shorter than the content clip (--json: tempo, frames). "
                "Default: the run's stored choice (adain's transfer preset: on)");
  sub->add_flag("--no-tempo", o->no_tempo,
                "keep the content clip's timing: the result has its frames, one for one");
  sub->add_flag("--posture", o->posture,
                "the cells' posture: the model's heads read the content clip's activity and both "
                "styles, and the result's mean posture over the clip moves as the training "
                "split's windows of that activity move between the two styles (its motion in "
                "time stays the model's; docs/RESULTS.md has what it does to the judges)");
  auto* strength = sub->add_option(
      "--strength", o->strength,
      "how much of the style change to apply (0 = none, 1 = the model's, >1 more); default: "
      "the run's stored strength");
  strength->check(CLI::NonNegativeNumber);
  sub->add_option("--content-style", o->content_style,
                  "Model1 with --residual or --strength: the content clip's own style name");
  sub->add_option("--view", o->view,
                  "also write an HTML page (.html) that plays the content, the style clip and the "
                  "result side by side (mocap view)");
  sub->add_option("--rig", o->rig,
                  "the skeleton a .bvh/.glb result is written on: content (default: the content "
                  "clip's own, its joint names, units and channels; joints mocap21 lacks keep "
                  "the content's rotations), canonical (mocap21, metres) or a BVH file "
                  "(mocap retarget --to)")
      ->capture_default_str();
  sub->add_option("--onto", o->onto,
                  "write the result as a new animation of this skinned glTF character (.glb or "
                  ".gltf in; .glb "
                  "output; its meshes, materials and animations are kept byte for byte)");
  sub->add_option("--onto-map", o->onto_map,
                  "with --onto: the character's joint map (JSON; samples/maps/ has some)");
  sub->add_flag("--no-pin", o->no_pin, "do not pin feet on contact frames");
  sub->add_flag("--no-stance-root", o->no_stance_root,
                "positions70: keep the decoder's root velocity instead of rebuilding it from the "
                "feet in contact");
  AddReportFlags(sub, common,
                 "print a JSON report (on standard error when the BVH goes to standard output)");
  sub->footer(
      "Examples:\n"
      "  mocap transfer runs/m2 --content walk.bvh --style angry_run.bvh -o out.bvh\n"
      "  mocap transfer runs/m1 --content walk.bvh --style happy -o out.glb\n"
      "  mocap transfer runs/m2 --content walk.bvh --style angry_run.bvh --residual -o out.bvh\n"
      "  mocap transfer runs/m2 --content data/ --style angry_run.bvh -o 'angry/{stem}.bvh'\n"
      "  mocap transfer runs/m2 --content walk.bvh --style angry_run.bvh -o out.bvh "
      "--view out.html\n"
      "  mocap transfer runs/m2 --content walk.bvh --style angry_run.bvh --rig canonical -o "
      "out.bvh\n"
      "  mocap transfer runs/m2 --content walk.bvh --style angry_run.bvh --onto hero.glb -o "
      "hero_angry.glb\n"
      "Clips longer than a window are cut into overlapping windows and blended back.\n"
      "The result goes onto the content clip's own skeleton (a .npy content: mocap21).\n"
      "By default the transfer uses the mode and strength stored in the run (chosen on its\n"
      "validation split by `mocap train`'s transfer preset); --json says which was used.");
  return Command{sub, [o, &common, strength] {
                   o->strength_given = strength->count() > 0;
                   return RunTransfer(*o, common);
                 }};
});

}  // namespace
}  // namespace mocap_cli
