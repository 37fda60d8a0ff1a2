// Balanced epochs (style::BalancedOrder, `mocap train --balance cells`): each (content, style)
// cell's share of an epoch, worked out by hand, and the option's checks and round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "meta.h"
#include "mocap/error.h"
#include "style/data.h"
#include "style/options.h"

namespace {

// Cells of 100, 10 and 1 windows (contents 0, 1, 2; style 0), in mixed order.
void ThreeCells(std::vector<std::int32_t>* content, std::vector<std::int32_t>* style) {
  for (int i = 0; i < 111; ++i) {
    content->push_back(i == 50 ? 2 : (i % 11 == 3 ? 1 : 0));
    style->push_back(0);
  }
}

TEST(Balance, SharesWorkedOutByHand) {
  std::vector<std::int32_t> content, style;
  ThreeCells(&content, &style);
  ASSERT_EQ(std::count(content.begin(), content.end(), 1), 10);
  ASSERT_EQ(std::count(content.begin(), content.end(), 2), 1);
  // 111 rows, 3 cells: 37 each. The 1-window cell takes at most 4 (max_repeat 4); the other
  // two share 107: 53.5 each, more than the 10-window cell's 40; so 40, and the big cell the
  // remaining 67 (fewer than its 100 windows: no repeats).
  const auto order = style::BalancedOrder(7, 0, content, style);
  ASSERT_EQ(order.size(), 111u);
  std::map<std::int64_t, int> times;
  std::map<int, int> per_cell;
  for (auto r : order) {
    ASSERT_GE(r, 0);
    ASSERT_LT(r, 111);
    ++times[r];
    ++per_cell[content[static_cast<std::size_t>(r)]];
  }
  EXPECT_EQ(per_cell[0], 67);
  EXPECT_EQ(per_cell[1], 40);
  EXPECT_EQ(per_cell[2], 4);
  for (const auto& [r, n] : times) {
    const int cell = content[static_cast<std::size_t>(r)];
    if (cell == 0) {
      EXPECT_EQ(n, 1) << "a common cell's window came twice";
    } else if (cell == 1) {
      EXPECT_EQ(n, 4) << "a rare cell's windows come in turns";
    }
  }
  // A different subset of the big cell in another epoch; the same order for the same epoch.
  EXPECT_EQ(style::BalancedOrder(7, 0, content, style), order);
  const auto next = style::BalancedOrder(7, 1, content, style);
  EXPECT_NE(next, order);
  std::set<std::int64_t> a, b;
  for (auto r : order)
    if (content[static_cast<std::size_t>(r)] == 0) a.insert(r);
  for (auto r : next)
    if (content[static_cast<std::size_t>(r)] == 0) b.insert(r);
  EXPECT_NE(a, b);
}

TEST(Balance, EqualCellsAndUnknownLabels) {
  // Two styles of one content, 30 and 10 windows, and 20 unlabelled: 60 rows, 20 a cell.
  // max_repeat 1 caps each cell at its own windows: 10 and 20 (at the equal share of 20), so
  // the largest takes the remaining 30.
  std::vector<std::int32_t> content(60, 0), style(60, 0);
  for (std::size_t i = 30; i < 40; ++i) style[i] = 1;
  for (std::size_t i = 40; i < 60; ++i) content[i] = style[i] = -1;
  std::map<std::pair<int, int>, int> n;
  for (auto r : style::BalancedOrder(3, 0, content, style))
    ++n[{content[static_cast<std::size_t>(r)], style[static_cast<std::size_t>(r)]}];
  EXPECT_EQ((n[{0, 0}]), 20);
  EXPECT_EQ((n[{0, 1}]), 20);
  EXPECT_EQ((n[{-1, -1}]), 20);
  n.clear();
  for (auto r : style::BalancedOrder(3, 0, content, style, 1.0))
    ++n[{content[static_cast<std::size_t>(r)], style[static_cast<std::size_t>(r)]}];
  EXPECT_EQ((n[{0, 1}]), 10);
  EXPECT_EQ((n[{-1, -1}]), 20);
  EXPECT_EQ((n[{0, 0}]), 30);
  EXPECT_THROW(style::BalancedOrder(3, 0, content, {0, 1}), mocap::UsageError);
  EXPECT_THROW(style::BalancedOrder(3, 0, content, style, 0.5), mocap::UsageError);
  EXPECT_TRUE(style::BalancedOrder(3, 0, {}, {}).empty());
}

TEST(Balance, TheOptionIsCheckedAndKeptInTheRun) {
  style::TrainOptions t;
  EXPECT_EQ(t.balance, "none");  // the paper: every window once an epoch
  t.balance = "cells";
  t.Validate();
  t.balance = "styles";
  EXPECT_THROW(t.Validate(), mocap::UsageError);
  style::RunMeta meta;
  meta.train.balance = "cells";
  meta.normalizer.a.assign(70, 0.0f);
  meta.normalizer.b.assign(70, 1.0f);
  EXPECT_EQ(style::RunMetaFromJson(style::ToJson(meta), "test").train.balance, "cells");
}

}  // namespace
