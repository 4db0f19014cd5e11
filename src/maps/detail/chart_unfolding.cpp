#include "chart_unfolding.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace meshlod::maps::detail {

ChartUnfolding::ChartUnfolding(const Hierarchy& hierarchy, const BaseCharts& charts)
    : hierarchy_(hierarchy), charts_(charts), topology_(hierarchy.base) {
  const IndexedMesh& base = hierarchy.base;
  apex_.assign(base.indices.size(), Vec3::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (Index h = 0; h < topology_.halfedge_count(); ++h) {
    const Index o = topology_.opposite(h);
    if (o == kInvalidIndex) continue;
    const auto t = base.triangle(h / 3);
    const Vec3 p0 = base.positions[t[0]], e1 = base.positions[t[1]] - p0, e2 = base.positions[t[2]] - p0;
    // t's plane in 2D: p0 at the origin, e1 along x.
    const double l1 = e1.norm();
    const Vec3 x = e1 / l1, y3 = e2 - e2.dot(x) * x;
    if (!(l1 > 0) || !(y3.norm() > 0)) continue;  // a degenerate base triangle: the star charts instead
    const Vec3 y = y3 / y3.norm();
    auto flat = [&](const Vec3& p) { return Vec2((p - p0).dot(x), (p - p0).dot(y)); };
    const Vec2 a = flat(base.positions[topology_.source(h)]), b = flat(base.positions[topology_.target(h)]);
    const Vec3 a3 = base.positions[topology_.source(h)], e3 = base.positions[topology_.target(h)] - a3;
    const Vec3 d3 = base.positions[topology_.source(Connectivity::prev(o))] - a3;
    const double along = d3.dot(e3) / e3.squaredNorm();
    const double across = (d3 - along * e3).norm() / e3.norm();
    const Vec2 edge = b - a;
    // Right of a -> b is outside t (t is counter-clockwise in its plane).
    const Vec2 apex = a + along * edge + across * Vec2(edge.y(), -edge.x());
    apex_[h] = barycentric_2d(apex, flat(p0), flat(base.positions[t[1]]), flat(base.positions[t[2]]));
  }
}

void ChartUnfolding::add_holding_faces(const DomainPoint& d, std::vector<Index>& out) const {
  const auto u = hierarchy_.base.triangle(d.face);
  std::array<Index, 3> support{};
  int used = 0;
  for (int k = 0; k < 3; ++k) {
    if (d.barycentric[k] != 0) support[static_cast<std::size_t>(used++)] = u[static_cast<std::size_t>(k)];
  }
  if (used == 3) {
    out.push_back(d.face);
    return;
  }
  for (const Index g : topology_.vertex_faces(support[0])) {
    const auto w = hierarchy_.base.triangle(g);
    if (used == 1 || std::find(w.begin(), w.end(), support[1]) != w.end()) out.push_back(g);
  }
}

bool ChartUnfolding::express(Index t, const DomainPoint& d, Vec3& out) const {
  const IndexedMesh& base = hierarchy_.base;
  const auto corners = base.triangle(t);
  const auto u = base.triangle(d.face);
  auto slot = [&](Index v) { return corners[0] == v ? 0 : corners[1] == v ? 1 : corners[2] == v ? 2 : -1; };
  // In t's closure: the nonzero barycentrics belong to corners of t.
  out = Vec3::Zero();
  bool is_closed = true;
  for (int k = 0; k < 3 && is_closed; ++k) {
    if (d.barycentric[k] == 0) continue;
    const int s = slot(u[static_cast<std::size_t>(k)]);
    is_closed = s >= 0;
    if (is_closed) out[s] += d.barycentric[k];
  }
  if (is_closed) return true;
  // In the closure of a triangle across an edge of t (the apex its only corner outside t): the hinge map.
  for (int k = 0; k < 3; ++k) {
    const Index h = 3 * t + static_cast<Index>(k);
    const Index o = topology_.opposite(h);
    if (o == kInvalidIndex || std::isnan(apex_[h][0])) continue;
    const Index apex = topology_.source(Connectivity::prev(o));
    out = Vec3::Zero();
    bool is_held = true;
    for (int j = 0; j < 3 && is_held; ++j) {
      if (d.barycentric[j] == 0) continue;
      const Index v = u[static_cast<std::size_t>(j)];
      const int s = slot(v);
      is_held = s >= 0 || v == apex;
      out += d.barycentric[j] * (s >= 0 ? Vec3::Unit(s) : apex_[h]);
    }
    if (is_held) return true;
  }
  // Around one corner of t: that corner's star chart (a corner shared with d's triangle first, so that all points
  // of one base triangle take the same chart), then the extended charts.
  std::array<Index, 3> order = corners;
  std::stable_partition(order.begin(), order.end(),
                        [&](Index x) { return std::find(u.begin(), u.end(), x) != u.end(); });
  for (const bool is_extended : {false, true}) {
    for (const Index x : order) {
      Vec2 q;
      const bool is_held = is_extended ? charts_.extended_point(x, d, q) : charts_.domain_point_in(x, d, q);
      if (!is_held) continue;
      out = barycentric_2d(q, *charts_.base_point(x, corners[0]), *charts_.base_point(x, corners[1]),
                           *charts_.base_point(x, corners[2]));
      return true;
    }
  }
  return false;
}

}  // namespace meshlod::maps::detail
