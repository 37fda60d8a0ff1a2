// mocap info FILE... : what a BVH file holds (joints, channels, frames, fps, extent).
#include <malloc.h>
#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "command.h"
#include "mocap/activity.h"
#include "mocap/bvh.h"
#include "mocap/canonical.h"
#include "mocap/features.h"
#include "mocap/fk.h"
#include "mocap/ops.h"
#include "mocap/parallel.h"
#include "mocap/scene.h"

namespace mocap_cli {
namespace {

struct InfoOptions {
  std::vector<std::string> files;
  bool activity = false;
};

struct FileInfo {
  bool ok = false;
  std::string error;
  mocap::Warnings warnings;
  nlohmann::ordered_json json;
  std::string text;
};

// What the clip does, read from its kinematics on mocap21 (retargeted and resampled as the
// feature pipeline does).
std::string ActivityText(const mocap::ActivityReading& r, nlohmann::ordered_json* j) {
  (*j)["label"] = r.Label();
  (*j)["speed"] = r.speed;
  (*j)["flight"] = r.flight;
  (*j)["turn_deg"] = r.turn_deg;
  (*j)["hand_top"] = {r.hand_top[0], r.hand_top[1]};
  (*j)["swings"] = {r.swings[0], r.swings[1]};
  std::ostringstream s;
  s << std::fixed << std::setprecision(2) << "  activity   " << r.Label() << " (speed " << r.speed
    << " m/s, both feet off the ground " << std::setprecision(0) << 100 * r.flight << "%, turn "
    << std::showpos << std::setprecision(0) << r.turn_deg << std::noshowpos
    << " deg; hands above the shoulder, left " << std::setprecision(2) << r.hand_top[0]
    << " m, right " << r.hand_top[1] << " m; swings " << r.swings[0] << " / " << r.swings[1]
    << ")\n";
  return s.str();
}

FileInfo Inspect(const std::string& path, bool quiet, bool activity) {
  FileInfo out;
  try {
    mocap::BvhReadOptions ro;
    ro.warnings = &out.warnings;
    mocap::SceneImportReport scene;
    const mocap::BvhDocument doc = mocap::ReadMotionFile(path, ro, &scene);
    mocap::Skeleton sk;
    mocap::Motion m;
    mocap::ToSkeletonMotion(doc, &sk, &m);
    if (quiet) {
      out.ok = true;
      return out;
    }
    int joints = 0, end_sites = 0;
    std::vector<std::string> orders;
    for (const auto& j : doc.joints) {
      if (j.is_end_site) {
        ++end_sites;
        continue;
      }
      ++joints;
      std::string sig;
      for (auto c : j.channels) {
        const std::string_view n = mocap::ChannelName(c);
        sig += mocap::IsRotation(c) ? n[0] : static_cast<char>(n[0] - 'A' + 'a');
      }
      if (std::find(orders.begin(), orders.end(), sig) == orders.end()) orders.push_back(sig);
    }
    // Bounding box over every joint (End Sites too) and frame, in file units; the height as
    // every command measures it (mocap::FigureHeight).
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(0), hi = lo;
    double height = 0;
    if (m.num_frames > 0) {
      thread_local mocap::WorldPose pose;  // kept for the next file
      mocap::ForwardKinematics(sk, m, &pose);
      lo.setConstant(1e300);
      hi.setConstant(-1e300);
      for (const auto& p : pose.positions) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      height = mocap::FigureHeight(pose);
    }
    const double fps = m.fps();
    auto& js = out.json;
    js["file"] = path;
    js["joints"] = joints;
    js["end_sites"] = end_sites;
    js["channels"] = doc.num_channels;
    js["channel_layouts"] = orders;
    js["frames"] = m.num_frames;
    js["frame_time"] = m.frame_time;
    js["fps"] = fps;
    js["duration"] = m.duration();
    js["bbox_min"] = {lo.x(), lo.y(), lo.z()};
    js["bbox_max"] = {hi.x(), hi.y(), hi.z()};
    js["height"] = height;
    if (!scene.format.empty()) {
      js["format"] = scene.format;
      js["animation"] = scene.animation;
      js["animations"] = scene.animations;
    }
    std::ostringstream s;
    s << path << "\n";
    if (!scene.format.empty()) {
      // Which of the file's animations this is, and how to read another (FILE#NAME or #INDEX).
      s << "  animation  ";
      if (scene.animations.empty()) {
        s << "none (" << scene.format << "; its rest pose)\n";
      } else {
        const auto at =
            std::find(scene.animations.begin(), scene.animations.end(), scene.animation);
        s << '"' << scene.animation << "\" (index " << (at - scene.animations.begin()) << " of the "
          << scene.animations.size() << " in this " << scene.format << " file";
        if (scene.animations.size() > 1) s << "; another: FILE#NAME or FILE#INDEX";
        s << ")\n";
      }
    }
    s << "  joints     " << joints << " (+" << end_sites << " End Sites)\n"
      << "  channels   " << doc.num_channels << " per frame; layouts";
    for (const auto& o : orders) s << ' ' << o;
    s << "\n  frames     " << m.num_frames << " at " << std::setprecision(6) << fps << " fps ("
      << m.frame_time << " s), duration " << m.duration() << " s\n"
      << "  bbox       (" << lo.x() << ", " << lo.y() << ", " << lo.z() << ") .. (" << hi.x()
      << ", " << hi.y() << ", " << hi.z() << ")\n"
      << "  height     " << height << " (median over frames of the Y extent of all joints)\n";
    if (activity) {
      // A reading needs a body the retargeter can map: a file it cannot map is a failed file
      // (exit 1), with the retargeter's reason.
      try {
        const auto canon = mocap::ToCanonical(sk, m, mocap::PipelineOptions{});
        nlohmann::ordered_json a;
        s << ActivityText(mocap::ReadActivity(mocap::Mocap21Skeleton(), canon), &a);
        js["activity"] = a;
      } catch (const mocap::Error& e) {
        out.error = NamingFile(path, e.what()) + " (--activity)";
        return out;
      }
    }
    out.text = s.str();
    out.ok = true;  // only now: a step above that throws makes the file a failed one
  } catch (const mocap::Error& e) {
    out.error = e.what();
  } catch (const std::bad_alloc&) {
    out.error = path + ": out of memory";
  }
  return out;
}

int RunInfo(const InfoOptions& o, const Common& common) {
  // Many files in a row allocate and free the same large arrays: keep freed memory in the
  // heap instead of returning it to the system and faulting it in again (glibc).
  if (o.files.size() > 1) {
    mallopt(M_MMAP_THRESHOLD, 512 << 20);
    mallopt(M_TRIM_THRESHOLD, 1024 << 20);
  }
  std::vector<FileInfo> infos(o.files.size());
  const int threads = std::max(
      1, std::min<int>(common.threads > 0 ? common.threads : 1, static_cast<int>(o.files.size())));
  mocap::ParallelFor(threads, o.files.size(), [&](std::size_t i, int) {
    infos[i] = Inspect(o.files[i], common.quiet, o.activity);
  });

  // JSON is always an array, one entry per file in the order given; a file that failed is
  // an entry {"file": ..., "error": ...} (the message also goes to standard error).
  bool all_ok = true;
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < infos.size(); ++i) {
    const FileInfo& info = infos[i];
    if (!info.ok) {
      all_ok = false;
      std::cerr << "mocap: " << info.error << "\n";
      if (common.json && !common.quiet) {
        nlohmann::ordered_json e;
        e["file"] = o.files[i];
        e["error"] = info.error;
        arr.push_back(std::move(e));
      }
      continue;
    }
    if (common.quiet) continue;
    for (const auto& w : info.warnings) std::cerr << "mocap: " << w.ToString() << "\n";
    if (common.json)
      arr.push_back(info.json);
    else
      std::cout << info.text;
  }
  if (common.json && !common.quiet)
    std::cout << arr.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
  FlushStandardOutput();
  return all_ok ? kOk : kBadInput;
}

const Registrar reg(10, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<InfoOptions>();
  auto* sub = app.add_subcommand("info",
                                 "Describe BVH files: joints, channels, frames, fps, "
                                 "duration, bounding box, height");
  sub->add_option("files", opts->files, "BVH files ('-' = standard input)")->required();
  sub->add_flag("--json", common.json,
                "JSON: an array with one object per file, in the order given (also for one "
                "file); a file that failed is {\"file\": ..., \"error\": ...}");
  sub->add_flag("-q,--quiet", common.quiet,
                "only read and check; print nothing but errors; exit 0 only if every file read");
  sub->add_flag("--activity", opts->activity,
                "also read what the clip does from its kinematics alone (walk, run, turn left or "
                "right, raise or wave which hands; mocap/activity.h), after retargeting to "
                "mocap21");
  sub->add_option("-j,--threads", common.threads, "files read in parallel (default 1)")
      ->check(CLI::Range(1, 256));
  sub->footer(
      "Examples:\n  mocap info walk.bvh\n  mocap info --json walk.bvh\n"
      "  mocap info --quiet data/*.bvh && echo all good\n"
      "  mocap info hero.glb#run   # one animation of a file of several (#NAME or #INDEX)\n"
      "FBX, glTF and COLLADA files are read through assimp; every command takes FILE#NAME or\n"
      "FILE#INDEX for one of their animations (default: the first).\n"
      "Height is the vertical (Y) extent of all joints (End Sites too), the median over the\n"
      "frames (as the retarget report measures it); the bounding box spans all joints over all\n"
      "frames, in the file's units. Exit 1 if any file failed, or standard output failed.");
  return Command{sub, [opts, &common] { return RunInfo(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
