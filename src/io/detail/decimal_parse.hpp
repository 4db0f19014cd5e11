#pragma once

// A drop-in for std::from_chars(first, last, double&) that is faster on the short decimals mesh files are made of.
//
// Clinger's fast path: a decimal d₁…dₙ × 10^e whose digits form an integer w ≤ 2^53 and whose exponent is within
// ±22 has w and 10^|e| exactly representable as doubles, so one IEEE multiplication (or division) rounds the exact
// value correctly: the same double std::from_chars returns. Every other input (more digits, larger exponents, inf,
// nan, malformed text) goes to std::from_chars itself, so the result, the end pointer and the error code are those
// of std::from_chars on every input (tests/unit/io/test_decimal_parse.cpp compares them on millions of strings).
// Assumes the default rounding mode, as std::from_chars' own fast paths do.

#include <bit>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <system_error>

namespace meshlod::io_detail {

/// Reads the run of decimal digits at `p`, at most 8 of them, into `value`; returns its length (0 when `p` is not at
/// a digit). Eight bytes at once where eight remain (SWAR: a digit mask, then the digits combined pairwise).
inline int digit_run(const char* p, const char* last, std::uint64_t& value) {
  if (last - p >= 8) {
    std::uint64_t x;
    std::memcpy(&x, p, 8);
    constexpr std::uint64_t kHigh = 0x8080808080808080, kLow7 = 0x7f7f7f7f7f7f7f7f;
    // Per byte b (no carry crosses a byte): high bit of t when (b & 0x7f) >= '0', of u when (b & 0x7f) > '9'.
    const std::uint64_t t = (x | kHigh) - 0x3030303030303030;
    const std::uint64_t u = (x & kLow7) + 0x4646464646464646;
    const std::uint64_t not_digit = ~(~x & t & ~u) & kHigh;
    const int n = not_digit == 0 ? 8 : std::countr_zero(not_digit) / 8;
    if (n == 0) return 0;
    // The first character is the lowest byte: shift the n digits to the top, zeros (leading digits) below.
    std::uint64_t d = (x - 0x3030303030303030) << (8 * (8 - n));
    d = d * 10 + (d >> 8);
    d = (((d & 0x000000FF000000FF) * (100 + (1000000ULL << 32))) +
         (((d >> 16) & 0x000000FF000000FF) * (1 + (10000ULL << 32)))) >>
        32;
    value = d;
    return n;
  }
  std::uint64_t v = 0;
  int n = 0;
  while (p + n != last && n < 8 && static_cast<unsigned char>(p[n] - '0') < 10) v = 10 * v + static_cast<unsigned>(p[n++] - '0');
  value = v;
  return n;
}

inline std::from_chars_result parse_decimal(const char* first, const char* last, double& value) {
  static constexpr double kPowersOf10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                           1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  static constexpr std::uint64_t kIntegerPowers[] = {1, 10, 100, 1000, 10000, 100000, 1000000, 10000000, 100000000};
  constexpr std::uint64_t kMaxExact = std::uint64_t{1} << 53;
  constexpr int kMaxDigits = 19;  // 19 decimal digits cannot overflow 64 bits

  const char* p = first;
  const bool negative = p != last && *p == '-';
  if (negative) ++p;
  std::uint64_t w = 0;
  int digits = 0;
  // Appends the digits at p to w; false when there are too many for the fast path.
  const auto read_digits = [&] {
    while (true) {
      std::uint64_t chunk = 0;
      const int n = digit_run(p, last, chunk);
      if (digits + n > kMaxDigits) return false;
      w = w * kIntegerPowers[n] + chunk;
      digits += n;
      p += n;
      if (n < 8) return true;
    }
  };
  const char* integer_start = p;
  if (!read_digits()) return std::from_chars(first, last, value);
  const bool has_integer = p != integer_start;
  int exponent = 0;
  bool has_fraction = false;
  if (p != last && *p == '.') {
    ++p;
    const char* fraction_start = p;
    if (!read_digits()) return std::from_chars(first, last, value);
    has_fraction = p != fraction_start;
    exponent = -static_cast<int>(p - fraction_start);
  }
  if ((!has_integer && !has_fraction) || w > kMaxExact) return std::from_chars(first, last, value);
  if (p != last && (*p == 'e' || *p == 'E')) {
    const char* q = p + 1;
    const bool negative_exponent = q != last && *q == '-';
    if (q != last && (*q == '-' || *q == '+')) ++q;
    int e = 0;
    const char* exponent_start = q;
    const auto digit = [](char c) { return static_cast<unsigned>(static_cast<unsigned char>(c) - '0'); };
    while (q != last && digit(*q) < 10 && q - exponent_start < 3) e = 10 * e + static_cast<int>(digit(*q++));
    // No exponent digits (from_chars then stops before the 'e'), or too many: the general parser decides.
    if (q == exponent_start || (q != last && digit(*q) < 10)) return std::from_chars(first, last, value);
    exponent += negative_exponent ? -e : e;
    p = q;
  }
  if (exponent < -22 || exponent > 22) return std::from_chars(first, last, value);
  double result = static_cast<double>(w);
  result = exponent < 0 ? result / kPowersOf10[-exponent] : result * kPowersOf10[exponent];
  value = negative ? -result : result;
  return {p, std::errc{}};
}

}  // namespace meshlod::io_detail
