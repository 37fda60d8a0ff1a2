// mocap positions FILE : world positions of every joint (End Sites too) at chosen frames.
#include <cstdint>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_kit.h"
#include "command.h"
#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/fk.h"
#include "mocap/io.h"
#include "mocap/npy.h"
#include "mocap/scene.h"

namespace mocap_cli {
namespace {

struct PositionsOptions {
  std::string file;
  std::string frames;  // "1,50,100"; empty = all
  std::string output = "-";
};

int RunPositions(const PositionsOptions& o, const Common& common) {
  // The format by the output's extension; standard output gets text, or JSON with --json.
  const std::string format = OutputFormat("positions", o.output, {".txt", ".json", ".npy"},
                                          common.json ? ".json" : ".txt");
  if (common.json && format != ".json")
    throw mocap::UsageError("positions: --json writes JSON, but '" + o.output + "' is " + format +
                            "; name the output .json or leave --json out");
  mocap::Warnings warnings;
  mocap::BvhReadOptions ro;
  ro.warnings = &warnings;
  ro.require_frames = true;
  const mocap::BvhDocument doc = mocap::ReadMotionFile(o.file, ro);
  if (!common.quiet)
    for (const auto& w : warnings) std::cerr << "mocap: " << w.ToString() << "\n";
  mocap::Skeleton sk;
  mocap::Motion m;
  mocap::ToSkeletonMotion(doc, &sk, &m);
  const std::vector<int> frames = ParseFrames(o.frames, m.num_frames);
  const int J = sk.num_joints();
  std::vector<Eigen::Vector3d> pos(static_cast<std::size_t>(J) * frames.size());
  std::vector<Eigen::Quaterniond> rot(J);
  for (std::size_t i = 0; i < frames.size(); ++i)
    mocap::ForwardKinematicsFrame(sk, m, frames[i], &pos[i * J], rot.data());
  if (format == ".npy") {
    // frames x joints x 3, float64, file units; joints in file order (End Sites included).
    std::vector<double> xyz;
    xyz.reserve(pos.size() * 3);
    for (const auto& p : pos) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
    mocap::WriteNpy(o.output, mocap::NpyType::Float64,
                    {static_cast<std::int64_t>(frames.size()), J, 3}, xyz.data());
    return kOk;
  }
  std::string out;
  if (format == ".json") {
    nlohmann::ordered_json js;
    std::vector<int> one_based;
    for (int f : frames) one_based.push_back(f + 1);
    js["frames"] = one_based;
    nlohmann::ordered_json joints = nlohmann::ordered_json::object();
    for (int j = 0; j < J; ++j) {
      nlohmann::ordered_json list = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const Eigen::Vector3d& p = pos[i * J + j];
        list.push_back({p.x(), p.y(), p.z()});
      }
      joints[sk.names[j]] = std::move(list);
    }
    js["joints"] = std::move(joints);
    out = js.dump() + "\n";
  } else {
    std::ostringstream s;
    s.precision(9);
    s << "# frame joint x y z (file units)\n";
    for (std::size_t i = 0; i < frames.size(); ++i)
      for (int j = 0; j < J; ++j) {
        const Eigen::Vector3d& p = pos[i * J + j];
        s << frames[i] + 1 << ' ' << sk.names[j] << ' ' << p.x() << ' ' << p.y() << ' ' << p.z()
          << '\n';
      }
    out = s.str();
  }
  mocap::WriteFileAtomic(o.output, out);
  return kOk;
}

const Registrar reg(11, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<PositionsOptions>();
  auto* sub = app.add_subcommand(
      "positions", "World position of every joint (End Sites too, named <parent>_end)");
  sub->add_option("file", opts->file, "BVH file ('-' = standard input)")->required();
  sub->add_option("--frames", opts->frames,
                  "1-based frames and A:B ranges, comma-separated, e.g. 1,50,100:120 "
                  "(default: all)");
  AddOut(sub, &opts->output,
         "output file, its format by its extension in any case: .txt (text), .json, "
         ".npy (frames x joints x 3 float64, joints in file order); '-' = standard "
         "output (default: text, or JSON with --json)");
  AddReportFlags(sub, common,
                 "JSON: {\"frames\": [1, 50], \"joints\": {\"Hips\": [[x, y, z], ...], ...}}",
                 "no warnings");
  sub->footer(
      "Examples:\n  mocap positions walk.bvh --frames 1,50,100 --json\n"
      "  cat walk.bvh | mocap positions - --frames 1\n"
      "  mocap positions walk.bvh -o walk_positions.npy   # numpy.load gives (frames, joints, 3)\n"
      "Positions are in the file's units and axes; text lines read 'frame joint x y z'.");
  return Command{sub, [opts, &common] { return RunPositions(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
