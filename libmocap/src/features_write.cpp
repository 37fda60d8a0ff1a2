// WriteFeatureClip: canonical features back to a BVH or glTF file (mocap/features.h).
#include <algorithm>
#include <cctype>
#include <filesystem>

#include "mocap/error.h"
#include "mocap/features.h"
#include "mocap/gltf.h"
#include "mocap/io.h"

namespace mocap {

BvhDocument FeatureClipToBvh(const FeatureClip& clip, const FeatureOptions& options, Motion* motion,
                             DecodeReport* report) {
  FeatureOptions fo = options;
  fo.layout = clip.layout;
  Motion m = FeaturesToMotion(clip, fo, report);
  BvhChannelLayout channels;
  if (clip.layout == Layout::Euler70) channels.rotation_order = fo.euler_order;
  BvhDocument doc = FromSkeletonMotion(TargetSkeleton(LayoutTarget(clip.layout)), m, channels);
  if (motion) *motion = std::move(m);
  return doc;
}

Motion WriteFeatureClip(const FeatureClip& clip, const FeatureOptions& options,
                        const std::string& path, DecodeReport* report) {
  const std::filesystem::path p(path);
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool bvh = path == "-" || ext == ".bvh";
  if (!bvh && ext != ".glb" && ext != ".gltf")
    throw UsageError(path + ": write features as .bvh, .glb or .gltf (or '-' for BVH on stdout)");
  Motion motion;
  if (bvh) {
    WriteBvhFile(FeatureClipToBvh(clip, options, &motion, report), path);
    return motion;
  }
  FeatureOptions fo = options;
  fo.layout = clip.layout;
  motion = FeaturesToMotion(clip, fo, report);
  // The canonical skeletons are in metres, Y up, as glTF wants.
  ExportGltfFile(path, TargetSkeleton(LayoutTarget(clip.layout)),
                 {GltfClip{p.stem().string(), motion}}, GltfOptions{});
  return motion;
}

Motion WriteFeatureClipOnRig(const FeatureClip& clip, const FeatureOptions& options,
                             const std::string& path, const BvhDocument& rig,
                             const BvhDocument* content, Skeleton* skeleton, DecodeReport* report) {
  const std::string ext = LowerExtension(path);
  const bool bvh = path == "-" || ext == ".bvh";
  if (!bvh && ext != ".glb" && ext != ".gltf")
    throw UsageError(path + ": write features as .bvh, .glb or .gltf (or '-' for BVH on stdout)");
  if (!DecodesOntoAnyRig(clip.layout))
    throw UsageError(std::string(LayoutName(clip.layout)) +
                     " features do not decode onto mocap21, so not onto another rig");
  FeatureOptions fo = options;
  fo.layout = clip.layout;
  const BvhDocument doc = ResultOnRig(FeaturesToMotion(clip, fo, report), rig, content);
  Skeleton sk;
  Motion m;
  ToSkeletonMotion(doc, &sk, &m);
  if (bvh) {
    WriteBvhFile(doc, path);
  } else {
    GltfOptions go;
    go.units_to_metres = GuessUnitsToMetres(sk);
    ExportGltfFile(path, sk, {GltfClip{std::filesystem::path(path).stem().string(), m}}, go);
  }
  if (skeleton) *skeleton = std::move(sk);
  return m;
}

}  // namespace mocap
