// Hot-path helpers of the BVH reader: a decimal fast path for the numbers exporters write, and
// sine/cosine of half an angle given in degrees.
//
// ParseSimpleDecimal handles [-]digits[.digits] with at most 19 digits whose value m fits in
// 2^53 and at most 22 decimals: then m / 10^k of two exact doubles is correctly rounded by
// IEEE division (Clinger's fast path), so the result is bit-identical to fast_float's (which is
// correctly rounded for every input). Anything else (exponents, long mantissas, junk) returns
// nullptr and the caller falls back to fast_float::from_chars.
#pragma once

#include <cmath>
#include <cstdint>

namespace mocap::detail {

inline const char* ParseSimpleDecimal(const char* p, const char* end, double* out) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                      1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* q = p;
  bool negative = false;
  if (q < end && *q == '-') {
    negative = true;
    ++q;
  }
  std::uint64_t m = 0;
  const char* digits_start = q;
  while (q < end && static_cast<unsigned>(*q - '0') < 10u) {
    m = m * 10 + static_cast<unsigned>(*q - '0');
    ++q;
  }
  int int_digits = static_cast<int>(q - digits_start);
  int frac_digits = 0;
  if (q < end && *q == '.') {
    ++q;
    const char* frac_start = q;
    while (q < end && static_cast<unsigned>(*q - '0') < 10u) {
      m = m * 10 + static_cast<unsigned>(*q - '0');
      ++q;
    }
    frac_digits = static_cast<int>(q - frac_start);
  }
  const int digits = int_digits + frac_digits;
  if (digits == 0 || digits > 19 || frac_digits > 22) return nullptr;
  if (q < end && (*q == 'e' || *q == 'E')) return nullptr;
  if (m > (std::uint64_t{1} << 53)) return nullptr;
  double v = static_cast<double>(m);
  if (frac_digits) v /= kPow10[frac_digits];
  *out = negative ? -v : v;
  return q;
}

// sin and cos of (degrees / 2) in radians, accurate to a few ulp. The half angle is reduced
// by quarter turns exactly in degrees (k * 90 and the difference are exact doubles below
// 2^46), then Taylor polynomials on |r| <= pi/4 (truncation below 1e-19).
inline void SinCosHalfDeg(double degrees, double* s, double* c) {
  const double hd = degrees * 0.5;
  if (!(std::abs(hd) < 1e13)) {
    const double r = hd * (3.14159265358979323846 / 180.0);
    *s = std::sin(r);
    *c = std::cos(r);
    return;
  }
  const double k = std::nearbyint(hd * (1.0 / 90.0));
  const double r = (hd - k * 90.0) * (3.14159265358979323846 / 180.0);
  const double r2 = r * r;
  // sin r = r (1 - r2/3! + r2^2/5! - ... - r2^8/17!)
  double ps = -1.0 / 355687428096000.0;  // -1/17!
  ps = ps * r2 + 1.0 / 1307674368000.0;
  ps = ps * r2 - 1.0 / 6227020800.0;
  ps = ps * r2 + 1.0 / 39916800.0;
  ps = ps * r2 - 1.0 / 362880.0;
  ps = ps * r2 + 1.0 / 5040.0;
  ps = ps * r2 - 1.0 / 120.0;
  ps = ps * r2 + 1.0 / 6.0;
  const double sr = r - r * r2 * ps;
  // cos r = 1 - r2/2! + ... + r2^9/18!
  double pc = 1.0 / 6402373705728000.0;  // 1/18!
  pc = pc * r2 - 1.0 / 20922789888000.0;
  pc = pc * r2 + 1.0 / 87178291200.0;
  pc = pc * r2 - 1.0 / 479001600.0;
  pc = pc * r2 + 1.0 / 3628800.0;
  pc = pc * r2 - 1.0 / 40320.0;
  pc = pc * r2 + 1.0 / 720.0;
  pc = pc * r2 - 1.0 / 24.0;
  pc = pc * r2 + 0.5;
  const double cr = 1.0 - r2 * pc;
  switch (static_cast<std::int64_t>(k) & 3) {
    case 0:
      *s = sr;
      *c = cr;
      break;
    case 1:
      *s = cr;
      *c = -sr;
      break;
    case 2:
      *s = -sr;
      *c = -cr;
      break;
    default:
      *s = -cr;
      *c = sr;
      break;
  }
}

}  // namespace mocap::detail
