// One raster canvas for libstyle's PNG plots (loss curves, confusion matrices, bar charts):
// filled rectangles, lines and stb_easy_font text on a mocap::Image. Private to libstyle.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>

#include "mocap/render.h"

namespace style::plot {

struct Rgb {
  std::uint8_t r, g, b;
};

constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kGrid{210, 210, 210};
constexpr Rgb kPalette[] = {{31, 119, 180}, {255, 127, 14},  {44, 160, 44},
                            {214, 39, 40},  {148, 103, 189}, {140, 86, 75}};
constexpr int kGlyphHeight = 9;  // stb_easy_font: caps 0..7, descenders to 9 (units)
constexpr int kLine = 12;        // its line advance

// An RGB canvas with filled rectangles and stb_easy_font text (quads, optionally turned a
// quarter clockwise so that labels read downwards).
class Canvas {
 public:
  Canvas(int width, int height) {
    image_.width = width;
    image_.height = height;
    image_.rgb.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3, 255);
  }

  // [x0, x1) x [y0, y1), clipped to the canvas.
  void Fill(int x0, int y0, int x1, int y1, Rgb c) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, image_.width);
    y1 = std::min(y1, image_.height);
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        std::uint8_t* p = image_.rgb.data() + (static_cast<std::size_t>(y) * image_.width + x) * 3;
        p[0] = c.r;
        p[1] = c.g;
        p[2] = c.b;
      }
    }
  }

  // Printable ASCII of `text` (other bytes as '?'), and its width in pixels at `scale`.
  static std::string Printable(const std::string& text);
  static int TextWidth(const std::string& text, int scale);

  // Horizontal text with its top-left corner at (x, y); vertical text (reading downwards) with
  // its top-left corner at (x, y) too, kGlyphHeight * scale wide.
  void Text(int x, int y, const std::string& text, Rgb c, int scale, bool vertical = false);

  // A straight line `width` pixels thick from (x0, y0) to (x1, y1), clipped to the canvas.
  void Line(double x0, double y0, double x1, double y1, Rgb c, int width = 2);

  mocap::Image Take() { return std::move(image_); }

 private:
  mocap::Image image_;
};

}  // namespace style::plot
