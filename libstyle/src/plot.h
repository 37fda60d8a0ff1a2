// Loss curves as a PNG (private to libstyle; no torch).
#pragma once

#include <string>
#include <vector>

namespace style {

struct Curve {
  std::string name;
  std::vector<double> x, y;  // x: global step; y > 0 (plotted on a log scale)
  unsigned char r = 0, g = 0, b = 0;
};

// Writes a width x height PNG atomically (mocap::WritePng): axes, log-scale y with decade
// grid lines, one polyline per curve, and a colour key of small squares top right (the
// names are in log.csv; the key lists curves in order: train total, train rec, val rec).
void WriteLossPng(const std::string& path, const std::vector<Curve>& curves, int width = 800,
                  int height = 500);

}  // namespace style
