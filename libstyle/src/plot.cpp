// libstyle's PNG plots, all on the one canvas of canvas.h: the loss curves of a run
// (plot.h) and the evaluation's confusion matrices and bar charts (style/metrics.h).
#include "plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "mocap/canvas.h"
#include "mocap/error.h"
#include "mocap/render.h"
#include "style/metrics.h"

namespace style {

using mocap::Canvas;
using mocap::Rgb;

namespace {

const Rgb kBlack{0, 0, 0};
const Rgb kWhite{255, 255, 255};
const Rgb kGrid{210, 210, 210};
const Rgb kPalette[] = {{31, 119, 180}, {255, 127, 14},  {44, 160, 44},
                        {214, 39, 40},  {148, 103, 189}, {140, 86, 75}};

// Text widths in whole pixels, as the layouts below add them up.
int TextWidth(const std::string& text, int scale) {
  return static_cast<int>(Canvas::TextWidth(text, scale));
}

}  // namespace

namespace {

std::uint8_t Lerp(int a, int b, double t) {
  return static_cast<std::uint8_t>(std::lround(a + (b - a) * t));
}

std::string Percent(double v) { return std::to_string(static_cast<int>(std::lround(100.0 * v))); }

}  // namespace

void PlotOptions::Validate() const {
  if (cell < 8) throw mocap::UsageError("plot: cell must be >= 8 pixels");
  if (bar < 2) throw mocap::UsageError("plot: bar must be >= 2 pixels");
  if (height < 20) throw mocap::UsageError("plot: height must be >= 20 pixels");
  if (text_scale < 1 || text_scale > 8) throw mocap::UsageError("plot: text_scale must be 1..8");
}

std::array<std::uint8_t, 3> ConfusionColor(double fraction) {
  const double t = std::min(1.0, std::max(0.0, fraction));
  return {Lerp(255, 8, t), Lerp(255, 48, t), Lerp(255, 107, t)};
}

mocap::Image RenderConfusion(const ClassificationReport& report,
                             const std::vector<std::string>& names, const PlotOptions& options) {
  options.Validate();
  const int classes = static_cast<int>(report.confusion.rows());
  if (classes < 1 || report.confusion.cols() != classes) {
    throw mocap::UsageError("confusion plot: the matrix is not square or is empty");
  }
  if (static_cast<int>(names.size()) != classes) {
    throw mocap::UsageError("confusion plot: " + std::to_string(names.size()) + " names for " +
                            std::to_string(classes) + " classes");
  }
  const int s = options.text_scale, cell = options.cell, margin = 8;
  int label = 0;
  for (const auto& n : names) label = std::max(label, TextWidth(n, s));
  const std::string caption = "rows: true class, columns: predicted (% of row)";
  const int small = std::max(1, s - 1);
  const int top = margin + (options.title.empty() ? 0 : Canvas::kLineAdvance * s) +
                  Canvas::kLineAdvance * small;
  const int left = margin + label + 6;
  const int grid = classes * cell;
  const int width = std::max(left + grid + margin, margin + TextWidth(caption, small) + margin);
  Canvas canvas(std::max(width, margin + TextWidth(options.title, s) + margin),
                top + grid + 6 + label + margin);
  if (!options.title.empty()) canvas.Text(margin, margin, options.title, s, kBlack);
  canvas.Text(margin, top - Canvas::kLineAdvance * small, caption, small, kBlack);
  for (int t = 0; t < classes; ++t) {
    const Eigen::Index support = report.confusion.row(t).sum();
    for (int p = 0; p < classes; ++p) {
      const int x = left + p * cell, y = top + t * cell;
      std::string text = "-";
      Rgb color{235, 235, 235}, ink = kBlack;
      if (support > 0) {
        const double f = static_cast<double>(report.confusion(t, p)) / static_cast<double>(support);
        const auto c = ConfusionColor(f);
        color = {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
        if (f > 0.5) ink = kWhite;
        text = Percent(f);
      }
      canvas.Rect(x, y, x + cell, y + cell, color);
      int ts = s;
      while (ts > 1 && TextWidth(text, ts) > cell - 4) --ts;
      canvas.Text(x + (cell - TextWidth(text, ts)) / 2, y + (cell - 7 * ts) / 2, text, ts, ink);
    }
    const int w = TextWidth(names[static_cast<std::size_t>(t)], s);
    canvas.Text(left - 6 - w, top + t * cell + (cell - 7 * s) / 2,
                names[static_cast<std::size_t>(t)], s, kBlack);
    canvas.Text(left + t * cell + (cell - Canvas::kTextHeight * s) / 2, top + grid + 6,
                names[static_cast<std::size_t>(t)], s, kBlack, /*vertical=*/true);
  }
  for (int k = 0; k <= classes; ++k) {  // cell borders
    canvas.Rect(left + k * cell, top, left + k * cell + 1, top + grid, kGrid);
    canvas.Rect(left, top + k * cell, left + grid + 1, top + k * cell + 1, kGrid);
  }
  return canvas.Take();
}

void WriteConfusionPng(const std::string& path, const ClassificationReport& report,
                       const std::vector<std::string>& names, const PlotOptions& options) {
  mocap::WritePng(path, RenderConfusion(report, names, options));
}

mocap::Image RenderBarChart(const std::vector<std::string>& categories,
                            const std::vector<BarSeries>& series, const PlotOptions& options) {
  options.Validate();
  const int nk = static_cast<int>(categories.size()), ns = static_cast<int>(series.size());
  if (nk < 1 || ns < 1) throw mocap::UsageError("bar chart: no categories or no series");
  if (ns > static_cast<int>(sizeof(kPalette) / sizeof(kPalette[0]))) {
    throw mocap::UsageError("bar chart: at most 6 series");
  }
  for (const auto& one : series) {
    if (static_cast<int>(one.values.size()) != nk) {
      throw mocap::UsageError("bar chart: series '" + one.name + "' has " +
                              std::to_string(one.values.size()) + " values for " +
                              std::to_string(nk) + " categories");
    }
  }
  const int s = options.text_scale, bar = options.bar, height = options.height, margin = 8;
  int label = 0;
  for (const auto& c : categories) label = std::max(label, TextWidth(c, s));
  int legend = 0;
  for (const auto& one : series) legend += 10 * s + 4 + TextWidth(one.name, s) + 12;
  const int group = ns * bar + bar;
  const int left = margin + TextWidth("1.0", s) + 6;
  const int top = margin + (options.title.empty() ? 0 : Canvas::kLineAdvance * s) +
                  Canvas::kLineAdvance * s + Canvas::kLineAdvance;
  const int plot_width = nk * group + bar;
  const int width = std::max({left + plot_width + margin, margin + legend + margin,
                              margin + TextWidth(options.title, s) + margin});
  Canvas canvas(width, top + height + 6 + label + margin);
  int y = margin;
  if (!options.title.empty()) {
    canvas.Text(margin, y, options.title, s, kBlack);
    y += Canvas::kLineAdvance * s;
  }
  int x = margin;
  for (int j = 0; j < ns; ++j) {
    canvas.Rect(x, y, x + 8 * s, y + 7 * s, kPalette[j]);
    x += 10 * s + 4;
    canvas.Text(x, y, series[static_cast<std::size_t>(j)].name, s, kBlack);
    x += TextWidth(series[static_cast<std::size_t>(j)].name, s) + 12;
  }
  const int base = top + height;
  for (int g = 0; g <= 5; ++g) {  // grid every 0.2
    const int gy = base - static_cast<int>(std::lround(height * g / 5.0));
    canvas.Rect(left, gy, left + plot_width, gy + 1, g == 0 ? kBlack : kGrid);
    const std::string tick = g == 5 ? "1.0" : "0." + std::to_string(2 * g);
    canvas.Text(left - 6 - TextWidth(tick, s), gy - 7 * s / 2, tick, s, kBlack);
  }
  for (int k = 0; k < nk; ++k) {
    const int gx = left + bar / 2 + k * group;
    for (int j = 0; j < ns; ++j) {
      const double v = series[static_cast<std::size_t>(j)].values[static_cast<std::size_t>(k)];
      if (std::isnan(v)) continue;
      const int h = static_cast<int>(std::lround(height * std::min(1.0, std::max(0.0, v))));
      const int bx = gx + j * bar;
      canvas.Rect(bx, base - h, bx + bar - 1, base, kPalette[j]);
      const std::string text = Percent(v);
      canvas.Text(bx + (bar - 1 - TextWidth(text, 1)) / 2, base - h - 9, text, 1, kBlack);
    }
    canvas.Text(gx + (ns * bar - Canvas::kTextHeight * s) / 2, base + 6,
                categories[static_cast<std::size_t>(k)], s, kBlack, /*vertical=*/true);
  }
  return canvas.Take();
}

void WriteBarChartPng(const std::string& path, const std::vector<std::string>& categories,
                      const std::vector<BarSeries>& series, const PlotOptions& options) {
  mocap::WritePng(path, RenderBarChart(categories, series, options));
}

namespace {

// "1e-2", "0.1", "1", "10", "1e3": a decade's label.
std::string Decade(int d) {
  if (d == -1) return "0.1";
  if (d == 0) return "1";
  if (d == 1) return "10";
  return "1e" + std::to_string(d);
}

std::string StepLabel(double x) {
  char buf[32];
  if (x >= 10000)
    std::snprintf(buf, sizeof buf, "%.0fk", x / 1000);
  else
    std::snprintf(buf, sizeof buf, "%.0f", x);
  return buf;
}

}  // namespace

void WriteLossPng(const std::string& path, const std::vector<Curve>& curves, int width,
                  int height) {
  Canvas im(width, height);
  const int left = 60, right = width - 20, top = 34, bottom = height - 44;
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
  im.Text(left, 8, "Training losses (log scale) against optimizer steps", 2, kBlack);
  for (double d = ymin; d <= ymax + 1e-9; d += 1) {
    const int y = static_cast<int>(std::lround(py(d)));
    im.Line(left, y, right, y, 0.5, kGrid);
    const std::string label = Decade(static_cast<int>(d));
    im.Text(left - 6 - TextWidth(label, 1), y - 3, label, 1, kBlack);
  }
  for (int k = 0; k <= 4; ++k) {
    const double x = xmax * k / 4;
    const std::string label = StepLabel(x);
    im.Line(px(x), bottom, px(x), bottom + 4, 0.5, kBlack);
    im.Text(static_cast<int>(px(x)) - TextWidth(label, 1) / 2, bottom + 8, label, 1, kBlack);
  }
  im.Text((left + right) / 2 - TextWidth("step", 1) / 2, bottom + 22, "step", 1, kBlack);
  im.Text(8, (top + bottom) / 2 - 20, "loss", 1, kBlack, true);
  im.Line(left, top, left, bottom, 1.0, kBlack);
  im.Line(left, bottom, right, bottom, 1.0, kBlack);
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const auto& c = curves[k];
    const Rgb colour{static_cast<double>(c.r), static_cast<double>(c.g), static_cast<double>(c.b)};
    bool have = false;
    double lx = 0, ly = 0;
    for (std::size_t i = 0; i < c.y.size(); ++i) {
      if (!(c.y[i] > 0) || !std::isfinite(c.y[i])) continue;
      const double x = px(c.x[i]), y = py(std::log10(c.y[i]));
      if (have) im.Line(lx, ly, x, y, 1.0, colour);
      if (c.y.size() < 200) {
        const int cx = static_cast<int>(x), cy = static_cast<int>(y);
        im.Rect(cx - 2, cy - 2, cx + 3, cy + 3, colour);
      }
      lx = x, ly = y, have = true;
    }
    // The key, top right: a square in the curve's colour and its name.
    const int ky = top + 5 + static_cast<int>(k) * 16;
    const int kw = TextWidth(c.name, 1);
    im.Rect(right - kw - 26, ky, right - kw - 14, ky + 12, colour);
    im.Text(right - kw - 8, ky + 2, c.name, 1, kBlack);
  }
  mocap::WritePng(path, im.Take());
}

}  // namespace style
