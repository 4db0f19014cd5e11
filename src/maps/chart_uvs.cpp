#include "meshlod/maps/chart_uvs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/format.h>

#include "detail/base_charts.hpp"
#include "detail/chart_unfolding.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/geometry/predicates.hpp"

namespace meshlod::maps {

namespace {

// A corner this far out of its chart's base triangle (in barycentrics) is rounding, not a straddling triangle.
constexpr double kRounding = 1e-12;

// Space around each region, as a fraction of a cell: keeps regions apart (also for bilinear texture lookups).
constexpr double kCellPad = 0.02;

// How the corners of one original triangle lie in one candidate chart.
struct Placement {
  Index chart = kInvalidIndex;
  std::array<Vec3, 3> barycentric{};
  double reach = std::numeric_limits<double>::infinity();
  bool is_positive = false;
  Index star = kInvalidIndex;  ///< the base vertex whose z^a chart laid the corners out; invalid: the unfolding
};

bool is_positive(const std::array<Vec3, 3>& b) {
  return orient2d_fast(Vec2(b[0][1], b[0][2]), Vec2(b[1][1], b[1][2]), Vec2(b[2][1], b[2][2])) > 0;
}

double reach_of(const std::array<Vec3, 3>& b) {
  double lowest = 0;
  for (const Vec3& w : b) lowest = std::min(lowest, w.minCoeff());
  return -lowest;
}

}  // namespace

ChartAtlas::ChartAtlas(std::size_t charts, double reach)
    : side_(std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>((charts + 1) / 2)))))),
      reach_(reach) {
  if (!(reach >= 0 && reach <= kMaxChartReach)) throw InvalidInput("chart atlas: the reach must be in [0, 1]");
}

std::array<Vec2, 3> ChartAtlas::triangle(Index t) const {
  const double cell = 1.0 / static_cast<double>(side_);
  const std::size_t k = t / 2;
  const Vec2 origin(static_cast<double>(k % side_) * cell, static_cast<double>(k / side_) * cell);
  // The region: a right triangle of leg `region` at origin + pad; the base triangle's leg s inside it, r·s in.
  const double region = cell * (1 - 3 * kCellPad);
  const double s = region / (1 + 3 * reach_);
  const Vec2 a = origin + Vec2::Constant(cell * kCellPad + reach_ * s);
  std::array<Vec2, 3> corners{a, a + Vec2(s, 0), a + Vec2(0, s)};
  if (t % 2 == 1) {  // the upper half of the cell: point-reflected through its centre (orientation kept)
    const Vec2 centre = origin + Vec2::Constant(cell / 2);
    for (Vec2& p : corners) p = 2 * centre - p;
  }
  return corners;
}

Vec2 ChartAtlas::uv(Index t, const Vec3& b) const {
  const auto c = triangle(t);
  return b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
}

Vec3 ChartAtlas::barycentric(Index t, const Vec2& q) const {
  const auto c = triangle(t);
  return detail::barycentric_2d(q, c[0], c[1], c[2]);
}

