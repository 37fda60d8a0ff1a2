// Feet on the ground on another skeleton (feet_level.h).
#include "detail/feet_level.h"

#include <algorithm>
#include <utility>

namespace mocap::detail {

std::vector<char> PlantedFrames(const WorldPose& cw, double frame_time, int ankle, int toe,
                                const ContactOptions& th) {
  const int nf = cw.num_frames;
  std::vector<char> planted(static_cast<std::size_t>(std::max(0, nf)), 0);
  for (int f = 0; f < nf; ++f) {
    const int f0 = std::max(0, f - 1), f1 = std::min(nf - 1, f + 1);
    for (const auto& [j, h] : {std::pair{ankle, th.foot_height}, std::pair{toe, th.toes_height}}) {
      if (j < 0 || f1 == f0) continue;
      const double speed =
          (cw.position(f1, j) - cw.position(f0, j)).norm() / ((f1 - f0) * frame_time);
      if (cw.position(f, j).y() < h && speed < th.max_speed) planted[f] = 1;
    }
  }
  return planted;
}

std::vector<double> CarryAndSmooth(std::vector<double> shift, const std::vector<char>& known) {
  const int nf = static_cast<int>(shift.size());
  int last = -1;
  for (int f = 0; f <= nf; ++f) {
    if (f < nf && !known[f]) continue;
    if (f == nf && last < 0) return std::vector<double>(shift.size(), 0.0);
    const double a = last >= 0 ? shift[last] : shift[f];
    const double b = f < nf ? shift[f] : a;
    for (int g = last + 1; g < f; ++g)
      shift[g] = last < 0 ? b : a + (b - a) * (g - last) / static_cast<double>(f - last);
    last = f;
  }
  std::vector<double> smooth(shift.size());
  for (int f = 0; f < nf; ++f) {
    double s = 0;
    int n = 0;
    for (int g = std::max(0, f - 2); g <= std::min(nf - 1, f + 2); ++g, ++n) s += shift[g];
    smooth[f] = s / n;
  }
  return smooth;
}

}  // namespace mocap::detail
