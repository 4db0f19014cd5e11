#include "meshlod/maps/surface_locator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "detail/base_charts.hpp"
#include "meshlod/geometry/predicates.hpp"

namespace meshlod::maps {

namespace {

constexpr double kInsideTolerance = -1e-9;

}  // namespace

SurfaceLocator::~SurfaceLocator() = default;

SurfaceLocator::SurfaceLocator(const IndexedMesh& original, const Hierarchy& hierarchy)
    : original_(original), hierarchy_(hierarchy), charts_(std::make_unique<detail::BaseCharts>(hierarchy)) {
  stars_.resize(hierarchy.base.vertex_count());
  extensions_.resize(hierarchy.base.vertex_count());
  // Each original triangle joins the star of every base vertex all three of its vertices map around, and the
  // extension of every base vertex whose first ring past the star (but not its star) holds them. One that is
  // positive in no star goes instead into every extended chart (all rings) that holds it: slivers of CAD meshes
  // and triangles left behind where the base is hardly coarser than the input reach several base triangles away.
  std::vector<Index> candidates;
  std::vector<std::pair<Index, std::array<Vec2, 3>>> placed;
  auto place = [&](const std::array<Index, 3>& t, int rings, bool& is_held, bool& is_positive) {
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    for (const Index x : candidates) {
      std::array<Vec2, 3> p;
      int in_star = 0;
      bool is_extended = true;
      for (int k = 0; k < 3 && is_extended; ++k) {
        if (charts_->original_point(x, t[k], p[k])) {
          ++in_star;
        } else {
          is_extended = charts_->extended_point(x, hierarchy.parameter[t[k]], p[k], rings);
        }
      }
      if (!is_extended) continue;
      is_held = is_held || in_star == 3;
      // A triangle flipped or collapsed in the chart cannot hold a point.
      if (!(orient2d_fast(p[0], p[1], p[2]) > 0)) continue;
      is_positive = is_positive || in_star == 3;
      placed.emplace_back(in_star == 3 ? x : x + hierarchy.base.vertex_count(), p);
    }
  };
  for (Index f = 0; f < original.face_count(); ++f) {
    const auto t = original.triangle(f);
    candidates.clear();
    placed.clear();
    for (const Index v : t) charts_->add_extended_candidates(hierarchy.parameter[v], candidates);
    bool is_held = false, is_positive = false;
    place(t, 1, is_held, is_positive);
    folded_triangles_ += is_held && !is_positive;
    if (!is_positive) {
      candidates.clear();
      placed.clear();
      for (const Index v : t) charts_->add_wide_candidates(hierarchy.parameter[v], candidates);
      bool wide_held = false, wide_positive = false;
      place(t, detail::kOuterRings, wide_held, wide_positive);
    }
    for (const auto& [slot, p] : placed) {
      Star& star = slot < hierarchy.base.vertex_count() ? stars_[slot] : extensions_[slot - hierarchy.base.vertex_count()];
      star.faces.push_back(f);
      star.corners.insert(star.corners.end(), p.begin(), p.end());
    }
  }
  for (Star& star : stars_) build_grid(star);
  for (Star& star : extensions_) build_grid(star);
  // A point is looked up in the extensions whose triangles overlap its base triangle (bounding boxes in the chart).
  covering_.resize(hierarchy.base.face_count());
  for (Index x = 0; x < hierarchy.base.vertex_count(); ++x) {
    const Star& extension = extensions_[x];
    if (extension.faces.empty()) continue;
    for (std::size_t i = 0; i < charts_->extended_face_count(x); ++i) {
      std::array<Vec2, 3> c;
      const Index face = charts_->extended_face(x, i, c);
      const Vec2 lo = c[0].cwiseMin(c[1]).cwiseMin(c[2]), hi = c[0].cwiseMax(c[1]).cwiseMax(c[2]);
      for (std::size_t k = 0; k < extension.faces.size(); ++k) {
        const Vec2* e = &extension.corners[3 * k];
        const Vec2 elo = e[0].cwiseMin(e[1]).cwiseMin(e[2]), ehi = e[0].cwiseMax(e[1]).cwiseMax(e[2]);
        if ((elo.array() <= hi.array()).all() && (lo.array() <= ehi.array()).all()) {
          covering_[face].push_back(x);
          break;
        }
      }
    }
  }
}

void SurfaceLocator::build_grid(Star& star) const {
  const std::size_t n = star.faces.size();
  if (n == 0) return;
  Vec2 lo = star.corners.front(), hi = star.corners.front();
  for (const Vec2& p : star.corners) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const int side = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(n))));
  star.side = side;
  star.min = lo;
  star.cell = ((hi - lo) / side).cwiseMax(Vec2::Constant(1e-300));
  auto cell_range = [&](std::size_t i, std::array<int, 4>& range) {
    Vec2 a = star.corners[3 * i], b = a;
    for (std::size_t k = 1; k < 3; ++k) {
      a = a.cwiseMin(star.corners[3 * i + k]);
      b = b.cwiseMax(star.corners[3 * i + k]);
    }
    range = {std::clamp(static_cast<int>((a.x() - lo.x()) / star.cell.x()), 0, side - 1),
             std::clamp(static_cast<int>((b.x() - lo.x()) / star.cell.x()), 0, side - 1),
             std::clamp(static_cast<int>((a.y() - lo.y()) / star.cell.y()), 0, side - 1),
             std::clamp(static_cast<int>((b.y() - lo.y()) / star.cell.y()), 0, side - 1)};
  };
  const std::size_t cells = static_cast<std::size_t>(side) * static_cast<std::size_t>(side);
  star.cell_offsets.assign(cells + 1, 0);
  std::array<int, 4> range{};
  for (std::size_t i = 0; i < n; ++i) {
    cell_range(i, range);
    for (int r = range[2]; r <= range[3]; ++r) {
      for (int c = range[0]; c <= range[1]; ++c) ++star.cell_offsets[static_cast<std::size_t>(r * side + c) + 1];
    }
  }
  for (std::size_t i = 1; i < star.cell_offsets.size(); ++i) star.cell_offsets[i] += star.cell_offsets[i - 1];
  star.cell_faces.resize(star.cell_offsets.back());
  std::vector<Index> fill(star.cell_offsets.begin(), star.cell_offsets.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    cell_range(i, range);
    for (int r = range[2]; r <= range[3]; ++r) {
      for (int c = range[0]; c <= range[1]; ++c) {
        star.cell_faces[fill[static_cast<std::size_t>(r * side + c)]++] = static_cast<Index>(i);
      }
    }
  }
}

