// Order statistics over per-frame values (floor heights, extents, speeds), in place: the
// vector's order is not kept. Private to libmocap.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace mocap::detail {

// The value at rank floor(q * (n - 1)) (q clamped to [0, 1]); n must be > 0.
inline double LowerQuantile(std::vector<double>* v, double q) {
  q = std::clamp(q, 0.0, 1.0);
  const auto k = static_cast<std::size_t>(std::floor(q * static_cast<double>(v->size() - 1)));
  std::nth_element(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(k), v->end());
  return (*v)[k];
}

// The median, the upper one of an even count (rank n / 2); n must be > 0.
inline double UpperMedian(std::vector<double>* v) {
  const auto k = v->size() / 2;
  std::nth_element(v->begin(), v->begin() + static_cast<std::ptrdiff_t>(k), v->end());
  return (*v)[k];
}

}  // namespace mocap::detail
