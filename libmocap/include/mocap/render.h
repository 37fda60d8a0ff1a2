// Render: stick-figure filmstrips of motions as RGB images and PNG files.
//
// A filmstrip shows a few frames of a motion side by side, evenly spaced over the clip, each
// twice: a side view (looking at the character's left side, its facing direction pointing
// right) above a front view (looking at its face). Several motions can be stacked as rows
// (for example "content | style | result"), each row with an optional text label.
//
// Any units and any skeleton: each row is scaled by its own figure height; Y is up. The
// facing direction of a row is found from its hip line (mean over the clip), so a clip that
// walks along X renders the same as one that walks along Z. Joints whose names say left
// (Left*, *_L, l_*, ...) are drawn blue, right red, the rest dark grey. A floor line is drawn at
// the lowest point of the clip; joints low on the skeleton that are near the floor and slow are
// marked with a green dot (a foot contact; thresholds in RenderOptions).
//
// Pixels are 8-bit RGB, row-major, top row first.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mocap/motion.h"
#include "mocap/skeleton.h"

namespace mocap {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3
};

struct RenderOptions {
  int frames = 6;           // figures per row (evenly spaced over the clip); default 6
  int panel_height = 220;   // pixels of one view panel; default 220
  bool side_view = true;    // draw the side view; default true
  bool front_view = true;   // draw the front view; default true
  double line_width = 3.0;  // bone thickness in pixels; default 3
  // Foot contact: height above the floor below this fraction of the figure height and speed
  // below this many figure heights per second; default 0.05 and 0.6.
  double contact_height = 0.05;
  double contact_speed = 0.6;
  // Frames to show; empty = `frames` evenly spaced. Indices past the end are clamped.
  std::vector<int> frame_indices;
  // Drawn at the top left of the header strip, beside the colour key (left limbs blue, right
  // red, foot contacts green), which every filmstrip has. Empty: the key alone.
  std::string title;
  void Validate() const;  // throws mocap::UsageError
};

// One row of a filmstrip: a motion on its skeleton and an optional label drawn on its left.
struct RenderRow {
  const Skeleton* skeleton = nullptr;
  const Motion* motion = nullptr;
  std::string label;
};

// Renders the rows top to bottom. Throws mocap::UsageError on an empty list or a motion
// that does not match its skeleton.
Image RenderFilmstrip(const std::vector<RenderRow>& rows, const RenderOptions& options = {});
Image RenderFilmstrip(const Skeleton& skeleton, const Motion& motion,
                      const RenderOptions& options = {});

// PNG encoding (stb_image_write); writing is atomic. Throws mocap::IoError.
std::string EncodePng(const Image& image);
void WritePng(const std::string& path, const Image& image);

}  // namespace mocap
