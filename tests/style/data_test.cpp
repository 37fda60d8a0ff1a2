// style/data.h: the normalization every model applies, from the manifest's statistics, and the
// two ways a split is opened (memory-mapped or in RAM) giving the same windows.
#include "style/data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "mocap/windows.h"
#include "support/sinusoid_windows.h"
#include "support/test_support.h"

namespace {

TEST(Normalizer, StandardAndMinmaxFromTheManifestAndBack) {
  mocap::NormStats st;
  st.kind = "standard";
  st.a = {1.0, -2.0, 0.0};
  st.b = {2.0, 0.5, 0.0};  // a constant dimension: floored, not a division by zero
  auto n = style::Normalizer::FromStats(st);
  std::vector<float> x = {3.0f, -1.0f, 7.0f};
  const auto orig = x;
  n.Normalize(x.data(), 1);
  EXPECT_FLOAT_EQ(x[0], 1.0f);  // (3 - 1) / 2
  EXPECT_FLOAT_EQ(x[1], 2.0f);  // (-1 + 2) / 0.5
  EXPECT_FLOAT_EQ(x[2], 7e4f);  // 7 / 1e-4
  n.Denormalize(x.data(), 1);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(x[j], orig[j], 1e-5);
  st.kind = "minmax";
  st.a = {0.0, 10.0};
  st.b = {4.0, 20.0};
  n = style::Normalizer::FromStats(st);
  std::vector<float> y = {0.0f, 10.0f, 4.0f, 20.0f, 2.0f, 15.0f};  // 3 frames x 2
  n.Normalize(y.data(), 3);
  EXPECT_EQ(y, (std::vector<float>{0.0f, 0.0f, 1.0f, 1.0f, 0.5f, 0.5f}));  // min 0, max 1
}

TEST(WindowSource, MappedAndInMemoryGiveTheSameWindows) {
  const auto dir = mocap_test::MakeSinusoidWindows("data-source", 9, 4, 0, 0.1);
  const auto d = style::LoadWindows(dir);
  EXPECT_EQ(d.layout, mocap::Layout::Custom);
  EXPECT_EQ(d.dims, mocap_test::kSinusoidD);
  EXPECT_EQ(d.test.count, 0) << "an absent split is empty";
  const auto mapped = style::WindowSource::Open(d, "train", false);
  const auto memory = style::WindowSource::Open(d, "train", true);
  ASSERT_EQ(mapped.count(), 9);
  ASSERT_EQ(memory.count(), 9);
  EXPECT_EQ(mapped.style(), memory.style());
  const std::int64_t idx[] = {8, 0, 3};
  const std::size_t row = static_cast<std::size_t>(d.window) * d.dims;
  std::vector<float> a(3 * row), b(3 * row);
  mapped.Gather(idx, 3, d.normalizer, a.data());
  memory.Gather(idx, 3, d.normalizer, b.data());
  EXPECT_EQ(a, b);
  // And each is window idx[k] of LoadWindows, normalized.
  for (int k = 0; k < 3; ++k)
    for (std::size_t i = 0; i < row; ++i) {
      const int j = static_cast<int>(i % d.dims);
      const float want =
          (d.train.windows[idx[k] * row + i] - d.normalizer.a[j]) / d.normalizer.b[j];
      ASSERT_NEAR(a[k * row + i], want, 1e-5);
    }
  EXPECT_EQ(style::WindowSource::Open(d, "test", false).count(), 0);
}

}  // namespace
