#include "base_charts.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/geometry/conformal_flattening.hpp"
#include "meshlod/geometry/predicates.hpp"

namespace meshlod::maps::detail {

namespace {

// The largest angle of a boundary vertex's chart (see chart_layout()).
constexpr double kMaxBoundaryAngle = 0.8 * std::numbers::pi;

// The ring evenly spread over the (half) disk: always star-shaped.
std::vector<Vec2> uniform_layout(std::size_t k, bool is_open) {
  std::vector<Vec2> points(k);
  for (std::size_t j = 0; j < k; ++j) {
    const double angle = is_open ? std::numbers::pi * static_cast<double>(j) / static_cast<double>(k - 1)
                                 : 2 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(k);
    points[j] = Vec2(std::cos(angle), std::sin(angle));
  }
  if (is_open) points.back() = k == 2 ? Vec2(0, 1) : Vec2(-1, 0);  // a lone triangle: a right angle
  return points;
}

std::vector<Vec2> chart_layout(const Vec3& centre, const std::vector<Vec3>& points, bool is_open) {
  const std::size_t k = points.size();
  for (const Vec3& p : points) {
    if (!((p - centre).squaredNorm() > 0)) return uniform_layout(k, is_open);
  }
  std::vector<Vec2> layout;
  if (is_open && k == 2) {
    // A lone boundary triangle: a half disk would flatten it to a segment, so lay it out as it is.
    const Vec3 u = points[0] - centre, w = points[1] - centre;
    const double angle = std::atan2(u.cross(w).norm(), u.dot(w));
    layout = {Vec2(u.norm(), 0), w.norm() * Vec2(std::cos(angle), std::sin(angle))};
  } else if (k >= (is_open ? 2u : 3u)) {
    const geometry::FlattenedRing flat = geometry::flatten_one_ring(centre, points, is_open);
    layout = flat.points;
    if (is_open) {
      // Not a half disk: an original triangle with both boundary edges of X (an ear kept as a base vertex) would
      // lie flat along the diameter and count as folded. The boundary angle stays below π, as in 3D if smaller.
      const double spread = std::min(std::numbers::pi / flat.exponent, kMaxBoundaryAngle) / std::numbers::pi;
      for (Vec2& p : layout) {
        const double angle = std::atan2(std::abs(p.y()), p.x()) * spread;  // in [0, π] before: a half disk
        p = p.norm() * Vec2(std::cos(angle), std::sin(angle));
      }
    }
  }
  if (layout.empty() || !geometry::is_star_shaped_fan(layout, is_open)) return uniform_layout(k, is_open);
  return layout;
}

}  // namespace

Vec3 barycentric_2d(const Vec2& q, const Vec2& a, const Vec2& b, const Vec2& c) {
  const double area = orient2d_fast(a, b, c);
  return Vec3(orient2d_fast(q, b, c), orient2d_fast(a, q, c), orient2d_fast(a, b, q)) / area;
}

BaseCharts::BaseCharts(const Hierarchy& hierarchy) : hierarchy_(hierarchy) {
  const IndexedMesh& base = hierarchy.base;
  const Connectivity topology(base);
  charts_.resize(base.vertex_count());
  star_faces_.resize(base.vertex_count());
  is_open_.assign(base.vertex_count(), 0);
  for (Index x = 0; x < base.vertex_count(); ++x) {
    if (topology.is_isolated(x)) continue;
    const std::vector<Index> ring = topology.one_ring(x);
    std::vector<Vec3> points;
    for (const Index w : ring) points.push_back(base.positions[w]);
    const std::vector<Vec2> layout = chart_layout(base.positions[x], points, topology.is_boundary_vertex(x));
    charts_[x].emplace_back(x, Vec2(0, 0));
    for (std::size_t j = 0; j < ring.size(); ++j) charts_[x].emplace_back(ring[j], layout[j]);
    star_faces_[x] = topology.vertex_faces(x);
    is_open_[x] = topology.is_boundary_vertex(x);
  }
  across_.assign(base.face_count(), {kInvalidIndex, kInvalidIndex, kInvalidIndex});
  for (Index h = 0; h < topology.halfedge_count(); ++h) {
    if (const Index o = topology.opposite(h); o != kInvalidIndex) across_[h / 3][h % 3] = topology.source(Connectivity::prev(o));
  }
  outer_.resize(base.vertex_count());
  face_charts_.resize(base.face_count());
  std::vector<Index> placed, frontier, next;
  for (Index x = 0; x < base.vertex_count(); ++x) {
    // Breadth first from the star: each base triangle across an edge of the last ring, unfolded flat across that
    // edge with its own shape (a hinge map), once per chart.
    placed = star_faces_[x];
    frontier = star_faces_[x];
    for (const Index g : star_faces_[x]) face_charts_[g].push_back(x);
    for (int ring = 1; ring <= kOuterRings; ++ring) {
      next.clear();
      for (const Index g : frontier) {
        const auto t = base.triangle(g);
        const std::array<Vec2, 3> from = extended_corners(x, g);
        for (int k = 0; k < 3; ++k) {
          const Index o = topology.opposite(3 * g + static_cast<Index>(k));
          if (o == kInvalidIndex) continue;
          const Index face = Connectivity::face(o);
          if (std::find(placed.begin(), placed.end(), face) != placed.end()) continue;
          // The edge a -> b of g and the face (b, a, apex) across it.
          const Index a = topology.source(3 * g + static_cast<Index>(k)), b = topology.target(3 * g + static_cast<Index>(k));
          const Index apex = topology.source(Connectivity::prev(o));
          const int ka = t[0] == a ? 0 : t[1] == a ? 1 : 2, kb = t[0] == b ? 0 : t[1] == b ? 1 : 2;
          const Vec2 pa = from[static_cast<std::size_t>(ka)], pb = from[static_cast<std::size_t>(kb)];
          Vec2 position;
          if (const Vec2* p = ring == 1 ? base_point(x, apex) : nullptr) {
            position = *p;  // the apex is on X's ring: its chart position keeps the star and the first ring joined
          } else {
            const Vec2 edge = pb - pa;
            const Vec3 e3 = base.positions[b] - base.positions[a], d3 = base.positions[apex] - base.positions[a];
            const double length2 = e3.squaredNorm();
            if (!(length2 > 0) || !(edge.squaredNorm() > 0)) continue;
            const double along = d3.dot(e3) / length2;
            const double across = (d3 - along * e3).norm() / std::sqrt(length2);
            position = pa + along * edge + across * Vec2(edge.y(), -edge.x());
          }
          const auto u = base.triangle(face);
          Outer outer{face, ring, {}};
          for (int j = 0; j < 3; ++j) {
            outer.corners[static_cast<std::size_t>(j)] = u[static_cast<std::size_t>(j)] == a ? pa : u[static_cast<std::size_t>(j)] == b ? pb : position;
          }
          outer_[x].push_back(outer);
          placed.push_back(face);
          next.push_back(face);
          face_charts_[face].push_back(x);
        }
      }
      std::swap(frontier, next);
    }
  }
}

std::array<Vec2, 3> BaseCharts::extended_corners(Index x, Index face) const {
  const auto t = hierarchy_.base.triangle(face);
  if (t[0] == x || t[1] == x || t[2] == x) return {*base_point(x, t[0]), *base_point(x, t[1]), *base_point(x, t[2])};
  for (const Outer& outer : outer_[x]) {
    if (outer.face == face) return outer.corners;
  }
  throw std::logic_error("maps: a base triangle outside the extended chart");
}

const Vec2* BaseCharts::base_point(Index x, Index b) const {
  for (const auto& [vertex, p] : charts_[x]) {
    if (vertex == b) return &p;
  }
  return nullptr;
}

bool BaseCharts::original_point(Index x, Index v, Vec2& out) const {
  return domain_point_in(x, hierarchy_.parameter[v], out);
}

bool BaseCharts::domain_point_in(Index x, const DomainPoint& d, Vec2& out) const {
  if (d.face == kInvalidIndex) return false;
  const auto t = hierarchy_.base.triangle(d.face);
  if (t[0] == x || t[1] == x || t[2] == x) {
    out = domain_point(x, d);
    return true;
  }
  // Not in a triangle around X, but possibly on the far edge of X's star or on one of its vertices.
  std::array<std::size_t, 3> slot{};
  int used = 0;
  out = Vec2::Zero();
  for (int k = 0; k < 3; ++k) {
    if (d.barycentric[k] == 0) continue;
    const auto& chart = charts_[x];
    const auto it = std::find_if(chart.begin(), chart.end(), [&](const auto& e) { return e.first == t[k]; });
    if (it == chart.end()) return false;
    slot[used++] = static_cast<std::size_t>(it - chart.begin());
    out += d.barycentric[k] * it->second;
  }
  if (used == 1) return true;
  if (used == 3) return false;
  // An edge of the star's rim joins ring neighbours that are consecutive (ring slots 1..k).
  const std::size_t k = charts_[x].size() - 1;
  const std::size_t a = std::min(slot[0], slot[1]), b = std::max(slot[0], slot[1]);
  return b == a + 1 || (!is_open_[x] && a == 1 && b == k);
}

void BaseCharts::candidate_charts(std::span<const Index> vertices, std::vector<Index>& out) const {
  out.clear();
  for (const Index v : vertices) add_candidates(hierarchy_.parameter[v], out);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

void BaseCharts::add_candidates(const DomainPoint& d, std::vector<Index>& out) const {
  if (d.face == kInvalidIndex) return;
  const auto t = hierarchy_.base.triangle(d.face);
  const bool on_rim = d.barycentric.minCoeff() == 0;
  for (int k = 0; k < 3; ++k) {
    out.push_back(t[k]);
    // A point on a base edge or vertex also lies in the stars of the vertices around it.
    if (on_rim && d.barycentric[k] > 0) {
      for (const auto& entry : charts_[t[k]]) out.push_back(entry.first);
    }
  }
}

bool BaseCharts::extended_point(Index x, const DomainPoint& d, Vec2& out, int rings) const {
  if (domain_point_in(x, d, out)) return true;
  if (d.face == kInvalidIndex) return false;
  const auto t = hierarchy_.base.triangle(d.face);
  for (const Outer& outer : outer_[x]) {
    if (outer.ring > rings) break;
    const auto corners = hierarchy_.base.triangle(outer.face);
    // d's triangle, or a point of d's triangle on an edge or corner of this one.
    std::array<int, 3> slot{};
    bool is_held = true;
    for (int k = 0; k < 3 && is_held; ++k) {
      const auto it = std::find(corners.begin(), corners.end(), t[static_cast<std::size_t>(k)]);
      slot[static_cast<std::size_t>(k)] = static_cast<int>(it - corners.begin());
      is_held = outer.face == d.face || d.barycentric[k] == 0 || it != corners.end();
    }
    if (!is_held) continue;
    out = Vec2::Zero();
    for (int k = 0; k < 3; ++k) {
      if (d.barycentric[k] != 0) out += d.barycentric[k] * outer.corners[static_cast<std::size_t>(slot[static_cast<std::size_t>(k)])];
    }
    return true;
  }
  return false;
}

void BaseCharts::add_extended_candidates(const DomainPoint& d, std::vector<Index>& out) const {
  add_candidates(d, out);
  if (d.face == kInvalidIndex) return;
  for (const Index x : across_[d.face]) {
    if (x != kInvalidIndex) out.push_back(x);
  }
}

void BaseCharts::add_wide_candidates(const DomainPoint& d, std::vector<Index>& out) const {
  if (d.face == kInvalidIndex) return;
  out.insert(out.end(), face_charts_[d.face].begin(), face_charts_[d.face].end());
  if (d.barycentric.minCoeff() > 0) return;
  // On a base edge or vertex: the triangles around it that hold it too.
  const auto t = hierarchy_.base.triangle(d.face);
  for (int k = 0; k < 3; ++k) {
    if (d.barycentric[k] == 0) continue;
    for (const Index g : star_faces_[t[static_cast<std::size_t>(k)]]) {
      const auto u = hierarchy_.base.triangle(g);
      bool holds = true;
      for (int j = 0; j < 3 && holds; ++j) {
        holds = d.barycentric[j] == 0 || std::find(u.begin(), u.end(), t[static_cast<std::size_t>(j)]) != u.end();
      }
      if (holds) out.insert(out.end(), face_charts_[g].begin(), face_charts_[g].end());
    }
  }
}

std::size_t BaseCharts::extended_face_count(Index x) const { return star_faces_[x].size() + outer_[x].size(); }

Index BaseCharts::extended_face(Index x, std::size_t i, std::array<Vec2, 3>& corners) const {
  if (i < star_faces_[x].size()) {
    corners = extended_corners(x, star_faces_[x][i]);
    return star_faces_[x][i];
  }
  const Outer& outer = outer_[x][i - star_faces_[x].size()];
  corners = outer.corners;
  return outer.face;
}

Vec2 BaseCharts::domain_point(Index x, const DomainPoint& p) const {
  const auto t = hierarchy_.base.triangle(p.face);
  Vec2 q = Vec2::Zero();
  for (int k = 0; k < 3; ++k) q += p.barycentric[k] * *base_point(x, t[k]);
  return q;
}

double BaseCharts::locate_in_star(Index x, const Vec2& q, DomainPoint& out) const {
  double best = -std::numeric_limits<double>::infinity();
  for (const Index f : star_faces_[x]) {
    const auto t = hierarchy_.base.triangle(f);
    const Vec3 w = barycentric_2d(q, *base_point(x, t[0]), *base_point(x, t[1]), *base_point(x, t[2]));
    if (w.minCoeff() > best) {
      best = w.minCoeff();
      out.face = f;
      out.barycentric = w;
    }
  }
  return best;
}

double BaseCharts::locate_in_extended(Index x, const Vec2& q, DomainPoint& out) const {
  double best = -std::numeric_limits<double>::infinity();
  std::array<Vec2, 3> c;
  for (std::size_t i = 0; i < extended_face_count(x); ++i) {
    const Index face = extended_face(x, i, c);
    const Vec3 w = barycentric_2d(q, c[0], c[1], c[2]);
    if (w.minCoeff() > best) {
      best = w.minCoeff();
      out.face = face;
      out.barycentric = w;
    }
  }
  return best;
}

}  // namespace meshlod::maps::detail
