// The plot canvas of canvas.h.
#include "canvas.h"

#include <stb/stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace style::plot {

std::string Canvas::Printable(const std::string& text) {
  std::string out = text;
  for (char& ch : out) {
    if (ch < 32 || ch > 126) ch = '?';
  }
  return out;
}

int Canvas::TextWidth(const std::string& text, int scale) {
  std::string t = Printable(text);
  return stb_easy_font_width(t.data()) * scale;
}

void Canvas::Text(int x, int y, const std::string& text, Rgb c, int scale, bool vertical) {
  std::string t = Printable(text);
  std::vector<char> buffer(t.size() * 64 * 40 + 64);
  const int quads = stb_easy_font_print(0.0f, 0.0f, t.data(), nullptr, buffer.data(),
                                        static_cast<int>(buffer.size()));
  for (int q = 0; q < quads; ++q) {
    float u0 = 1e9f, v0 = 1e9f, u1 = -1e9f, v1 = -1e9f;
    for (int k = 0; k < 4; ++k) {
      float uv[2];
      std::memcpy(uv, buffer.data() + (q * 4 + k) * 16, sizeof(uv));
      u0 = std::min(u0, uv[0]);
      u1 = std::max(u1, uv[0]);
      v0 = std::min(v0, uv[1]);
      v1 = std::max(v1, uv[1]);
    }
    const int a0 = static_cast<int>(std::lround(u0 * scale)),
              a1 = static_cast<int>(std::lround(u1 * scale));
    const int b0 = static_cast<int>(std::lround(v0 * scale)),
              b1 = static_cast<int>(std::lround(v1 * scale));
    if (vertical) {
      const int h = kGlyphHeight * scale;
      Fill(x + h - b1, y + a0, x + h - b0, y + a1, c);
    } else {
      Fill(x + a0, y + b0, x + a1, y + b1, c);
    }
  }
}

void Canvas::Line(double x0, double y0, double x1, double y1, Rgb c, int width) {
  const int n = static_cast<int>(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
    const int y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    Fill(x, y, x + 1, y + width, c);
  }
}

}  // namespace style::plot
