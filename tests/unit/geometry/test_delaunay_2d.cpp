#include "meshlod/geometry/delaunay_2d.hpp"

#include <algorithm>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "meshlod/geometry/predicates.hpp"

namespace meshlod {
namespace {

// Brute-force empty-circle check: no input point strictly inside any triangle's circumcircle. O(n * t).
std::size_t brute_force_violations(const Delaunay2D& dt) {
  std::size_t bad = 0;
  std::vector<bool> used(dt.vertex_count(), false);
  for (Index t = 0; t < dt.triangle_count(); ++t) {
    for (Index v : dt.triangle(t)) used[v] = true;
  }
  for (Index t = 0; t < dt.triangle_count(); ++t) {
    const auto [a, b, c] = dt.triangle(t);
    for (Index v = 0; v < dt.vertex_count(); ++v) {
      if (v == a || v == b || v == c || !used[v]) continue;
      bad += incircle(dt.point(a), dt.point(b), dt.point(c), dt.point(v)) > 0;
    }
  }
  return bad;
}

double total_area(const Delaunay2D& dt) {
  double area = 0;
  for (Index t = 0; t < dt.triangle_count(); ++t) {
    const auto [a, b, c] = dt.triangle(t);
    area += 0.5 * orient2d_fast(dt.point(a), dt.point(b), dt.point(c));
  }
  return area;
}

// Euler: a triangulation of n points with h on the convex hull has 2n - 2 - h triangles.
std::size_t hull_edges(const Delaunay2D& dt) {
  std::size_t h = 0;
  for (Index e = 0; e < 3 * dt.triangle_count(); ++e) h += dt.opposite(e) == kInvalidIndex;
  return h;
}

std::size_t used_vertices(const Delaunay2D& dt) {
  std::set<Index> used(dt.corners().begin(), dt.corners().end());
  return used.size();
}

TEST(Delaunay2D, RandomPointsAreDelaunay) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n : {3, 4, 10, 100, 1000}) {
    std::vector<Vec2> points(static_cast<std::size_t>(n));
    for (auto& p : points) p = {u(rng), u(rng)};
    const Delaunay2D dt = Delaunay2D::from_points(points);
    EXPECT_EQ(dt.count_violations(), 0u) << n;
    EXPECT_EQ(brute_force_violations(dt), 0u) << n;
    EXPECT_EQ(used_vertices(dt), static_cast<std::size_t>(n));
    EXPECT_EQ(dt.triangle_count(), 2 * static_cast<std::size_t>(n) - 2 - hull_edges(dt));
  }
}

TEST(Delaunay2D, IncrementalInsertionOrderAndChangedTriangles) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  Delaunay2D dt;
  for (int i = 0; i < 500; ++i) {
    const Index v = dt.insert({u(rng), u(rng)});
    EXPECT_EQ(v, static_cast<Index>(i));
    if (dt.triangle_count() > 0 && i >= 3) {
      // Every triangle using the new vertex is reported as changed.
      std::set<Index> changed(dt.changed_triangles().begin(), dt.changed_triangles().end());
      for (Index t = 0; t < dt.triangle_count(); ++t) {
        const auto tri = dt.triangle(t);
        if (std::find(tri.begin(), tri.end(), v) != tri.end()) {
          EXPECT_TRUE(changed.count(t)) << i;
        }
      }
    }
  }
  EXPECT_EQ(dt.count_violations(), 0u);
  EXPECT_EQ(brute_force_violations(dt), 0u);
}

// Integer grids: every unit square is cocircular, so incircle returns exactly 0 all the time, and many points
// fall exactly on edges during the insertion.
TEST(Delaunay2D, GridPointsAreDelaunayAndCoverTheSquare) {
  for (int n : {2, 3, 8, 17}) {
    std::vector<Vec2> points;
    for (int y = 0; y < n; ++y) {
      for (int x = 0; x < n; ++x) points.emplace_back(x, y);
    }
    std::shuffle(points.begin(), points.end(), std::mt19937(static_cast<unsigned>(n)));
    const Delaunay2D dt = Delaunay2D::from_points(points);
    EXPECT_EQ(dt.count_violations(), 0u) << n;
    EXPECT_EQ(brute_force_violations(dt), 0u) << n;
    EXPECT_EQ(dt.triangle_count(), 2u * static_cast<std::size_t>((n - 1) * (n - 1))) << n;
    EXPECT_DOUBLE_EQ(total_area(dt), (n - 1.0) * (n - 1.0));
  }
}

