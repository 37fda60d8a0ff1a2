// mocap convert IN OUT : BVH to BVH with a chosen rotation order, precision, scale and frames.
#include <iostream>
#include <memory>
#include <string>

#include "command.h"
#include "mocap/bvh.h"
#include "mocap/error.h"

namespace mocap_cli {
namespace {

struct ConvertOptions {
  std::string input;
  std::string output;
  std::string order;  // empty: keep each joint's channels as read
  int precision = 0;  // 0: shortest exact
  double scale = 1.0;
  std::string frames;  // "A:B", 1-based inclusive; "A:" or ":B" open-ended
};

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int ParseFrameNumber(const std::string& s, int fallback) {
  if (s.empty()) return fallback;
  std::size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size())
    throw mocap::UsageError("--frames: '" + s + "' is not a frame number");
  return v;
}

int RunConvert(const ConvertOptions& o, const Common& common) {
  mocap::Warnings warnings;
  mocap::BvhReadOptions ro;
  ro.warnings = &warnings;
  mocap::BvhDocument doc = mocap::ReadBvhFile(o.input, ro);
  if (!common.quiet)
    for (const auto& w : warnings) std::cerr << "mocap: " << w.ToString() << "\n";
  if (!o.frames.empty()) {
    const auto colon = o.frames.find(':');
    if (colon == std::string::npos) throw mocap::UsageError("--frames takes A:B, e.g. 10:200");
    const int a = ParseFrameNumber(o.frames.substr(0, colon), 1);
    const int b = ParseFrameNumber(o.frames.substr(colon + 1), doc.num_frames);
    doc = mocap::BvhFrameRange(doc, a - 1, b);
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
  if (EndsWith(o.output, ".glb") || EndsWith(o.output, ".gltf")) {
    // glTF output goes here: ToSkeletonMotion(doc, ...) then the glTF exporter of
    // mocap/gltf.h (written by its own helper). Until it is wired in, refuse clearly.
    throw mocap::UsageError("convert: glTF output (" + o.output +
                            ") is not wired in yet; write .bvh");
  }
  mocap::BvhWriteOptions wo;
  wo.precision = o.precision;
  mocap::WriteBvhFile(doc, o.output, wo);
  return kOk;
}

const Registrar reg(12, [](CLI::App& app, Common& common) {
  auto opts = std::make_shared<ConvertOptions>();
  auto* sub = app.add_subcommand("convert",
                                 "Rewrite a BVH file: rotation order, precision, "
                                 "scale, frame range");
  sub->add_option("input", opts->input, "input BVH ('-' = standard input)")->required();
  sub->add_option("output", opts->output, "output BVH ('-' = standard output)")->required();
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
  sub->add_flag("-q,--quiet", common.quiet, "no warnings");
  sub->footer(
      "Examples:\n  mocap convert in.bvh out.bvh --order ZXY --precision 6\n"
      "  mocap convert in.bvh - --frames 1:100 --scale 0.01 | mocap info -");
  return Command{sub, [opts, &common] { return RunConvert(*opts, common); }};
});

}  // namespace
}  // namespace mocap_cli
