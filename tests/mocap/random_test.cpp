// mocap::SplitMix64 against the published reference sequence, and its bounded draws.
#include "mocap/random.h"

#include <gtest/gtest.h>

#include <vector>

namespace {

// The first five outputs for seed 1234567, as listed by the Rosetta Code task
// "Pseudo-random numbers/Splitmix64" (computed there from Vigna's reference C code).
TEST(SplitMix64, MatchesTheReferenceSequence) {
  mocap::SplitMix64 r(1234567);
  const std::vector<std::uint64_t> want = {6457827717110365317ull, 3203168211198807973ull,
                                           9817491932198370423ull, 4593380528125082431ull,
                                           16408922859458223821ull};
  for (std::uint64_t w : want) EXPECT_EQ(r.Next(), w);
  std::uint64_t state = 1234567;
  EXPECT_EQ(mocap::SplitMix(state), want[0]);
  EXPECT_EQ(mocap::SplitMix(state), want[1]);
}

// The same task's check of the float draws: 100,000 draws of floor(5 * Uniform()) from seed
// 987654321 fall 20,027 / 19,892 / 20,073 / 19,978 / 20,030 into the five bins.
TEST(SplitMix64, UniformDrawsMatchTheReferenceCounts) {
  mocap::SplitMix64 r(987654321);
  std::vector<int> bins(5, 0);
  for (int i = 0; i < 100000; ++i) ++bins[static_cast<int>(5 * r.Uniform())];
  EXPECT_EQ(bins, (std::vector<int>{20027, 19892, 20073, 19978, 20030}));
}

TEST(SplitMix64, BoundedDrawsStayInRange) {
  mocap::SplitMix64 r(3);
  std::vector<int> seen(7, 0);
  for (int i = 0; i < 7000; ++i) {
    const auto b = r.Below(7);
    ASSERT_LT(b, 7u);
    ++seen[b];
    const double s = r.Symmetric();
    ASSERT_GE(s, -1.0);
    ASSERT_LT(s, 1.0);
  }
  for (int c : seen) EXPECT_GT(c, 850) << "every value drawn about 1,000 times";
  EXPECT_EQ(mocap::SplitMix64(5).Modulo(10), mocap::SplitMix64(5).Next() % 10);
}

}  // namespace
