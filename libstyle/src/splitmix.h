// SplitMix64 (Steele, Lea and Flood 2014): the one small seeded generator of libstyle's
// evaluation (pairings, style draws), so that the same seed gives the same draws everywhere.
#pragma once

#include <cstdint>

namespace style {

// Advances `state` and returns the next 64-bit value.
inline std::uint64_t SplitMix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace style
