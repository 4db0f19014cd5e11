// orient2d / incircle against exact integer arithmetic. Doubles that are integers times a power of two are
// scaled to integers, so the exact sign is computed with __int128 (orient2d) or a small 256-bit integer
// (incircle), independently of the expansion arithmetic under test.
#include "meshlod/geometry/predicates.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

namespace meshlod {
namespace {

__extension__ using i128 = __int128;
__extension__ using u128 = unsigned __int128;

int sign(double v) { return (v > 0) - (v < 0); }
int sign(i128 v) { return (v > 0) - (v < 0); }

// Signed 256-bit integer, two's complement in four 64-bit limbs: only what incircle needs.
struct I256 {
  std::array<std::uint64_t, 4> w{};

  static I256 from(i128 v) {
    I256 r;
    const auto u = static_cast<u128>(v);
    r.w[0] = static_cast<std::uint64_t>(u);
    r.w[1] = static_cast<std::uint64_t>(u >> 64);
    r.w[2] = r.w[3] = v < 0 ? ~std::uint64_t{0} : 0;
    return r;
  }
  friend I256 operator+(const I256& a, const I256& b) {
    I256 r;
    u128 carry = 0;
    for (int i = 0; i < 4; ++i) {
      const u128 s = static_cast<u128>(a.w[i]) + b.w[i] + carry;
      r.w[i] = static_cast<std::uint64_t>(s);
      carry = s >> 64;
    }
    return r;
  }
  I256 negated() const {
    I256 r;
    for (int i = 0; i < 4; ++i) r.w[i] = ~w[i];
    return r + from(1);
  }
  [[nodiscard]] bool is_negative() const { return (w[3] >> 63) != 0; }
  [[nodiscard]] int signum() const {
    if (is_negative()) return -1;
    return (w[0] | w[1] | w[2] | w[3]) != 0 ? 1 : 0;
  }
  // Product of two 128-bit signed values.
  static I256 mul(i128 a, i128 b) {
    const bool negative = (a < 0) != (b < 0);
    const u128 ua = a < 0 ? -static_cast<u128>(a) : static_cast<u128>(a);
    const u128 ub = b < 0 ? -static_cast<u128>(b) : static_cast<u128>(b);
    const std::uint64_t a0 = static_cast<std::uint64_t>(ua), a1 = static_cast<std::uint64_t>(ua >> 64);
    const std::uint64_t b0 = static_cast<std::uint64_t>(ub), b1 = static_cast<std::uint64_t>(ub >> 64);
    I256 r;
    auto add_at = [&r](u128 v, int limb) {
      u128 carry = v;
      for (int i = limb; i < 4 && carry; ++i) {
        const u128 s = static_cast<u128>(r.w[i]) + static_cast<std::uint64_t>(carry);
        r.w[i] = static_cast<std::uint64_t>(s);
        carry = (carry >> 64) + (s >> 64);
      }
    };
    add_at(static_cast<u128>(a0) * b0, 0);
    add_at(static_cast<u128>(a0) * b1, 1);
    add_at(static_cast<u128>(a1) * b0, 1);
    add_at(static_cast<u128>(a1) * b1, 2);
    return negative ? r.negated() : r;
  }
};

// Exact orient2d of integer points (|coordinates| < 2^62).
int orient_exact_int(const std::array<std::int64_t, 6>& p) {
  const i128 acx = static_cast<i128>(p[0]) - p[4], acy = static_cast<i128>(p[1]) - p[5];
  const i128 bcx = static_cast<i128>(p[2]) - p[4], bcy = static_cast<i128>(p[3]) - p[5];
  return sign(acx * bcy - acy * bcx);
}

// Exact incircle of integer points (|coordinates| < 2^60).
int incircle_exact_int(const std::array<std::int64_t, 8>& p) {
  const i128 adx = static_cast<i128>(p[0]) - p[6], ady = static_cast<i128>(p[1]) - p[7];
  const i128 bdx = static_cast<i128>(p[2]) - p[6], bdy = static_cast<i128>(p[3]) - p[7];
  const i128 cdx = static_cast<i128>(p[4]) - p[6], cdy = static_cast<i128>(p[5]) - p[7];
  const i128 alift = adx * adx + ady * ady, blift = bdx * bdx + bdy * bdy, clift = cdx * cdx + cdy * cdy;
  // The 2x2 minors need up to 2^123: compute them as 256-bit too.
  auto minor = [](i128 x1, i128 y1, i128 x2, i128 y2) { return I256::mul(x1, y2) + I256::mul(y1, x2).negated(); };
  auto times = [](i128 lift, const I256& m) {
    // lift < 2^123 and m < 2^124: split m = hi * 2^64 + lo to keep each partial product within 256 bits.
    const bool negative = m.is_negative();
    const I256 mag = negative ? m.negated() : m;
    const i128 lo = static_cast<i128>(mag.w[0]);
    const i128 mid = static_cast<i128>(mag.w[1]);
    I256 r = I256::mul(lift, lo);
    I256 hi = I256::mul(lift, mid);
    // shift hi left by 64 bits
    hi.w[3] = hi.w[2];
    hi.w[2] = hi.w[1];
    hi.w[1] = hi.w[0];
    hi.w[0] = 0;
    r = r + hi;
    return negative ? r.negated() : r;
  };
  const I256 det = times(alift, minor(bdx, bdy, cdx, cdy)) + times(blift, minor(cdx, cdy, adx, ady)) +
                   times(clift, minor(adx, ady, bdx, bdy));
  return det.signum();
}

Vec2 pt(std::int64_t x, std::int64_t y, int exponent) {
  return {std::ldexp(static_cast<double>(x), exponent), std::ldexp(static_cast<double>(y), exponent)};
}

TEST(Predicates, OrientMatchesExactOnRandomIntegerPoints) {
  std::mt19937_64 rng(1);
  for (int bits : {4, 20, 40, 52}) {
    std::uniform_int_distribution<std::int64_t> coord(-(std::int64_t{1} << bits), std::int64_t{1} << bits);
    for (int i = 0; i < 20000; ++i) {
      std::array<std::int64_t, 6> p;
      for (auto& v : p) v = coord(rng);
      if (i % 3 == 0) {  // collinear on purpose: c = a + k (b - a)
        const std::int64_t k = coord(rng) % 4;
        p[4] = p[0] + k * (p[2] - p[0]);
        p[5] = p[1] + k * (p[3] - p[1]);
        if (std::abs(p[4]) >= (std::int64_t{1} << 53) || std::abs(p[5]) >= (std::int64_t{1} << 53)) continue;
      }
      for (int exponent : {0, -60, 70}) {
        const Vec2 a = pt(p[0], p[1], exponent), b = pt(p[2], p[3], exponent), c = pt(p[4], p[5], exponent);
        ASSERT_EQ(sign(orient2d(a, b, c)), orient_exact_int(p)) << "bits " << bits << " i " << i;
        ASSERT_EQ(sign(orient2d_exact(a, b, c)), orient_exact_int(p));
      }
    }
  }
}

// Shewchuk's classic failure of the naive predicate: a tiny grid of points next to (0.5, 0.5) against the line
// through (12, 12) and (24, 24). The differences with 24 are not representable (non-zero expansion tails).
TEST(Predicates, OrientNearDegenerateGridNearHalf) {
  int naive_wrong = 0;
  for (int i = 0; i < 64; ++i) {
    for (int j = 0; j < 64; ++j) {
      // 0.5 + k * 2^-53 = (2^52 + k) * 2^-53
      const std::array<std::int64_t, 6> p{(std::int64_t{1} << 52) + i, (std::int64_t{1} << 52) + j,
                                          12 * (std::int64_t{1} << 53), 12 * (std::int64_t{1} << 53),
                                          24 * (std::int64_t{1} << 53), 24 * (std::int64_t{1} << 53)};
      const Vec2 a = pt(p[0], p[1], -53), b = pt(p[2], p[3], -53), c = pt(p[4], p[5], -53);
      const int expected = orient_exact_int(p);
      ASSERT_EQ(sign(orient2d(a, b, c)), expected) << i << ' ' << j;
      ASSERT_EQ(sign(orient2d(b, c, a)), expected);
      ASSERT_EQ(sign(orient2d(c, a, b)), expected);
      ASSERT_EQ(sign(orient2d(b, a, c)), -expected);
      naive_wrong += sign(orient2d_fast(a, b, c)) != expected;
    }
  }
  EXPECT_GT(naive_wrong, 0) << "the test should exercise cases the plain evaluation gets wrong";
}

TEST(Predicates, IncircleMatchesExactOnRandomIntegerPoints) {
  std::mt19937_64 rng(2);
  for (int bits : {3, 11, 16, 30, 50}) {  // 11: the largest coordinates of the integer shortcut
    std::uniform_int_distribution<std::int64_t> coord(-(std::int64_t{1} << bits), std::int64_t{1} << bits);
    for (int i = 0; i < 20000; ++i) {
      std::array<std::int64_t, 8> p;
      for (auto& v : p) v = coord(rng);
      for (int exponent : {0, -40, 30}) {
        const Vec2 a = pt(p[0], p[1], exponent), b = pt(p[2], p[3], exponent), c = pt(p[4], p[5], exponent),
                   d = pt(p[6], p[7], exponent);
        ASSERT_EQ(sign(incircle(a, b, c, d)), incircle_exact_int(p)) << "bits " << bits << " i " << i;
        ASSERT_EQ(sign(incircle_exact(a, b, c, d)), incircle_exact_int(p));
      }
    }
  }
}

// Coordinates of very different magnitudes (multiples of 64 near 2^58 next to small odd integers): their
// differences need more than 53 bits, so every expansion carries a tail.
TEST(Predicates, ExactPathsWithInexactDifferences) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int64_t> small(-1000, 1000), big(-(std::int64_t{1} << 52), std::int64_t{1} << 52);
  auto coord = [&] { return rng() % 2 ? small(rng) * 2 + 1 : big(rng) * 64; };
  for (int i = 0; i < 20000; ++i) {
    std::array<std::int64_t, 8> p;
    for (auto& v : p) v = coord();
    const Vec2 a = pt(p[0], p[1], 0), b = pt(p[2], p[3], 0), c = pt(p[4], p[5], 0), d = pt(p[6], p[7], 0);
    ASSERT_EQ(sign(incircle_exact(a, b, c, d)), incircle_exact_int(p)) << i;
    ASSERT_EQ(sign(incircle(a, b, c, d)), incircle_exact_int(p)) << i;
    const std::array<std::int64_t, 6> q{p[0], p[1], p[2], p[3], p[4], p[5]};
    ASSERT_EQ(sign(orient2d_exact(a, b, c)), orient_exact_int(q)) << i;
    ASSERT_EQ(sign(orient2d(a, b, c)), orient_exact_int(q)) << i;
  }
}

// Points on a lattice circle (x^2 + y^2 = 5^2 * 13^2 has many integer points) are exactly cocircular; moving d by
// one unit at a large scale makes the determinant tiny relative to its terms, and translating everything far
// from the origin makes the differences inexact (tails) for the exponent -30 case.
TEST(Predicates, IncircleNearCocircular) {
  const std::int64_t r2 = 65 * 65;
  std::vector<std::array<std::int64_t, 2>> circle;
  for (std::int64_t x = -65; x <= 65; ++x) {
    for (std::int64_t y = -65; y <= 65; ++y) {
      if (x * x + y * y == r2) circle.push_back({x, y});
    }
  }
  ASSERT_GE(circle.size(), 12u);
  int naive_wrong = 0, exact_zero = 0;
  for (std::int64_t scale : {std::int64_t{1}, std::int64_t{1} << 20, std::int64_t{1} << 40}) {
    for (std::int64_t offset : {std::int64_t{0}, std::int64_t{1} << 52, std::int64_t{3} << 57}) {
      for (std::size_t i = 0; i + 3 < circle.size(); ++i) {
        for (int dx = -1; dx <= 1; ++dx) {
          for (int dy = -1; dy <= 1; ++dy) {
            std::array<std::int64_t, 8> p;
            for (int k = 0; k < 4; ++k) {
              p[2 * k] = circle[i + k][0] * scale + offset;
              p[2 * k + 1] = circle[i + k][1] * scale + offset;
            }
            p[6] += dx;
            p[7] += dy;
            // Keep a, b, c counter-clockwise for the sign convention (does not matter for the comparison).
            Vec2 q[4];
            bool representable = true;
            for (int k = 0; k < 4; ++k) {
              q[k] = pt(p[2 * k], p[2 * k + 1], -30);
              representable &= static_cast<std::int64_t>(std::ldexp(q[k].x(), 30)) == p[2 * k] &&
                               static_cast<std::int64_t>(std::ldexp(q[k].y(), 30)) == p[2 * k + 1];
            }
            if (!representable) continue;
            const int expected = incircle_exact_int(p);
            exact_zero += expected == 0;
            ASSERT_EQ(sign(incircle(q[0], q[1], q[2], q[3])), expected) << scale << ' ' << offset << ' ' << i;
            ASSERT_EQ(sign(incircle(q[1], q[2], q[0], q[3])), expected);
            ASSERT_EQ(sign(incircle(q[1], q[0], q[2], q[3])), -expected);
            naive_wrong += sign(incircle_fast(q[0], q[1], q[2], q[3])) != expected;
          }
        }
      }
    }
  }
  EXPECT_GT(exact_zero, 0);
  EXPECT_GT(naive_wrong, 0) << "the test should exercise cases the plain evaluation gets wrong";
}

TEST(Predicates, ExactZeroForCollinearAndCocircularGrids) {
  // Grid points: the Delaunay kernel's everyday degenerate case (terrain rasters).
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(orient2d({0, 0}, {1.0 * i, 2.0 * i}, {3.0 * i, 6.0 * i}), 0.0);
    EXPECT_EQ(incircle({0, 0}, {1.0 * i + 1, 0}, {1.0 * i + 1, 1.0 * i + 1}, {0, 1.0 * i + 1}), 0.0);
  }
  EXPECT_GT(orient2d({0, 0}, {1, 0}, {0, 1}), 0.0);
  EXPECT_GT(incircle({0, 0}, {2, 0}, {0, 2}, {1, 1}), 0.0);
  EXPECT_LT(incircle({0, 0}, {2, 0}, {0, 2}, {3, 3}), 0.0);
}

}  // namespace
}  // namespace meshlod

