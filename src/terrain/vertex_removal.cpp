#include "terrain/detail/vertex_removal.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "core/detail/populated_reserve.hpp"
#include "geometry/filtered_predicates.hpp"
#include "terrain/detail/triangle_raster.hpp"

namespace meshlod::terrain_detail {

namespace {

// The predicates on grid points, with the same signs as orient2d() and incircle() on the same points as doubles.
// orient: each product is at most (width - 1) * (height - 1) < 2^32 in magnitude, so int64 is exact.
std::int64_t orient(const GridVertex& a, const GridVertex& b, const GridVertex& c) {
  return (a.x - c.x) * (b.y - c.y) - (a.y - c.y) * (b.x - c.x);
}

// incircle: the inline-filtered predicate (only the sign is used).
double in_circle(const GridVertex& a, const GridVertex& b, const GridVertex& c, const GridVertex& d) {
  auto point = [](const GridVertex& p) { return Vec2(static_cast<double>(p.x), static_cast<double>(p.y)); };
  return geometry_detail::incircle_filtered(point(a), point(b), point(c), point(d));
}

// Each vertex's incident triangles in one array: a vertex's list is a run of slots, moved to the end of the array
// with twice the room when it outgrows them (a re-triangulated star can give a ring vertex more triangles).
class IncidentLists {
 public:
  IncidentLists(std::size_t vertices, const std::vector<std::array<Index, 3>>& triangles)
      : begin_(vertices + 1, 0), size_(vertices, 0), room_(vertices, 0) {
    detail::reserve_populated(slots_, triangles.size() * 4);
    for (const auto& tri : triangles) {
      for (Index v : tri) ++begin_[v + 1];
    }
    for (std::size_t v = 0; v < vertices; ++v) {
      room_[v] = begin_[v + 1];
      begin_[v + 1] += begin_[v];
    }
    begin_.pop_back();
    slots_.resize(triangles.size() * 3);
    for (Index t = 0; t < triangles.size(); ++t) {
      for (Index v : triangles[t]) slots_[begin_[v] + size_[v]++] = t;
    }
  }

  [[nodiscard]] std::span<const Index> of(Index v) const { return {slots_.data() + begin_[v], size_[v]}; }
  void clear(Index v) { size_[v] = 0; }
  void remove(Index v, Index t) {
    Index* first = slots_.data() + begin_[v];
    Index* last = first + size_[v];
    size_[v] = static_cast<Index>(std::remove(first, last, t) - first);
  }
  void add(Index v, Index t) {
    if (size_[v] == room_[v]) {
      const auto moved = static_cast<Index>(slots_.size());
      room_[v] = std::max<Index>(4, 2 * room_[v]);
      detail::grow_populated(slots_, slots_.size() + room_[v]);
      slots_.resize(slots_.size() + room_[v]);
      std::copy_n(slots_.begin() + begin_[v], size_[v], slots_.begin() + moved);
      begin_[v] = moved;
    }
    slots_[begin_[v] + size_[v]++] = t;
  }

