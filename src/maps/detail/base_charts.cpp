#include "base_charts.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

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
  for (Index x = 0; x < base.vertex_count(); ++x) {
    for (const Index g : star_faces_[x]) {
      // The rim edge a -> b of star face (x, a, b) and the face (b, a, apex) across it.
      const auto t = base.triangle(g);
      const int k = t[0] == x ? 0 : t[1] == x ? 1 : 2;
      const Index h = 3 * g + static_cast<Index>((k + 1) % 3);
      const Index o = topology.opposite(h);
      if (o == kInvalidIndex) continue;
      const Index face = Connectivity::face(o), apex = topology.source(Connectivity::prev(o));
      if (apex == x || std::any_of(outer_[x].begin(), outer_[x].end(), [&](const Outer& e) { return e.face == face; })) {
        continue;
      }
      if (const Vec2* p = base_point(x, apex)) {
        outer_[x].push_back({face, apex, *p});
        continue;
      }
      // Unfold: the apex goes to the far side of the rim edge, the triangle keeping its 3D shape.
      const Index a = topology.source(h), b = topology.target(h);
      const Vec2 pa = *base_point(x, a), edge = *base_point(x, b) - pa;
      const Vec3 e3 = base.positions[b] - base.positions[a], d3 = base.positions[apex] - base.positions[a];
      const double length2 = e3.squaredNorm();
      if (!(length2 > 0) || !(edge.squaredNorm() > 0)) continue;
      const double along = d3.dot(e3) / length2;
      const double across = (d3 - along * e3).norm() / std::sqrt(length2);
      outer_[x].push_back({face, apex, pa + along * edge + across * Vec2(edge.y(), -edge.x())});
    }
  }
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

bool BaseCharts::extended_point(Index x, const DomainPoint& d, Vec2& out) const {
  if (domain_point_in(x, d, out)) return true;
  if (d.face == kInvalidIndex) return false;
  const auto t = hierarchy_.base.triangle(d.face);
  for (const Outer& outer : outer_[x]) {
    const auto corners = hierarchy_.base.triangle(outer.face);
    // d's triangle, or a point of d's triangle on an edge or corner of this one.
    bool is_held = true;
    for (int k = 0; k < 3 && is_held; ++k) {
      is_held = outer.face == d.face || d.barycentric[k] == 0 ||
                std::find(corners.begin(), corners.end(), t[k]) != corners.end();
    }
    if (!is_held) continue;
    out = Vec2::Zero();
    for (int k = 0; k < 3; ++k) {
      if (d.barycentric[k] != 0) out += d.barycentric[k] * (t[k] == outer.apex ? outer.position : *base_point(x, t[k]));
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

}  // namespace meshlod::maps::detail
