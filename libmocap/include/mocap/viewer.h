// A self-contained HTML viewer for glTF clips: `mocap view` and `mocap transfer --view`.
//
// The page plays its clips side by side on a ground grid, with play and pause, a timeline
// scrubber, speed, camera orbit, mesh, bone and joint toggles, and a label over each figure. It
// holds everything it needs: the clips (base64 GLB or glTF with its buffers inlined) and three.js
// (from the project's own `npm install` in tools/, its ES modules as data: URLs in an import
// map), so it opens from disk with no network.
#pragma once

#include <string>
#include <vector>

namespace mocap {

struct Skeleton;
struct Motion;

struct ViewClip {
  std::string label;  // shown over the figure
  std::string bytes;  // a GLB file's bytes, or glTF JSON whose buffers and images are data: URIs
};

struct ViewerOptions {
  std::string title;      // the page's title and heading
  std::string three_dir;  // three.js's package folder (FindThreeJs)
};

// three.js's package folder (the one holding build/three.module.min.js): `hint` when given,
// else $MOCAP_THREE_DIR, else share/mocap/three beside the executable's bin/ (the install
// rule puts it there), else the source tree's tools/node_modules/three. Throws IoError naming
// every place it looked and how to install it.
std::string FindThreeJs(const std::string& hint = "");

// three.js's version, from its package.json ("" when it cannot be read).
std::string ThreeJsVersion(const std::string& three_dir);

// Reads a .bvh, .glb or .gltf file (by its extension, in any case) as a clip. A BVH becomes a
// GLB with the glTF export's skinned body (ViewClipFromMotion, `units_to_metres` 0 guesses).
// A .gltf's external buffers and images (relative URIs) are read from beside it and inlined as
// data: URIs. Throws UsageError (another extension), IoError (unreadable files) or ParseError
// (a BVH that does not read; not glTF: no GLB header, or JSON that does not parse; located by
// line and column).
ViewClip ReadViewClip(const std::string& path, const std::string& label,
                      double units_to_metres = 0);

// A clip from a skeleton and its motion: a GLB with the skinned body of the glTF export, in
// metres (`units_to_metres` 0: GuessUnitsToMetres).
ViewClip ViewClipFromMotion(const Skeleton& skeleton, const Motion& motion,
                            const std::string& label, double units_to_metres = 0);

// The page. Throws UsageError for no clips and IoError when three.js cannot be read or has a
// module layout this page does not know.
std::string ViewerPage(const std::vector<ViewClip>& clips, const ViewerOptions& options);

// Standard base64 (RFC 4648, with padding).
std::string Base64(const std::string& bytes);

}  // namespace mocap
