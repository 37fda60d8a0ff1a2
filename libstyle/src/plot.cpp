// Loss-curve plotting on mocap::Image.
#include "plot.h"

#include <algorithm>
#include <cmath>

#include "mocap/render.h"

namespace style {
namespace {

void Put(mocap::Image& im, int x, int y, unsigned char r, unsigned char g, unsigned char b) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height) return;
  auto* p = &im.rgb[(static_cast<std::size_t>(y) * im.width + x) * 3];
  p[0] = r;
  p[1] = g;
  p[2] = b;
}

void Line(mocap::Image& im, double x0, double y0, double x1, double y1, unsigned char r,
          unsigned char g, unsigned char b) {
  const int n = static_cast<int>(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
    const int y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    Put(im, x, y, r, g, b);
    Put(im, x, y + 1, r, g, b);
  }
}

}  // namespace

void WriteLossPng(const std::string& path, const std::vector<Curve>& curves, int width,
                  int height) {
  mocap::Image im;
  im.width = width;
  im.height = height;
  im.rgb.assign(static_cast<std::size_t>(width) * height * 3, 255);
  const int left = 50, right = width - 20, top = 20, bottom = height - 40;
  double xmax = 1, ymin = 1e300, ymax = -1e300;
  for (const auto& c : curves)
    for (std::size_t i = 0; i < c.y.size(); ++i) {
      if (!(c.y[i] > 0) || !std::isfinite(c.y[i])) continue;
      xmax = std::max(xmax, c.x[i]);
      ymin = std::min(ymin, std::log10(c.y[i]));
      ymax = std::max(ymax, std::log10(c.y[i]));
    }
  if (ymin > ymax) ymin = -1, ymax = 1;
  ymin = std::floor(ymin);
  ymax = std::max(std::ceil(ymax), ymin + 1);
  auto px = [&](double x) { return left + (right - left) * x / xmax; };
  auto py = [&](double ly) { return bottom - (bottom - top) * (ly - ymin) / (ymax - ymin); };
  for (double d = ymin; d <= ymax + 1e-9; d += 1)
    Line(im, left, py(d), right, py(d), 220, 220, 220);
  Line(im, left, top, left, bottom, 0, 0, 0);
  Line(im, left, bottom, right, bottom, 0, 0, 0);
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const auto& c = curves[k];
    bool have = false;
    double lx = 0, ly = 0;
    for (std::size_t i = 0; i < c.y.size(); ++i) {
      if (!(c.y[i] > 0) || !std::isfinite(c.y[i])) continue;
      const double x = px(c.x[i]), y = py(std::log10(c.y[i]));
      if (have) Line(im, lx, ly, x, y, c.r, c.g, c.b);
      if (c.y.size() < 200) {
        for (int dx = -2; dx <= 2; ++dx)
          for (int dy = -2; dy <= 2; ++dy)
            Put(im, static_cast<int>(x) + dx, static_cast<int>(y) + dy, c.r, c.g, c.b);
      }
      lx = x, ly = y, have = true;
    }
    for (int dx = 0; dx < 12; ++dx)
      for (int dy = 0; dy < 12; ++dy)
        Put(im, right - 20 + dx, top + 5 + static_cast<int>(k) * 18 + dy, c.r, c.g, c.b);
  }
  mocap::WritePng(path, im);
}

}  // namespace style