double SurfaceLocator::search(const Star& star, const Vec2& q, SurfacePoint& out) const {
  double best = -std::numeric_limits<double>::infinity();
  if (star.faces.empty()) return best;
  const int c = static_cast<int>(std::floor((q.x() - star.min.x()) / star.cell.x()));
  const int r = static_cast<int>(std::floor((q.y() - star.min.y()) / star.cell.y()));
  if (c < -1 || r < -1 || c > star.side || r > star.side) return best;  // outside the star (beyond rounding)
  const std::size_t cell = static_cast<std::size_t>(std::clamp(r, 0, star.side - 1) * star.side +
                                                    std::clamp(c, 0, star.side - 1));
  for (Index i = star.cell_offsets[cell]; i < star.cell_offsets[cell + 1]; ++i) {
    const Index k = star.cell_faces[i];
    const Vec3 w = detail::barycentric_2d(q, star.corners[3 * k], star.corners[3 * k + 1], star.corners[3 * k + 2]);
    if (w.minCoeff() > best) {
      best = w.minCoeff();
      out.face = star.faces[k];
      out.barycentric = w;
    }
  }
  return best;
}

double SurfaceLocator::nearest(const Star& star, const Vec2& q, SurfacePoint& out) const {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < star.faces.size(); ++k) {
    const Vec2* c = &star.corners[3 * k];
    Vec3 w = detail::barycentric_2d(q, c[0], c[1], c[2]);
    if (w.minCoeff() < 0) {
      // Outside: the nearest point lies on an edge.
      double edge_best = std::numeric_limits<double>::infinity();
      for (int e = 0; e < 3; ++e) {
        const Vec2 a = c[e], d = c[(e + 1) % 3] - c[e];
        const double s = std::clamp((q - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
        const double distance = (a + s * d - q).squaredNorm();
        if (distance < edge_best) {
          edge_best = distance;
          w = Vec3::Zero();
          w[e] = 1 - s;
          w[(e + 1) % 3] = s;
        }
      }
      if (!(edge_best < best)) continue;
      best = edge_best;
    } else {
      best = 0;
    }
    out.face = star.faces[k];
    out.barycentric = w;
    if (best == 0) break;
  }
  return best;
}

void SurfaceLocator::locate_nearest(const DomainPoint& p, const std::vector<Index>& charts, SurfacePoint& out) const {
  // Chart distances are compared in 3D units: a chart's scale at p is the ratio of p's base triangle's area in 3D
  // to its area in the chart.
  const auto t = hierarchy_.base.triangle(p.face);
  const auto& b = hierarchy_.base.positions;
  const double area = (b[t[1]] - b[t[0]]).cross(b[t[2]] - b[t[0]]).norm();
  double best = std::numeric_limits<double>::infinity();
  for (const Index x : charts) {
    std::array<Vec2, 3> corner;
    Vec2 q;
    bool is_held = charts_->extended_point(x, p, q);
    for (int k = 0; k < 3 && is_held; ++k) {
      is_held = charts_->extended_point(x, {p.face, Vec3::Unit(k)}, corner[static_cast<std::size_t>(k)]);
    }
    const double chart_area = is_held ? std::abs(orient2d_fast(corner[0], corner[1], corner[2])) : 0;
    if (!(chart_area > 0)) continue;
    const double scale = area / chart_area;
    for (const Star* star : {&stars_[x], &extensions_[x]}) {
      SurfacePoint candidate;
      const double distance = nearest(*star, q, candidate) * scale;
      if (distance < best) {
        best = distance;
        out = candidate;
      }
    }
  }
}

SurfacePoint SurfaceLocator::locate(const DomainPoint& p) const {
  const auto t = hierarchy_.base.triangle(p.face);
  SurfacePoint best;
  double best_score = -std::numeric_limits<double>::infinity();
  auto try_chart = [&](const Star& star, const Vec2& q) {
    SurfacePoint candidate;
    const double score = search(star, q, candidate);
    if (score > best_score) {
      best_score = score;
      best = candidate;
    }
    return best_score >= kInsideTolerance;
  };
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return p.barycentric[a] > p.barycentric[b]; });
  bool found = false;
  for (std::size_t i = 0; i < 3 && !found; ++i) {
    const Index x = t[static_cast<std::size_t>(order[i])];
    found = try_chart(stars_[x], charts_->domain_point(x, p));
  }
  std::vector<Index> others;
  if (!found && p.barycentric.minCoeff() == 0) {
    // On a base edge or vertex: the charts of the triangles on the other side hold the point too, and an original
    // triangle straddling the edge may be laid out the right way round only there.
    charts_->add_candidates(p, others);
    std::sort(others.begin(), others.end());
    others.erase(std::unique(others.begin(), others.end()), others.end());
    for (const Index x : others) {
      Vec2 q;
      if (x == t[0] || x == t[1] || x == t[2] || !charts_->domain_point_in(x, p, q)) continue;
      if ((found = try_chart(stars_[x], q))) break;
    }
  }
  if (!found) {
    // The triangles leaving the stars, in the extended charts.
    others.clear();
    charts_->add_extended_candidates(p, others);
    others.insert(others.end(), covering_[p.face].begin(), covering_[p.face].end());
    std::sort(others.begin(), others.end());
    others.erase(std::unique(others.begin(), others.end()), others.end());
    for (const Index x : others) {
      Vec2 q;
      if (charts_->extended_point(x, p, q) && (found = try_chart(extensions_[x], q))) break;
    }
    if (!found) locate_nearest(p, others, best);
  }
  best.is_exact = found;
  if (best.face == kInvalidIndex) {
    // No original triangle in any chart around p (cannot happen for a hierarchy built from `original`): the point
    // of the flat base triangle is the best estimate.
    const auto& b = hierarchy_.base.positions;
    best.position = p.barycentric[0] * b[t[0]] + p.barycentric[1] * b[t[1]] + p.barycentric[2] * b[t[2]];
    return best;
  }
  best.barycentric = best.barycentric.cwiseMax(0.0);
  best.barycentric /= best.barycentric.sum();
  const auto f = original_.triangle(best.face);
  best.position = best.barycentric[0] * original_.positions[f[0]] + best.barycentric[1] * original_.positions[f[1]] +
                  best.barycentric[2] * original_.positions[f[2]];
  return best;
}

}  // namespace meshlod::maps
