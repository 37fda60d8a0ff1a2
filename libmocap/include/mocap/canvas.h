// The one raster canvas of the project: the filmstrips of `mocap render` and every PNG plot
// of libstyle (loss curves, confusion matrices, bar charts) draw on it. RGB, 8 bits a channel,
// anti-aliased capsules and disks, rectangles and stb_easy_font text (horizontal, or turned a
// quarter clockwise to read downwards), all clipped to the canvas and an optional clip box.
#pragma once

#include <cstdint>
#include <string>

#include "mocap/render.h"

namespace mocap {

struct Rgb {
  double r = 0, g = 0, b = 0;  // 0..255
};

class Canvas {
 public:
  Canvas(int width, int height, const Rgb& background = {255, 255, 255});

  // Mixes `c` into pixel (x, y) with coverage a (0..1); outside the clip box nothing.
  void Blend(int x, int y, const Rgb& c, double a);
  // [x0, x1) x [y0, y1), at opacity a.
  void Rect(int x0, int y0, int x1, int y1, const Rgb& c, double a = 1.0);
  // A capsule of radius r from (x0, y0) to (x1, y1), anti-aliased by one pixel of coverage.
  void Line(double x0, double y0, double x1, double y1, double r, const Rgb& c);
  void Disk(double x, double y, double r, const Rgb& c) { Line(x, y, x, y, r, c); }

  // Text with its top-left corner at (x, y), glyph units scaled by `scale` (a glyph is about
  // 7 x 9 units). Vertical text reads downwards and is kTextHeight * scale wide. Bytes outside
  // printable ASCII are drawn as '?'.
  void Text(double x, double y, const std::string& text, double scale, const Rgb& c,
            bool vertical = false);
  static double TextWidth(const std::string& text, double scale = 1.0);
  static constexpr int kTextHeight = 9;    // caps 0..7, descenders to 9 (units)
  static constexpr int kLineAdvance = 12;  // stb_easy_font's line advance (units)

  void SetClip(int x0, int y0, int x1, int y1);
  void ResetClip();
  int width() const { return img_.width; }
  int height() const { return img_.height; }
  const Image& image() const { return img_; }
  Image Take() { return std::move(img_); }

 private:
  Image img_;
  int clip_x0_ = 0, clip_y0_ = 0, clip_x1_ = 0, clip_y1_ = 0;
};

}  // namespace mocap
