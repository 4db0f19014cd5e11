#include "meshlod/maps/polygon_triangulation.hpp"

#include <cmath>
#include <numbers>
#include <set>

#include <gtest/gtest.h>

#include "meshlod/geometry/delaunay_2d.hpp"
#include "meshlod/geometry/predicates.hpp"

namespace meshlod {
namespace {

double polygon_area(const std::vector<Vec2>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2& u = p[i];
    const Vec2& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - u.y() * v.x();
  }
  return 0.5 * a;
}

// A valid triangulation of the polygon: n - 2 positive triangles covering its area, every polygon side used once,
// every diagonal twice (once each way), and every diagonal locally Delaunay (the constrained Delaunay property).
void expect_polygon_cdt(const std::vector<Vec2>& p, const PolygonTriangles& triangles) {
  const std::size_t n = p.size();
  ASSERT_EQ(triangles.size(), n - 2);
  double area = 0;
  std::multiset<std::pair<Index, Index>> directed;
  for (const auto& t : triangles) {
    EXPECT_GT(orient2d(p[t[0]], p[t[1]], p[t[2]]), 0);
    area += 0.5 * orient2d_fast(p[t[0]], p[t[1]], p[t[2]]);
    for (int k = 0; k < 3; ++k) directed.insert({t[k], t[(k + 1) % 3]});
  }
  EXPECT_NEAR(area, polygon_area(p), 1e-12 * std::abs(polygon_area(p)));
  for (Index i = 0; i < n; ++i) EXPECT_EQ(directed.count({i, static_cast<Index>((i + 1) % n)}), 1u) << i;
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const Index a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      if ((a + 1) % n == b) continue;  // a side
      ASSERT_EQ(directed.count({b, a}), 1u);
      for (const auto& u : triangles) {
        for (int m = 0; m < 3; ++m) {
          if (u[m] == b && u[(m + 1) % 3] == a) {
            const Index d = u[(m + 2) % 3];
            EXPECT_LE(incircle(p[a], p[b], p[c], p[d]), 0) << "diagonal " << a << "-" << b;
          }
        }
      }
    }
  }
}

TEST(PolygonTriangulation, NonConvexStarIsTriangulatedWithLocallyDelaunayDiagonals) {
  std::vector<Vec2> star;
  for (int i = 0; i < 10; ++i) {
    const double r = i % 2 == 0 ? 1.0 : 0.35;
    const double t = std::numbers::pi * i / 5 + 0.05;
    star.emplace_back(r * std::cos(t), r * std::sin(t));
  }
  const auto triangles = triangulate_polygon_cdt(star);
  ASSERT_TRUE(triangles.has_value());
  expect_polygon_cdt(star, *triangles);
}

TEST(PolygonTriangulation, ConvexPolygonMatchesTheDelaunayTriangulation) {
  // For a convex polygon in general position the CDT is the Delaunay triangulation of its corners.
  std::vector<Vec2> polygon;
  const std::vector<double> angles{0.0, 0.7, 1.1, 2.0, 2.9, 3.3, 4.4, 5.1, 5.9};
  for (const double t : angles) polygon.emplace_back(std::cos(t) * 2.0, std::sin(t));
  const auto triangles = triangulate_polygon_cdt(polygon);
  ASSERT_TRUE(triangles.has_value());
  expect_polygon_cdt(polygon, *triangles);
  const Delaunay2D dt = Delaunay2D::from_points(polygon);
  std::set<std::set<Index>> expected, actual;
  for (Index t = 0; t < dt.triangle_count(); ++t) {
    const auto c = dt.triangle(t);
    expected.insert({c[0], c[1], c[2]});
  }
  for (const auto& t : *triangles) actual.insert({t[0], t[1], t[2]});
  EXPECT_EQ(actual, expected);
}

TEST(PolygonTriangulation, HalfDiskWithTheCentreOnItsClosingSide) {
  // The hole of a removed boundary vertex: a fan over the upper half disk closed by a side through the origin.
  std::vector<Vec2> half{{1.0, 0.0}, {0.7, 0.9}, {0.1, 0.4}, {-0.5, 1.1}, {-1.2, 0.0}};
  const auto triangles = triangulate_polygon_cdt(half);
  ASSERT_TRUE(triangles.has_value());
  expect_polygon_cdt(half, *triangles);
}

TEST(PolygonTriangulation, CollinearCornersAreNotEars) {
  // A square with an extra corner in the middle of a side: the triangulation avoids the zero-area ear.
  const std::vector<Vec2> p{{0, 0}, {0.5, 0}, {1, 0}, {1, 1}, {0, 1}};
  const auto triangles = triangulate_polygon_cdt(p);
  ASSERT_TRUE(triangles.has_value());
  expect_polygon_cdt(p, *triangles);
}

TEST(PolygonTriangulation, RefusesClockwiseAndDegeneratePolygons) {
  const std::vector<Vec2> clockwise{{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  EXPECT_FALSE(triangulate_polygon_cdt(clockwise).has_value());
  const std::vector<Vec2> collinear{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
  EXPECT_FALSE(triangulate_polygon_cdt(collinear).has_value());
  const std::vector<Vec2> two{{0, 0}, {1, 0}};
  EXPECT_FALSE(triangulate_polygon_cdt(two).has_value());
}

}  // namespace
}  // namespace meshlod
