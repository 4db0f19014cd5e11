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
  // Each original triangle joins the star of every base vertex all three of its vertices map around.
  std::vector<Index> candidates;
  for (Index f = 0; f < original.face_count(); ++f) {
    const auto t = original.triangle(f);
    charts_->candidate_charts(t, candidates);
    bool is_held = false, is_positive = false;
    for (const Index x : candidates) {
      Vec2 a, b, c;
      if (!charts_->original_point(x, t[0], a) || !charts_->original_point(x, t[1], b) ||
          !charts_->original_point(x, t[2], c)) {
        continue;
      }
      is_held = true;
      // A triangle flipped or collapsed in the chart cannot hold a point.
      if (!(orient2d_fast(a, b, c) > 0)) continue;
      is_positive = true;
      Star& star = stars_[x];
      star.faces.push_back(f);
      star.corners.insert(star.corners.end(), {a, b, c});
    }
    folded_triangles_ += is_held && !is_positive;
  }
  for (Star& star : stars_) build_grid(star);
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

SurfacePoint SurfaceLocator::locate(const DomainPoint& p) const {
  const auto t = hierarchy_.base.triangle(p.face);
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int a, int b) { return p.barycentric[a] > p.barycentric[b]; });
  SurfacePoint best;
  double best_score = -std::numeric_limits<double>::infinity();
  auto try_chart = [&](Index x, const Vec2& q) {
    SurfacePoint candidate;
    const double score = search(stars_[x], q, candidate);
    if (score > best_score) {
      best_score = score;
      best = candidate;
    }
    return best_score >= kInsideTolerance;
  };
  bool found = false;
  for (std::size_t i = 0; i < 3 && !found; ++i) {
    const Index x = t[static_cast<std::size_t>(order[i])];
    found = try_chart(x, charts_->domain_point(x, p));
  }
  if (!found && p.barycentric.minCoeff() == 0) {
    // On a base edge or vertex: the charts of the triangles on the other side hold the point too, and an original
    // triangle straddling the edge may be laid out the right way round only there.
    std::vector<Index> others;
    charts_->add_candidates(p, others);
    std::sort(others.begin(), others.end());
    others.erase(std::unique(others.begin(), others.end()), others.end());
    for (const Index x : others) {
      Vec2 q;
      if (x == t[0] || x == t[1] || x == t[2] || !charts_->domain_point_in(x, p, q)) continue;
      if (try_chart(x, q)) break;
    }
  }
  best.is_exact = best_score >= kInsideTolerance;
  if (best.face == kInvalidIndex) {
    // No original triangle around any corner (cannot happen for a hierarchy built from `original`): the point of
    // the flat base triangle is the best estimate.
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