ChartUvs chart_uvs(const IndexedMesh& original, const Hierarchy& hierarchy) {
  if (!original.is_triangle_mesh()) throw InvalidInput("chart_uvs: the mesh must be a triangle mesh");
  check_consistent(original);  // every index names a vertex
  if (hierarchy.parameter.size() != original.vertex_count()) {
    throw InvalidInput(fmt::format("chart_uvs: the hierarchy maps {} vertices, the mesh has {} (not built from it)",
                                   hierarchy.parameter.size(), original.vertex_count()));
  }
  const detail::BaseCharts charts(hierarchy);
  const detail::ChartUnfolding unfolding(hierarchy, charts);
  ChartUvs out;
  const std::size_t faces = original.face_count();
  std::vector<Placement> placed(faces);
  double reach = 0;
  std::vector<Index> candidates, stars;
  for (Index f = 0; f < faces; ++f) {
    const auto t = original.triangle(f);
    std::array<DomainPoint, 3> d;
    for (int k = 0; k < 3; ++k) {
      d[static_cast<std::size_t>(k)] = hierarchy.parameter[t[static_cast<std::size_t>(k)]];
      if (d[static_cast<std::size_t>(k)].face >= hierarchy.base.face_count()) {
        throw InvalidInput("chart_uvs: a vertex of a face is not mapped by the hierarchy (not built from this mesh)");
      }
    }
    // Candidates: the base triangles holding a corner. The best holds all three, positive, nearest.
    candidates.clear();
    for (const DomainPoint& corner : d) unfolding.add_holding_faces(corner, candidates);
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    Placement& best = placed[f];
    for (const Index candidate : candidates) {
      Placement p;
      p.chart = candidate;
      bool is_held = true;
      for (std::size_t k = 0; k < 3 && is_held; ++k) is_held = unfolding.express(p.chart, d[k], p.barycentric[k]);
      if (!is_held) continue;
      p.reach = reach_of(p.barycentric);
      p.is_positive = is_positive(p.barycentric);
      if (best.chart == kInvalidIndex || (p.is_positive && !best.is_positive) ||
          (p.is_positive == best.is_positive && p.reach < best.reach)) {
        best = p;
      }
    }
    // Positive in no unfolding (a thin triangle the hinge maps fold) but in the z^a chart of a base vertex whose
    // star holds it: all three corners from that chart, in the star triangle they reach least far out of.
    if (!best.is_positive) {
      charts.candidate_charts(t, stars);
      for (const Index x : stars) {
        std::array<Vec2, 3> q;
        bool is_held = true;
        for (std::size_t k = 0; k < 3 && is_held; ++k) is_held = charts.original_point(x, t[k], q[k]);
        if (!is_held || !(orient2d_fast(q[0], q[1], q[2]) > 0)) continue;
        for (const Index candidate : candidates) {
          const auto corners = hierarchy.base.triangle(candidate);
          const Vec2 *a = charts.base_point(x, corners[0]), *b = charts.base_point(x, corners[1]),
                     *c = charts.base_point(x, corners[2]);
          if (a == nullptr || b == nullptr || c == nullptr || std::find(corners.begin(), corners.end(), x) == corners.end()) {
            continue;  // not a triangle of X's star
          }
          Placement p;
          p.chart = candidate;
          p.star = x;
          for (std::size_t k = 0; k < 3; ++k) p.barycentric[k] = detail::barycentric_2d(q[k], *a, *b, *c);
          p.reach = reach_of(p.barycentric);
          p.is_positive = is_positive(p.barycentric);
          if (p.is_positive && (!best.is_positive || p.reach < best.reach)) best = p;
        }
      }
    }
    if (best.chart == kInvalidIndex) {
      ++out.unplaced_faces;
      continue;
    }
    if (best.reach > kRounding) ++out.straddling_faces;
    if (best.reach > kMaxChartReach) {
      ++out.overreaching_faces;
    } else {
      reach = std::max(reach, best.reach);
    }
  }
  out.atlas = ChartAtlas(hierarchy.base.face_count(), reach);

  out.mesh = original;
  out.mesh.uvs.clear();
  CornerAttribute<Vec2>& uvs = out.mesh.corner_uvs;
  uvs.values.clear();
  uvs.indices.assign(original.indices.size(), 0);
  out.face_chart.assign(faces, kInvalidIndex);
  // One UV per (vertex, chart): corners of the same vertex in the same chart share it, except a corner outside the
  // chart's triangle laid out by a star's z^a chart instead of the unfolding: one UV per (vertex, chart, star).
  std::map<std::array<Index, 3>, Index> shared;  // (vertex, chart, star or kInvalidIndex) -> UV
  auto add_uv = [&](Index v, Index chart, Index star, const Vec2& uv) {
    const auto [it, is_new] = shared.try_emplace({v, chart, star}, static_cast<Index>(uvs.values.size()));
    if (is_new) uvs.values.push_back(uv);
    return it->second;
  };
  for (Index f = 0; f < faces; ++f) {
    const auto t = original.triangle(f);
    const Placement& p = placed[f];
    std::array<Vec2, 3> corner;
    for (std::size_t k = 0; k < 3; ++k) {
      // An unplaced triangle: each corner at Π in its own base triangle (reported; none on a sound hierarchy).
      const Index chart = p.chart != kInvalidIndex ? p.chart : hierarchy.parameter[t[k]].face;
      const Vec3 b = p.chart != kInvalidIndex ? p.barycentric[k] : hierarchy.parameter[t[k]].barycentric;
      corner[k] = out.atlas.uv(chart, b);
      const bool is_outside = p.chart != kInvalidIndex && b.minCoeff() < -kRounding;
      uvs.indices[3 * f + k] = add_uv(t[k], chart, is_outside ? p.star : kInvalidIndex, corner[k]);
    }
    out.face_chart[f] = p.chart;
    out.flipped_faces += !(orient2d_fast(corner[0], corner[1], corner[2]) > 0);
  }
  return out;
}

}  // namespace meshlod::maps
