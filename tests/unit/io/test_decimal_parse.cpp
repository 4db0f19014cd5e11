// parse_decimal must be std::from_chars for doubles on every input: same value (bit for bit, -0 included), same end
// pointer, same error code, and the value left alone on an error.
#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "io/detail/decimal_parse.hpp"
#include "skip_under_sanitizers.hpp"

namespace meshlod::test {
namespace {

#ifdef MESHLOD_TEST_SANITIZED
constexpr int kScale = 10;  // a tenth of the strings under the sanitizers: the release build runs them all
#else
constexpr int kScale = 1;
#endif

/// Returns an empty string when both parsers agree, else what differs.
std::string disagreement(const std::string& text) {
  const char* first = text.data();
  const char* last = first + text.size();
  constexpr double kUntouched = 12345.678;
  double expected = kUntouched, got = kUntouched;
  const auto want = std::from_chars(first, last, expected);
  const auto have = io_detail::parse_decimal(first, last, got);
  if (want.ec != have.ec) return "error code differs";
  if (want.ptr != have.ptr) {
    return "end differs: " + std::to_string(want.ptr - first) + " vs " + std::to_string(have.ptr - first);
  }
  if (std::bit_cast<std::uint64_t>(expected) != std::bit_cast<std::uint64_t>(got)) {
    char a[32], b[32];
    *std::to_chars(a, a + 31, expected).ptr = '\0';
    *std::to_chars(b, b + 31, got).ptr = '\0';
    return std::string("value differs: ") + a + " vs " + b;
  }
  return {};
}

TEST(DecimalParse, EdgeCasesEqualFromChars) {
  const std::vector<std::string> cases = {
      "", "-", "+", ".", "-.", "e", "e5", ".e5", "-e5", "0", "-0", "0.0", "-0.0", "00", "007", "0.", "-0.", ".5", "-.5",
      "5.", "1.e5", "1e", "1e+", "1e-", "1E5", "1e+5", "1e-5", "1e05", "1e005", "1e0005", "1e22", "1e23", "1e-22",
      "1e-23", "9e22", "9e-22", "1.5e22", "1.5e-22", "0.000000000000000000001", "123456789012345678",
      "1234567890123456789", "12345678901234567890", "9007199254740992", "9007199254740993", "9007199254740994",
      "900719925474099.3", "0.1", "0.2", "0.3", "2.2250738585072014e-308", "4.9e-324", "1.7976931348623157e308",
      "1e309", "-1e309", "1e-400", "inf", "-inf", "infinity", "nan", "-nan", "nan(1)", "0x1p3", "1x", "1.5.5", "1..5",
      "1 2", "1\n", "1/2", "1#", "1\\", "--1", "-+1", "+1", "0.525731112", "-0.850650808", "0.999999999999999999999",
      "3.141592653589793238", "1e-0", "1e+0", "12e-1", "1.000000000000000000005", "0.0000000001", "100000000000000000000",
      "1e2x", "1e2.5", "1.5e", "1.5E-", " 1", "\t1", "\xff", "1e99999999999", "4503599627370497.5",
  };
  for (const std::string& text : cases) EXPECT_EQ(disagreement(text), "") << "'" << text << "'";
}

/// Random decimals of the shapes mesh files hold (and of many they do not), with random suffixes.
std::string random_decimal(std::mt19937_64& rng) {
  std::uniform_int_distribution<int> pick(0, 99);
  const auto digits = [&](int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += static_cast<char>('0' + pick(rng) % 10);
    return s;
  };
  std::string s;
  if (pick(rng) < 40) s += '-';
  if (pick(rng) < 3) s += '+';
  s += digits(pick(rng) % 12);
  if (pick(rng) < 80) {
    s += '.';
    s += digits(pick(rng) < 90 ? pick(rng) % 12 : pick(rng) % 25);
  }
  if (pick(rng) < 25) {
    s += pick(rng) < 50 ? 'e' : 'E';
    const int sign = pick(rng);
    if (sign < 30) s += '-';
    if (sign >= 30 && sign < 50) s += '+';
    s += digits(pick(rng) % 5);
  }
  static constexpr const char* kSuffixes[] = {"", " ", "\n", "/", "#", "x", ".", "e", "5", "\r\n", "-1"};
  s += kSuffixes[pick(rng) % 11];
  return s;
}

TEST(DecimalParse, RandomDecimalsEqualFromChars) {
  std::mt19937_64 rng(20261222);
  int failures = 0;
  for (int i = 0; i < 2'000'000 / kScale && failures < 10; ++i) {
    const std::string text = random_decimal(rng);
    const std::string why = disagreement(text);
    if (!why.empty()) {
      ADD_FAILURE() << "'" << text << "': " << why;
      ++failures;
    }
  }
}

/// Every double printed with 1 to 17 significant digits (what writers emit) reads back as from_chars reads it.
TEST(DecimalParse, PrintedDoublesEqualFromChars) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> scale(-30, 30);
  int failures = 0;
  for (int i = 0; i < 500'000 / kScale && failures < 10; ++i) {
    const double x = unit(rng) * std::pow(10.0, scale(rng));
    char buffer[64];
    const int precision = 1 + i % 17;
    const auto format = i % 3 == 0 ? std::chars_format::fixed : std::chars_format::general;
    const auto end = std::to_chars(buffer, buffer + sizeof buffer, x, format, precision).ptr;
    const std::string text(buffer, end);
    const std::string why = disagreement(text);
    if (!why.empty()) {
      ADD_FAILURE() << "'" << text << "': " << why;
      ++failures;
    }
  }
}

}  // namespace
}  // namespace meshlod::test
