// SplitMix64 (Steele, Lea and Flood 2014): the one small seeded generator of the project (the
// windows' split, the synthesized sample motion, the evaluation's pairings and draws). It is
// tiny, fast and gives the same numbers on every platform and standard library, which
// std::mt19937 with std::uniform_int_distribution does not.
#pragma once

#include <cstdint>

namespace mocap {

// Advances `state` and returns the next 64-bit value.
inline std::uint64_t SplitMix(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() { return SplitMix(state_); }
  // Uniform in [0, n), n > 0, without modulo bias: the lowest 2^64 mod n values are redrawn.
  std::uint64_t Below(std::uint64_t n) {
    const std::uint64_t threshold = (0 - n) % n;
    for (;;) {
      const std::uint64_t x = Next();
      if (x >= threshold) return x % n;
    }
  }
  // Next() % n: slightly biased for large n, kept where files already depend on its draws
  // (the windows' split).
  std::uint64_t Modulo(std::uint64_t n) { return Next() % n; }
  // Uniform in [0, 1), 53 bits.
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  // Uniform in [-1, 1).
  double Symmetric() { return 2.0 * Uniform() - 1.0; }

 private:
  std::uint64_t state_;
};

}  // namespace mocap