TEST(Delaunay2D, CocircularPoints) {
  // 64 points exactly on a circle of lattice points plus the centre.
  std::vector<Vec2> points;
  const int r2 = 65 * 65;
  for (int x = -65; x <= 65; ++x) {
    for (int y = -65; y <= 65; ++y) {
      if (x * x + y * y == r2) points.emplace_back(x, y);
    }
  }
  const std::size_t on_circle = points.size();
  Delaunay2D only_circle = Delaunay2D::from_points(points);
  EXPECT_EQ(only_circle.count_violations(), 0u);
  EXPECT_EQ(only_circle.triangle_count(), on_circle - 2);
  points.emplace_back(0, 0);
  const Delaunay2D with_centre = Delaunay2D::from_points(points);
  EXPECT_EQ(with_centre.count_violations(), 0u);
  EXPECT_EQ(brute_force_violations(with_centre), 0u);
  EXPECT_EQ(with_centre.triangle_count(), on_circle);
}

TEST(Delaunay2D, CollinearStartAndDuplicates) {
  Delaunay2D dt;
  EXPECT_EQ(dt.insert({0, 0}), 0u);
  EXPECT_EQ(dt.insert({1, 1}), 1u);
  EXPECT_EQ(dt.insert({2, 2}), 2u);
  EXPECT_EQ(dt.insert({1, 1}), 1u);  // duplicate of a pending point
  EXPECT_EQ(dt.triangle_count(), 0u);
  EXPECT_EQ(dt.insert({3, 3}), 3u);
  EXPECT_EQ(dt.insert({0, 3}), 4u);
  EXPECT_EQ(dt.triangle_count(), 3u);
  EXPECT_EQ(dt.insert({2, 2}), 2u);  // duplicate of a vertex
  EXPECT_EQ(dt.vertex_count(), 5u);
  EXPECT_EQ(dt.insert({1.5, 1.5}), 5u);  // on an interior edge
  EXPECT_EQ(dt.insert({4, 4}), 6u);      // outside, collinear with a hull edge
  EXPECT_EQ(dt.insert({5, -10}), 7u);    // outside, sees several hull edges
  EXPECT_EQ(dt.count_violations(), 0u);
  EXPECT_EQ(brute_force_violations(dt), 0u);
  EXPECT_EQ(used_vertices(dt), 8u);
}

TEST(Delaunay2D, ConstrainedEdgeIsNotFlipped) {
  Delaunay2D dt;
  dt.insert({0, 0});
  dt.insert({10, 0});
  dt.insert({10, 1});
  dt.insert({0, 1});
  const auto tri0 = dt.triangle(0);
  // Constrain the diagonal of the thin quad and insert a point that would flip it.
  Index a = tri0[0], b = tri0[2];
  for (Index e = 0; e < 3 * dt.triangle_count(); ++e) {
    if (dt.opposite(e) != kInvalidIndex) {
      a = dt.origin(e);
      b = dt.origin(Delaunay2D::next(e));
    }
  }
  ASSERT_TRUE(dt.set_constrained(a, b));
  dt.insert({3, 0.9});
  bool still_there = false;
  for (Index e = 0; e < 3 * dt.triangle_count(); ++e) {
    if ((dt.origin(e) == a && dt.origin(Delaunay2D::next(e)) == b) ||
        (dt.origin(e) == b && dt.origin(Delaunay2D::next(e)) == a)) {
      still_there = true;
    }
  }
  EXPECT_TRUE(still_there);
  EXPECT_EQ(dt.count_violations(false), 0u);
}

}  // namespace
}  // namespace meshlod
