#include "meshlod/metrics/point_triangle_distance.hpp"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace meshlod {
namespace {

/// Reference by a different route, in long double: the plane projection when it falls inside the triangle, else
/// the closest of the three segments (each found by a clamped projection).
long double reference_distance2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  using L = long double;
  auto sub = [](const Vec3& x, const Vec3& y) { return std::array<L, 3>{L(x[0]) - y[0], L(x[1]) - y[1], L(x[2]) - y[2]}; };
  auto dot = [](const std::array<L, 3>& x, const std::array<L, 3>& y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
  auto segment = [&](const Vec3& s, const Vec3& e) {
    const auto d = sub(e, s);
    const auto sp = sub(p, s);
    const L len2 = dot(d, d);
    L t = len2 > 0 ? dot(sp, d) / len2 : 0;
    t = std::clamp<L>(t, 0, 1);
    const std::array<L, 3> r{sp[0] - t * d[0], sp[1] - t * d[1], sp[2] - t * d[2]};
    return dot(r, r);
  };
  L best = std::min({segment(a, b), segment(b, c), segment(c, a)});
  const auto ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const std::array<L, 3> n{ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]};
  const L n2 = dot(n, n);
  if (n2 > 1e-24L * dot(ab, ab) * dot(ac, ac)) {
    // Barycentrics by sub-areas.
    const L h = dot(ap, n) / n2;
    const std::array<L, 3> q{ap[0] - h * n[0], ap[1] - h * n[1], ap[2] - h * n[2]};  // relative to a
    auto cross_dot = [&](const std::array<L, 3>& u, const std::array<L, 3>& v) {
      const std::array<L, 3> x{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
      return dot(x, n);
    };
    const std::array<L, 3> qb{q[0] - ab[0], q[1] - ab[1], q[2] - ab[2]};
    const std::array<L, 3> bc{ac[0] - ab[0], ac[1] - ab[1], ac[2] - ab[2]};
    const L w_c = cross_dot(ab, q);
    const L w_b = cross_dot(q, ac);
    const L w_a = cross_dot(bc, qb);
    if (w_a >= 0 && w_b >= 0 && w_c >= 0) best = std::min(best, h * h * n2);
  }
  return best;
}

void expect_consistent(const TrianglePoint& r, const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c,
                       double scale) {
  const double tol = 1e-9 * scale;
  EXPECT_NEAR(r.barycentric.sum(), 1.0, 1e-9);
  EXPECT_GE(r.barycentric.minCoeff(), -1e-9);
  const Vec3 from_bary = r.barycentric[0] * a + r.barycentric[1] * b + r.barycentric[2] * c;
  EXPECT_NEAR((from_bary - r.point).norm(), 0.0, tol);
  EXPECT_NEAR((p - r.point).squaredNorm(), r.squared_distance, tol * scale);
}

enum class Kind { kGeneral, kRepeatedCorner, kAllSame, kCollinear, kNeedle, kCap };

std::array<Vec3, 3> random_triangle(Kind kind, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  auto rv = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  const Vec3 a = rv(), b = rv(), c = rv();
  switch (kind) {
    case Kind::kGeneral: return {a, b, c};
    case Kind::kRepeatedCorner: return {a, b, a};
    case Kind::kAllSame: return {a, a, a};
    case Kind::kCollinear: return {a, b, a + 2.5 * (b - a)};           // c beyond b on the line
    case Kind::kNeedle: return {a, b, a + 0.5 * (b - a) + 1e-9 * c};   // almost collinear
    case Kind::kCap: return {a, b, b + 1e-10 * c};                     // two corners almost equal
  }
  return {a, b, c};
}

class PointTriangleDistance : public ::testing::TestWithParam<Kind> {};

TEST_P(PointTriangleDistance, MatchesBruteForceOverRandomPoints) {
  std::mt19937_64 rng(42 + static_cast<int>(GetParam()));
  std::uniform_real_distribution<double> u(-2, 2);
  for (int tri = 0; tri < 200; ++tri) {
    const auto [a, b, c] = random_triangle(GetParam(), rng);
    for (int i = 0; i < 200; ++i) {
      const Vec3 p(u(rng), u(rng), u(rng));
      const TrianglePoint r = closest_point_on_triangle(p, a, b, c);
      const double ref = std::sqrt(static_cast<double>(reference_distance2(p, a, b, c)));
      // A needle or cap is within 1e-9 of a segment, so either answer is right to that width.
      const double tol = (GetParam() == Kind::kNeedle || GetParam() == Kind::kCap) ? 1e-8 : 1e-12;
      ASSERT_NEAR(std::sqrt(r.squared_distance), ref, tol) << "triangle " << tri << " point " << i;
      expect_consistent(r, p, a, b, c, 4.0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Triangles, PointTriangleDistance,
                         ::testing::Values(Kind::kGeneral, Kind::kRepeatedCorner, Kind::kAllSame, Kind::kCollinear,
                                           Kind::kNeedle, Kind::kCap));

TEST(PointTriangleDistance, EachVoronoiRegionOfAKnownTriangle) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  struct Case {
    Vec3 p;
    Vec3 closest;
    Vec3 bary;
  };
  const std::vector<Case> cases = {
      {{0.25, 0.25, 2}, {0.25, 0.25, 0}, {0.5, 0.25, 0.25}},  // face
      {{-1, -1, 0}, {0, 0, 0}, {1, 0, 0}},                     // vertex a
      {{2, -1, 1}, {1, 0, 0}, {0, 1, 0}},                      // vertex b
      {{-1, 3, 0}, {0, 1, 0}, {0, 0, 1}},                      // vertex c
      {{0.5, -2, 0}, {0.5, 0, 0}, {0.5, 0.5, 0}},              // edge ab
      {{-3, 0.75, 0}, {0, 0.75, 0}, {0.25, 0, 0.75}},          // edge ac
      {{1, 1, 0}, {0.5, 0.5, 0}, {0, 0.5, 0.5}},               // edge bc
  };
  for (const Case& k : cases) {
    const TrianglePoint r = closest_point_on_triangle(k.p, a, b, c);
    EXPECT_NEAR((r.point - k.closest).norm(), 0, 1e-15) << k.p.transpose();
    EXPECT_NEAR((r.barycentric - k.bary).norm(), 0, 1e-15) << k.p.transpose();
    EXPECT_NEAR(point_triangle_distance(k.p, a, b, c), (k.p - k.closest).norm(), 1e-15);
  }
}

TEST(PointTriangleDistance, PointOnTheTriangleHasZeroDistance) {
  const Vec3 a(1, 2, 3), b(4, -1, 0), c(-2, 0, 5);
  const Vec3 p = 0.2 * a + 0.3 * b + 0.5 * c;
  EXPECT_NEAR(point_triangle_distance(p, a, b, c), 0, 1e-14);
  EXPECT_EQ(point_triangle_distance(b, a, b, c), 0);
}

TEST(PointTriangleDistance, DegeneratePointTriangleIsItsPoint) {
  const Vec3 a(1, 1, 1);
  const TrianglePoint r = closest_point_on_triangle(Vec3(1, 1, 3), a, a, a);
  EXPECT_DOUBLE_EQ(r.squared_distance, 4.0);
  EXPECT_TRUE(r.barycentric.allFinite());
  EXPECT_EQ(r.point, a);
}

}  // namespace
}  // namespace meshlod
