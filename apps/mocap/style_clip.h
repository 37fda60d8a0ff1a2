// Shared by the model subcommands (transfer, classify): a clip read as the model's features.
#pragma once

#include <string>
#include <vector>

#include "command.h"
#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/npy.h"
#include "mocap/scene.h"
#include "style/model.h"

namespace mocap_cli {

// A clip as frames x D row-major values, from a BVH (through the model's feature layout) or
// from an .npy of T x D physical feature values.
struct Clip {
  std::vector<float> values;
  int frames = 0;
  mocap::FeatureClip features;  // BVH input only (root path and start for the way back)
  // BVH input only: the clip on the layout's canonical skeleton, the motion its features were
  // taken from (a transfer's bones take its twist: FeatureOptions::twist_reference).
  mocap::Motion canonical;
};

inline Clip ClipFromDocument(const mocap::BvhDocument& doc, const style::ModelInfo& info) {
  Clip c;
  mocap::PipelineOptions po;
  po.features.layout = info.layout;
  po.fps = info.fps;
  c.features = mocap::DocumentToFeatures(doc, po, nullptr, &c.canonical);
  c.frames = c.features.num_frames();
  c.values.assign(c.features.frames.data(), c.features.frames.data() + c.features.frames.size());
  return c;
}

inline Clip ReadClip(const std::string& path, const style::ModelInfo& info) {
  Clip c;
  if (EndsWith(path, ".npy")) {
    const auto a = mocap::ReadNpy(path);
    if (a.type != mocap::NpyType::Float32 || a.shape.size() != 2 || a.shape[1] != info.dims)
      throw mocap::Error(path + ": want float32 frames x " + std::to_string(info.dims));
    c.frames = static_cast<int>(a.shape[0]);
    c.values.assign(a.f32(), a.f32() + a.size());
    return c;
  }
  if (!mocap::HasSkeleton(info.layout))
    throw mocap::UsageError(path +
                            ": the run's features are of the custom layout, which is not "
                            "made from BVH; give a frames x " +
                            std::to_string(info.dims) + " .npy");
  return ClipFromDocument(mocap::ReadMotionFile(path), info);
}

// The style's tempo (style::TempoFactor, `--tempo`) for an .npy clip: its features played
// `factor` times as long (mocap::RetimePositions70). A BVH clip is retimed through its document
// (mocap::RetimeDocument) and read again.
inline Clip RetimeFeatureClip(const Clip& clip, double factor, const style::ModelInfo& info) {
  if (factor == 1.0) return clip;
  if (info.layout != mocap::Layout::Positions70)
    throw mocap::UsageError("the style's tempo retimes positions70 features only");
  Clip c;
  c.values = mocap::RetimePositions70(clip.values, clip.frames, factor, &c.frames);
  return c;
}

}  // namespace mocap_cli
