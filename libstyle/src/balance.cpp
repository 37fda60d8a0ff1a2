// The row order of an epoch that balances (content, style) cells (style/data.h).
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "mocap/error.h"
#include "style/data.h"

namespace style {

std::vector<std::int64_t> BalancedOrder(std::uint64_t seed, int epoch,
                                        const std::vector<std::int32_t>& content,
                                        const std::vector<std::int32_t>& style, double max_repeat) {
  if (content.size() != style.size())
    throw mocap::UsageError("BalancedOrder: content and style labels differ in length");
  if (!(max_repeat >= 1)) throw mocap::UsageError("BalancedOrder: max_repeat must be >= 1");
  const auto n = static_cast<std::int64_t>(content.size());
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<std::int64_t>> by_cell;
  for (std::int64_t i = 0; i < n; ++i)
    by_cell[{content[static_cast<std::size_t>(i)], style[static_cast<std::size_t>(i)]}].push_back(
        i);
  std::vector<std::vector<std::int64_t>> cells;
  for (auto& kv : by_cell) cells.push_back(std::move(kv.second));
  const std::size_t k = cells.size();

  // Equal shares, a cell's capped at max_repeat x its windows; the rest shared again.
  std::vector<double> share(k, 0.0);
  std::vector<bool> open(k, true);
  double left = static_cast<double>(n);
  std::size_t open_count = k;
  while (open_count > 0) {
    const double equal = left / static_cast<double>(open_count);
    bool capped = false;
    for (std::size_t c = 0; c < k; ++c) {
      const double cap = max_repeat * static_cast<double>(cells[c].size());
      if (open[c] && cap <= equal) {
        share[c] = cap;
        left -= cap;
        open[c] = false;
        --open_count;
        capped = true;
      }
    }
    if (capped) continue;
    for (std::size_t c = 0; c < k; ++c)
      if (open[c]) share[c] = equal;
    break;
  }
  // Whole rows by largest remainder, so that the epoch has exactly n.
  std::vector<std::int64_t> count(k);
  std::int64_t total = 0;
  for (std::size_t c = 0; c < k; ++c) total += count[c] = static_cast<std::int64_t>(share[c]);
  std::vector<std::size_t> by_remainder(k);
  for (std::size_t c = 0; c < k; ++c) by_remainder[c] = c;
  std::stable_sort(by_remainder.begin(), by_remainder.end(), [&](std::size_t a, std::size_t b) {
    return share[a] - std::floor(share[a]) > share[b] - std::floor(share[b]);
  });
  for (std::size_t i = 0; total < n; i = (i + 1) % k, ++total) ++count[by_remainder[i]];

  std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ull + static_cast<std::uint64_t>(epoch) * 0x9E37ull +
                      0x5A17ull);
  auto shuffle = [&rng](std::vector<std::int64_t>* v) {
    for (std::size_t i = v->size(); i > 1; --i) {
      std::uniform_int_distribution<std::size_t> d(0, i - 1);
      std::swap((*v)[i - 1], (*v)[d(rng)]);
    }
  };
  std::vector<std::int64_t> order;
  order.reserve(static_cast<std::size_t>(n));
  for (std::size_t c = 0; c < k; ++c) {
    std::vector<std::int64_t> turn = cells[c];
    for (std::int64_t taken = 0; taken < count[c];) {
      shuffle(&turn);
      const std::int64_t m = std::min<std::int64_t>(count[c] - taken, turn.size());
      order.insert(order.end(), turn.begin(), turn.begin() + m);
      taken += m;
    }
  }
  shuffle(&order);
  return order;
}

}  // namespace style
