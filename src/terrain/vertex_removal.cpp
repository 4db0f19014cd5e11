#include "terrain/detail/vertex_removal.hpp"

#include <algorithm>

#include "meshlod/geometry/predicates.hpp"
#include "terrain/detail/triangle_raster.hpp"

namespace meshlod::terrain_detail {

std::size_t remove_redundant_vertices(const HeightField& field, const std::vector<GridVertex>& vertices,
                                      std::vector<std::array<Index, 3>>& triangles, std::vector<double>& errors,
                                      double tolerance, const std::vector<Index>& order) {
  const std::size_t nv = vertices.size();
  std::vector<std::vector<Index>> incident(nv);
  std::vector<std::uint8_t> alive(triangles.size(), 1);
  for (Index t = 0; t < triangles.size(); ++t) {
    for (Index v : triangles[t]) incident[v].push_back(t);
  }
  const auto w = static_cast<std::int64_t>(field.width()), h = static_cast<std::int64_t>(field.height());
  const double* heights = field.heights().data();
  const std::uint8_t* valid = field.is_complete() ? nullptr : field.valid_mask().data();
  auto point = [&](Index v) { return Vec2(static_cast<double>(vertices[v].x), static_cast<double>(vertices[v].y)); };

  std::size_t removed = 0;
  std::vector<Index> ring, next_of, poly;
  std::vector<std::pair<Index, Index>> links;  // the star's outer edges, reused from vertex to vertex
  std::vector<std::array<Index, 3>> fill;
  std::vector<double> fill_error;
  for (Index v : order) {
    const GridVertex& p = vertices[v];
    if (p.x == 0 || p.y == 0 || p.x == w - 1 || p.y == h - 1) continue;  // border vertices stay
    // The link of v, counter-clockwise: triangle (v, a, b) contributes a -> b.
    const auto& star = incident[v];
    if (star.size() < 3) continue;
    ring.clear();
    links.clear();
    for (Index t : star) {
      const auto& tri = triangles[t];
      const int i = tri[0] == v ? 0 : tri[1] == v ? 1 : 2;
      links.emplace_back(tri[(i + 1) % 3], tri[(i + 2) % 3]);
    }
    Index cur = links[0].first;
    bool closed = true;
    for (std::size_t k = 0; k < links.size(); ++k) {
      ring.push_back(cur);
      const auto it = std::find_if(links.begin(), links.end(), [&](const auto& l) { return l.first == cur; });
      if (it == links.end()) {
        closed = false;
        break;
      }
      cur = it->second;
    }
    if (!closed || cur != ring.front() || ring.size() != links.size()) continue;

    // Ear clipping, preferring ears whose circumcircle holds no other ring vertex (the Delaunay choice).
    poly = ring;
    fill.clear();
    fill_error.clear();
    bool ok = true;
    while (poly.size() > 3 && ok) {
      const std::size_t k = poly.size();
      std::size_t chosen = k, fallback = k;
      for (std::size_t i = 0; i < k && chosen == k; ++i) {
        const Index a = poly[(i + k - 1) % k], b = poly[i], c = poly[(i + 1) % k];
        if (orient2d(point(a), point(b), point(c)) <= 0) continue;
        bool empty_triangle = true, empty_circle = true;
        for (std::size_t j = 0; j < k; ++j) {
          const Index q = poly[j];
          if (q == a || q == b || q == c) continue;
          const Vec2 pq = point(q);
          if (orient2d(point(a), point(b), pq) >= 0 && orient2d(point(b), point(c), pq) >= 0 &&
              orient2d(point(c), point(a), pq) >= 0) {
            empty_triangle = false;
            break;
          }
          if (incircle(point(a), point(b), point(c), pq) > 0) empty_circle = false;
        }
        if (!empty_triangle) continue;
        if (empty_circle) {
          chosen = i;
        } else if (fallback == k) {
          fallback = i;
        }
      }
      if (chosen == k) chosen = fallback;
      if (chosen == k) {
        ok = false;
        break;
      }
      fill.push_back({poly[(chosen + k - 1) % k], poly[chosen], poly[(chosen + 1) % k]});
      poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(chosen));
    }
    if (!ok) continue;
    if (orient2d(point(poly[0]), point(poly[1]), point(poly[2])) <= 0) continue;
    fill.push_back({poly[0], poly[1], poly[2]});
    // The removed vertex's own sample first: it was once the worst sample of its triangle and often stays above
    // the tolerance under the fill, and checking it is one plane evaluation instead of scans. It lies in (or on)
    // some fill triangle, whose scan would meet it with the same bits, so a rejection here is that scan's.
    const Vec2 pv = point(v);
    bool vertex_fits = true;
    for (const auto& tri : fill) {
      if (orient2d(point(tri[0]), point(tri[1]), pv) < 0 || orient2d(point(tri[1]), point(tri[2]), pv) < 0 ||
          orient2d(point(tri[2]), point(tri[0]), pv) < 0) {
        continue;
      }
      const GridVertex &a = vertices[tri[0]], &b = vertices[tri[1]], &c = vertices[tri[2]];
      const TriangleRows rows(a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z);
      if (sample_error(heights[p.y * w + p.x], rows.base(p.y), p.x, rows.dzdx()) > tolerance) vertex_fits = false;
      break;
    }
    if (!vertex_fits) continue;
    for (const auto& tri : fill) {
      const GridVertex &a = vertices[tri[0]], &b = vertices[tri[1]], &c = vertices[tri[2]];
      const TriangleScan scan = scan_triangle(heights, valid, w, a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z, tolerance);
      if (scan.error > tolerance || scan.has_invalid) {
        ok = false;
        break;
      }
      fill_error.push_back(scan.error);
    }
    if (!ok) continue;
    // Commit: the star dies, the fill is born.
    for (Index t : star) {
      alive[t] = 0;
      for (Index u : triangles[t]) {
        if (u == v) continue;
        auto& list = incident[u];
        list.erase(std::remove(list.begin(), list.end(), t), list.end());
      }
    }
    incident[v].clear();
    for (std::size_t f = 0; f < fill.size(); ++f) {
      const auto& tri = fill[f];
      const auto t = static_cast<Index>(triangles.size());
      triangles.push_back(tri);
      errors.push_back(fill_error[f]);
      alive.push_back(1);
      for (Index u : tri) incident[u].push_back(t);
    }
    ++removed;
  }
  std::size_t out = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    if (alive[t]) {
      errors[out] = errors[t];
      triangles[out++] = triangles[t];
    }
  }
  triangles.resize(out);
  errors.resize(out);
  return removed;
}

}  // namespace meshlod::terrain_detail
