// Test-only exporter for the glTF oracle tests and benchmarks: BVH files in, one glTF out.
// Usage: gltf_export_tool [--scale S] [--step] [--no-mesh] OUT.glb|OUT.gltf IN.bvh [IN.bvh...]
// Every input must share the first one's skeleton; each becomes one animation named after
// its file. Without --scale the units are guessed from the rest pose (GuessUnitsToMetres).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "mocap/bvh.h"
#include "mocap/error.h"
#include "mocap/gltf.h"

namespace {

std::string Stem(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::size_t dot = name.find_last_of('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

}  // namespace

int main(int argc, char** argv) {
  mocap::GltfOptions options;
  double scale = 0;
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--scale" && i + 1 < argc) {
      scale = std::atof(argv[++i]);
    } else if (a == "--step") {
      options.interpolation = mocap::GltfInterpolation::kStep;
    } else if (a == "--no-mesh") {
      options.mesh = false;
    } else {
      args.push_back(a);
    }
  }
  if (args.size() < 2) {
    std::fprintf(stderr,
                 "usage: gltf_export_tool [--scale S] [--step] [--no-mesh] OUT IN.bvh...\n");
    return 2;
  }
  try {
    mocap::Skeleton skeleton;
    std::vector<mocap::GltfClip> clips;
    for (std::size_t i = 1; i < args.size(); ++i) {
      mocap::Skeleton s;
      mocap::GltfClip clip;
      clip.name = Stem(args[i]);
      mocap::ToSkeletonMotion(mocap::ReadBvhFile(args[i]), &s, &clip.motion);
      if (i == 1) {
        skeleton = s;
      } else if (s.names != skeleton.names || s.parents != skeleton.parents) {
        throw mocap::UsageError(args[i] + ": skeleton differs from " + args[1]);
      }
      clips.push_back(std::move(clip));
    }
    options.units_to_metres = scale > 0 ? scale : mocap::GuessUnitsToMetres(skeleton);
    mocap::ExportGltfFile(args[0], skeleton, clips, options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gltf_export_tool: %s\n", e.what());
    return 1;
  }
  return 0;
}
