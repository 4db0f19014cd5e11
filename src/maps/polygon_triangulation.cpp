#include "meshlod/maps/polygon_triangulation.hpp"

#include <algorithm>
#include <numeric>

#include "meshlod/geometry/predicates.hpp"

namespace meshlod {

namespace {

// Corner `i` of the remaining polygon is an ear: strictly convex and no other remaining corner inside or on
// its triangle (corners on it would leave a zero-area or overlapping piece).
bool is_ear(std::span<const Vec2> p, const std::vector<Index>& live, std::size_t i) {
  const std::size_t n = live.size();
  const Index a = live[(i + n - 1) % n], b = live[i], c = live[(i + 1) % n];
  if (!(orient2d(p[a], p[b], p[c]) > 0)) return false;
  for (const Index v : live) {
    if (v == a || v == b || v == c) continue;
    if (orient2d(p[a], p[b], p[v]) >= 0 && orient2d(p[b], p[c], p[v]) >= 0 && orient2d(p[c], p[a], p[v]) >= 0) {
      return false;
    }
  }
  return true;
}

// Finds the triangle other than `skip` that holds the directed edge b -> a (the twin of a -> b).
std::size_t find_twin(const PolygonTriangles& triangles, std::size_t skip, Index a, Index b) {
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    if (t == skip) continue;
    for (int k = 0; k < 3; ++k) {
      if (triangles[t][k] == b && triangles[t][(k + 1) % 3] == a) return t;
    }
  }
  return triangles.size();
}

// One pass of Lawson flips over all diagonals; returns true if something flipped.
bool flip_pass(std::span<const Vec2> p, PolygonTriangles& triangles) {
  const std::size_t n = p.size();
  bool flipped = false;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const Index a = triangles[t][k], b = triangles[t][(k + 1) % 3], c = triangles[t][(k + 2) % 3];
      // Sides of the polygon join cyclically consecutive corners; everything else is a diagonal.
      if ((a + 1) % n == b || (b + 1) % n == a) continue;
      const std::size_t u = find_twin(triangles, t, a, b);
      if (u == triangles.size()) continue;
      Index d = 0;
      for (int m = 0; m < 3; ++m) {
        if (triangles[u][m] != a && triangles[u][m] != b) d = triangles[u][m];
      }
      if (!(incircle(p[a], p[b], p[c], p[d]) > 0)) continue;
      // The new diagonal c-d must lie inside the quadrilateral a d b c.
      if (!(orient2d(p[c], p[a], p[d]) > 0 && orient2d(p[d], p[b], p[c]) > 0)) continue;
      triangles[t] = {c, a, d};
      triangles[u] = {d, b, c};
      flipped = true;
      break;
    }
  }
  return flipped;
}

}  // namespace

std::optional<PolygonTriangles> triangulate_polygon_cdt(std::span<const Vec2> polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return std::nullopt;
  std::vector<Index> live(n);
  std::iota(live.begin(), live.end(), Index{0});
  PolygonTriangles triangles;
  triangles.reserve(n - 2);
  while (live.size() > 3) {
    std::size_t ear = live.size();
    for (std::size_t i = 0; i < live.size(); ++i) {
      if (is_ear(polygon, live, i)) {
        ear = i;
        break;
      }
    }
    if (ear == live.size()) return std::nullopt;
    const std::size_t m = live.size();
    triangles.push_back({live[(ear + m - 1) % m], live[ear], live[(ear + 1) % m]});
    live.erase(live.begin() + static_cast<std::ptrdiff_t>(ear));
  }
  if (!(orient2d(polygon[live[0]], polygon[live[1]], polygon[live[2]]) > 0)) return std::nullopt;
  triangles.push_back({live[0], live[1], live[2]});
  // Each flip strictly increases the sorted angle vector, so this ends; the bound only guards against a
  // predicate inconsistency that cannot occur with exact predicates.
  for (std::size_t pass = 0; pass < n * n && flip_pass(polygon, triangles); ++pass) {
  }
  return triangles;
}

}  // namespace meshlod
