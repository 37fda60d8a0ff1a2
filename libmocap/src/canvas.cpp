// The canvas of mocap/canvas.h.
#include "mocap/canvas.h"

#include <stb/stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace mocap {
namespace {

std::string Printable(const std::string& text) {
  std::string out = text;
  for (char& ch : out)
    if (ch < 32 || ch > 126) ch = '?';
  return out;
}

}  // namespace

Canvas::Canvas(int width, int height, const Rgb& background) {
  img_.width = width;
  img_.height = height;
  img_.rgb.resize(static_cast<std::size_t>(width) * height * 3);
  for (std::size_t i = 0; i < img_.rgb.size(); i += 3) {
    img_.rgb[i] = static_cast<std::uint8_t>(background.r);
    img_.rgb[i + 1] = static_cast<std::uint8_t>(background.g);
    img_.rgb[i + 2] = static_cast<std::uint8_t>(background.b);
  }
  ResetClip();
}

void Canvas::Blend(int x, int y, const Rgb& c, double a) {
  if (x < clip_x0_ || y < clip_y0_ || x >= clip_x1_ || y >= clip_y1_ || a <= 0) return;
  if (a > 1) a = 1;
  std::uint8_t* p = &img_.rgb[(static_cast<std::size_t>(y) * img_.width + x) * 3];
  p[0] = static_cast<std::uint8_t>(std::lround(p[0] + (c.r - p[0]) * a));
  p[1] = static_cast<std::uint8_t>(std::lround(p[1] + (c.g - p[1]) * a));
  p[2] = static_cast<std::uint8_t>(std::lround(p[2] + (c.b - p[2]) * a));
}

void Canvas::Rect(int x0, int y0, int x1, int y1, const Rgb& c, double a) {
  for (int y = std::max(y0, clip_y0_); y < std::min(y1, clip_y1_); ++y)
    for (int x = std::max(x0, clip_x0_); x < std::min(x1, clip_x1_); ++x) Blend(x, y, c, a);
}

void Canvas::Line(double x0, double y0, double x1, double y1, double r, const Rgb& c) {
  const int bx0 = static_cast<int>(std::floor(std::min(x0, x1) - r - 1));
  const int bx1 = static_cast<int>(std::ceil(std::max(x0, x1) + r + 1));
  const int by0 = static_cast<int>(std::floor(std::min(y0, y1) - r - 1));
  const int by1 = static_cast<int>(std::ceil(std::max(y0, y1) + r + 1));
  const double dx = x1 - x0, dy = y1 - y0;
  const double len2 = dx * dx + dy * dy;
  for (int y = std::max(by0, clip_y0_); y <= std::min(by1, clip_y1_ - 1); ++y) {
    for (int x = std::max(bx0, clip_x0_); x <= std::min(bx1, clip_x1_ - 1); ++x) {
      const double px = x + 0.5 - x0, py = y + 0.5 - y0;
      double t = len2 > 0 ? (px * dx + py * dy) / len2 : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      const double ex = px - t * dx, ey = py - t * dy;
      Blend(x, y, c, r + 0.5 - std::sqrt(ex * ex + ey * ey));
    }
  }
}

void Canvas::Text(double x, double y, const std::string& text, double scale, const Rgb& c,
                  bool vertical) {
  if (text.empty()) return;
  std::string s = Printable(text);
  std::vector<char> buffer(s.size() * 300 + 1000);
  const int quads =
      stb_easy_font_print(0, 0, &s[0], nullptr, buffer.data(), static_cast<int>(buffer.size()));
  for (int q = 0; q < quads; ++q) {
    // Four vertices of 16 bytes (x, y, z, colour); corners 0 and 2 span the quad.
    float a[2], b[2];
    std::memcpy(a, buffer.data() + q * 64, sizeof a);
    std::memcpy(b, buffer.data() + q * 64 + 32, sizeof b);
    if (vertical) {
      const int u0 = static_cast<int>(std::lround(a[0] * scale));
      const int u1 = static_cast<int>(std::lround(b[0] * scale));
      const int v0 = static_cast<int>(std::lround(a[1] * scale));
      const int v1 = static_cast<int>(std::lround(b[1] * scale));
      const int ix = static_cast<int>(std::lround(x)), iy = static_cast<int>(std::lround(y));
      const int h = static_cast<int>(std::lround(kTextHeight * scale));
      Rect(ix + h - v1, iy + u0, ix + h - v0, iy + u1, c);
    } else {
      Rect(static_cast<int>(std::lround(x + a[0] * scale)),
           static_cast<int>(std::lround(y + a[1] * scale)),
           static_cast<int>(std::lround(x + b[0] * scale)),
           static_cast<int>(std::lround(y + b[1] * scale)), c);
    }
  }
}

double Canvas::TextWidth(const std::string& text, double scale) {
  std::string s = Printable(text);
  return s.empty() ? 0.0 : stb_easy_font_width(&s[0]) * scale;
}

void Canvas::SetClip(int x0, int y0, int x1, int y1) {
  clip_x0_ = std::max(0, x0);
  clip_y0_ = std::max(0, y0);
  clip_x1_ = std::min(img_.width, x1);
  clip_y1_ = std::min(img_.height, y1);
}

void Canvas::ResetClip() { SetClip(0, 0, img_.width, img_.height); }

}  // namespace mocap
