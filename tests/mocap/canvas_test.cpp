// mocap::Canvas: rectangles, anti-aliased lines, clipping and text extents, pixel by pixel.
#include "mocap/canvas.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <string>

namespace {

std::array<int, 3> Px(const mocap::Canvas& c, int x, int y) {
  const auto* p = &c.image().rgb[(static_cast<std::size_t>(y) * c.width() + x) * 3];
  return {p[0], p[1], p[2]};
}

TEST(Canvas, RectsLinesAndTheClipBox) {
  mocap::Canvas c(20, 10, {250, 250, 247});
  EXPECT_EQ(Px(c, 0, 0), (std::array<int, 3>{250, 250, 247}));
  c.Rect(2, 2, 4, 3, {10, 20, 30});
  EXPECT_EQ(Px(c, 2, 2), (std::array<int, 3>{10, 20, 30}));
  EXPECT_EQ(Px(c, 3, 2), (std::array<int, 3>{10, 20, 30}));
  EXPECT_EQ(Px(c, 4, 2), (std::array<int, 3>{250, 250, 247})) << "x1 is exclusive";
  c.Rect(5, 5, 6, 6, {0, 0, 0}, 0.5);
  EXPECT_EQ(Px(c, 5, 5), (std::array<int, 3>{125, 125, 124})) << "half-way, rounded";
  // A horizontal capsule of radius 1 through pixel centres y = 7.5: full on its row, partial
  // coverage one row away, nothing two rows away.
  c.Line(10, 7.5, 18, 7.5, 1.0, {0, 0, 0});
  EXPECT_EQ(Px(c, 14, 7), (std::array<int, 3>{0, 0, 0}));
  EXPECT_LT(Px(c, 14, 6)[0], 250);
  EXPECT_EQ(Px(c, 14, 4), (std::array<int, 3>{250, 250, 247}));
  c.SetClip(0, 0, 10, 10);
  c.Rect(0, 0, 20, 1, {0, 0, 0});
  EXPECT_EQ(Px(c, 9, 0), (std::array<int, 3>{0, 0, 0}));
  EXPECT_EQ(Px(c, 10, 0), (std::array<int, 3>{250, 250, 247})) << "clipped";
  c.ResetClip();
  c.Rect(-5, -5, 100, 100, {1, 1, 1});  // beyond the canvas: clipped, no crash
  EXPECT_EQ(Px(c, 19, 9), (std::array<int, 3>{1, 1, 1}));
}

TEST(Canvas, TextStaysInsideItsExtent) {
  const std::string text = "Walk 42";
  const int w = static_cast<int>(mocap::Canvas::TextWidth(text, 2));
  EXPECT_GT(w, 2 * 7 * 5) << "about 5 to 7 units a glyph";
  mocap::Canvas c(w + 40, 60);
  c.Text(10, 10, text, 2, {0, 0, 0});
  int x0 = 1 << 20, x1 = -1, y0 = 1 << 20, y1 = -1;
  for (int y = 0; y < c.height(); ++y)
    for (int x = 0; x < c.width(); ++x)
      if (Px(c, x, y)[0] == 0) {
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
  ASSERT_GE(x1, 0) << "something was drawn";
  EXPECT_GE(x0, 10);
  EXPECT_LE(x1, 10 + w);
  EXPECT_GE(y0, 10);
  EXPECT_LE(y1, 10 + mocap::Canvas::kTextHeight * 2);
  // Turned to read downwards, the same text spans its width vertically.
  mocap::Canvas v(60, w + 40);
  v.Text(10, 10, text, 2, {0, 0, 0}, true);
  int vy1 = -1;
  for (int y = 0; y < v.height(); ++y)
    for (int x = 0; x < v.width(); ++x)
      if (Px(v, x, y)[0] == 0) vy1 = std::max(vy1, y);
  EXPECT_GT(vy1, 10 + w / 2);
  EXPECT_LE(vy1, 10 + w);
  EXPECT_EQ(mocap::Canvas::TextWidth("a\x01", 1), mocap::Canvas::TextWidth("a?", 1))
      << "control bytes drawn as '?'";
}

}  // namespace