 private:
  std::vector<Index> begin_, size_, room_;
  std::vector<Index> slots_;
};

}  // namespace

std::size_t remove_redundant_vertices(const HeightField& field, const std::vector<GridVertex>& vertices,
                                      std::vector<std::array<Index, 3>>& triangles, std::vector<double>& errors,
                                      double tolerance, const std::vector<Index>& order) {
  IncidentLists incident(vertices.size(), triangles);
  std::vector<std::uint8_t> alive(triangles.size(), 1);
  // The fills are appended: room for them in populated buffers (see populated_reserve.hpp).
  const std::size_t room = triangles.size() + triangles.size() / 2;
  detail::grow_populated(triangles, room);
  detail::grow_populated(errors, room);
  detail::grow_populated(alive, room);
  const auto w = static_cast<std::int64_t>(field.width()), h = static_cast<std::int64_t>(field.height());
  const double* heights = field.heights().data();
  const std::uint8_t* valid = field.is_complete() ? nullptr : field.valid_mask().data();

  std::size_t removed = 0;
  std::vector<Index> ring, poly;
  std::vector<GridVertex> corner;  // poly's points, kept beside it: the ear tests read them over and over
  std::vector<std::pair<Index, Index>> links;  // the star's outer edges, reused from vertex to vertex
  std::vector<std::array<Index, 3>> fill;
  std::vector<double> fill_error;
  for (Index v : order) {
    const GridVertex& p = vertices[v];
    if (p.x == 0 || p.y == 0 || p.x == w - 1 || p.y == h - 1) continue;  // border vertices stay
    // The link of v, counter-clockwise: triangle (v, a, b) contributes a -> b.
    const auto star = incident.of(v);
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

    // The removed vertex's own sample is checked first: it was once the worst sample of its triangle and often
    // stays above the tolerance under the fill, and checking it is one plane evaluation instead of scans. The
    // first fill triangle holding it (inside or on an edge) decides, as soon as it is clipped: its scan would meet
    // the sample with the same bits, so a rejection here is that scan's, and the rest of the clipping is skipped.
    bool vertex_checked = false;
    const auto clip = [&](const std::array<Index, 3>& tri) {
      fill.push_back(tri);
      if (vertex_checked) return true;
      const GridVertex &a = vertices[tri[0]], &b = vertices[tri[1]], &c = vertices[tri[2]];
      if (orient(a, b, p) < 0 || orient(b, c, p) < 0 || orient(c, a, p) < 0) return true;
      vertex_checked = true;
      const TriangleRows rows(a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z);
      return !(sample_error(heights[p.y * w + p.x], rows.base(p.y), p.x, rows.dzdx()) > tolerance);
    };
    // Ear clipping, preferring ears whose circumcircle holds no other ring vertex (the Delaunay choice).
    poly = ring;
    corner.clear();
    for (Index u : poly) corner.push_back(vertices[u]);
    fill.clear();
    fill_error.clear();
    bool ok = true;
    while (poly.size() > 3 && ok) {
      const std::size_t k = poly.size();
      std::size_t chosen = k, fallback = k;
      for (std::size_t i = 0; i < k && chosen == k; ++i) {
        const std::size_t ia = (i + k - 1) % k, ic = (i + 1) % k;
        const GridVertex &a = corner[ia], &b = corner[i], &c = corner[ic];
        if (orient(a, b, c) <= 0) continue;
        bool empty_triangle = true, empty_circle = true;
        for (std::size_t j = 0; j < k; ++j) {
          const Index q = poly[j];
          if (q == poly[ia] || q == poly[i] || q == poly[ic]) continue;
          const GridVertex& pq = corner[j];
          if (orient(a, b, pq) >= 0 && orient(b, c, pq) >= 0 && orient(c, a, pq) >= 0) {
            empty_triangle = false;
            break;
          }
          if (empty_circle && in_circle(a, b, c, pq) > 0) empty_circle = false;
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
      ok = clip({poly[(chosen + k - 1) % k], poly[chosen], poly[(chosen + 1) % k]});
      poly.erase(poly.begin() + static_cast<std::ptrdiff_t>(chosen));
      corner.erase(corner.begin() + static_cast<std::ptrdiff_t>(chosen));
    }
    if (!ok || orient(corner[0], corner[1], corner[2]) <= 0 || !clip({poly[0], poly[1], poly[2]})) continue;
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
        if (u != v) incident.remove(u, t);
      }
    }
    incident.clear(v);
    for (std::size_t f = 0; f < fill.size(); ++f) {
      const auto& tri = fill[f];
      const auto t = static_cast<Index>(triangles.size());
      triangles.push_back(tri);
      errors.push_back(fill_error[f]);
      alive.push_back(1);
      for (Index u : tri) incident.add(u, t);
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