namespace meshlod {
namespace {

/// det[a − d; b − d; c − d] of integer points with __int128.
int orient3d_exact_int(const std::array<std::int64_t, 3>& a, const std::array<std::int64_t, 3>& b,
                       const std::array<std::int64_t, 3>& c, const std::array<std::int64_t, 3>& d) {
  i128 ad[3], bd[3], cd[3];
  for (int k = 0; k < 3; ++k) {
    ad[k] = a[k] - d[k];
    bd[k] = b[k] - d[k];
    cd[k] = c[k] - d[k];
  }
  const i128 det = ad[0] * (bd[1] * cd[2] - bd[2] * cd[1]) + ad[1] * (bd[2] * cd[0] - bd[0] * cd[2]) +
                   ad[2] * (bd[0] * cd[1] - bd[1] * cd[0]);
  return sign(det);
}

// Points d = b + c − a (coplanar) moved by −1, 0 or +1 along z, coordinates near 2^25: the products overflow the
// double mantissa, so the filter cannot decide and the expansions give the sign.
TEST(Predicates, Orient3dNearCoplanarMatchesExactIntegers) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> coordinate(-(std::int64_t{1} << 25), std::int64_t{1} << 25);
  int naive_wrong = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::array<std::int64_t, 3> a, b, c, d;
    for (int k = 0; k < 3; ++k) {
      a[k] = coordinate(rng);
      b[k] = coordinate(rng);
      c[k] = coordinate(rng);
      d[k] = b[k] + c[k] - a[k];
    }
    d[2] += trial % 3 - 1;
    const auto v = [](const std::array<std::int64_t, 3>& p) {
      return Vec3(static_cast<double>(p[0]), static_cast<double>(p[1]), static_cast<double>(p[2]));
    };
    const int expected = orient3d_exact_int(a, b, c, d);
    ASSERT_EQ(sign(orient3d(v(a), v(b), v(c), v(d))), expected) << trial;
    ASSERT_EQ(sign(orient3d(v(b), v(a), v(c), v(d))), -expected) << trial;
    ASSERT_EQ(sign(orient3d_exact(v(a), v(b), v(c), v(d))), expected) << trial;
    const Vec3 ad = v(a) - v(d), bd = v(b) - v(d), cd = v(c) - v(d);
    naive_wrong += sign(ad.dot(bd.cross(cd))) != expected;
  }
  EXPECT_GT(naive_wrong, 0) << "the test should exercise cases the plain evaluation gets wrong";
}

}  // namespace
}  // namespace meshlod
