#include "solid/detail/feasible_simplification.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "meshlod/simplify/simplify.hpp"
#include "solid/detail/triangle_box_overlap.hpp"

namespace meshlod::solid::detail {
namespace {

/// Half side of a cell shrunk by a margin above the rounding of the separating-axis test: a triangle touching a
/// uniform cell's face stays feasible, and one that only touches a grey cell's face does not count as entering it.
double shrunk_half(const LevelSurface& surface) { return 0.5 * surface.cell_side * (1 - 1e-7); }

/// Visits the cells of depth surface.level that the triangle (a, b, c) enters: visit(grey index, or kInvalidIndex
/// for a uniform cell or one outside the root); stops when visit returns false. Cells are scanned in columns along
/// the axis w nearest the triangle's normal, each column only over the range its plane crosses there (the whole
/// bounding box for a degenerate triangle), so the work follows the triangle's area rather than its box's volume.
template <class Visit>
bool for_each_entered_cell(const SolidOctree& octree, const LevelSurface& surface, const Vec3& a, const Vec3& b,
                           const Vec3& c, Visit&& visit) {
  const double side = surface.cell_side;
  const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  const Vec3 normal = (b - a).cross(c - a);
  int w = 2;
  normal.cwiseAbs().maxCoeff(&w);
  const int u = (w + 1) % 3, v = (w + 2) % 3;
  const bool flat = std::abs(normal[w]) > 1e-12 * (hi - lo).squaredNorm();
  const double margin = 1e-6 * side;
  const std::vector<std::uint64_t>& grey = octree.grey_cells(surface.level);
  const std::int64_t cells = std::int64_t{1} << surface.level;
  const double half = shrunk_half(surface);
  const double inset = 0.5 * side - half;  // how far the shrunk cell's faces lie inside the cell's
  const auto cell_of = [&](double x) { return static_cast<std::int64_t>(std::floor(x / side)); };
  // The plane's w over the rectangle [u0, u1] x [v0, v1]: its range is reached at the corners.
  const auto plane_range = [&](double u0, double u1, double v0, double v1) {
    std::pair<double, double> range{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (int corner = 0; corner < 4; ++corner) {
      const double x_u = ((corner & 1) ? u1 : u0) - a[u], x_v = ((corner >> 1) ? v1 : v0) - a[v];
      const double x_w = a[w] - (normal[u] * x_u + normal[v] * x_v) / normal[w];
      range = {std::min(range.first, x_w), std::max(range.second, x_w)};
    }
    return range;
  };
  // Whether (x_u, x_v) lies inside the triangle's projection along w by more than a rounding margin.
  const Vec3* corners[3] = {&a, &b, &c};
  const auto inside_projection = [&](double x_u, double x_v) {
    for (int e = 0; e < 3; ++e) {
      const Vec3& p = *corners[e];
      const Vec3& q = *corners[(e + 1) % 3];
      const double edge = (q[u] - p[u]) * (x_v - p[v]) - (q[v] - p[v]) * (x_u - p[u]);
      if (!(edge * normal[w] > 1e-9 * side * (std::abs(q[u] - p[u]) + std::abs(q[v] - p[v])) * std::abs(normal[w]))) {
        return false;
      }
    }
    return true;
  };
  for (std::int64_t cu = cell_of(lo[u]); cu <= cell_of(hi[u]); ++cu) {
    for (std::int64_t cv = cell_of(lo[v]); cv <= cell_of(hi[v]); ++cv) {
      const double u0 = static_cast<double>(cu) * side, v0 = static_cast<double>(cv) * side;
      double w_lo = lo[w], w_hi = hi[w];
      // A column wholly inside the triangle's projection: over its shrunk cross-section the triangle is the plane,
      // so a cell is entered iff its shrunk w-interval meets the plane's range there; no separating-axis test.
      bool interior = false;
      std::pair<double, double> reach{};
      if (flat) {
        const auto [plane_lo, plane_hi] = plane_range(u0, u0 + side, v0, v0 + side);
        w_lo = std::max(w_lo, plane_lo - margin);
        w_hi = std::min(w_hi, plane_hi + margin);
        interior = inside_projection(u0, v0) && inside_projection(u0 + side, v0) &&
                   inside_projection(u0, v0 + side) && inside_projection(u0 + side, v0 + side);
        if (interior) reach = plane_range(u0 + inset, u0 + side - inset, v0 + inset, v0 + side - inset);
      }
      for (std::int64_t cw = cell_of(w_lo); cw <= cell_of(w_hi); ++cw) {
        if (interior) {
          const double cell_lo = static_cast<double>(cw) * side + inset, cell_hi = cell_lo + side - 2 * inset;
          if (cell_hi < reach.first - margin || cell_lo > reach.second + margin) continue;  // not entered
          if (!(cell_lo < reach.second - margin && cell_hi > reach.first + margin)) interior = false;  // too close
        }
        std::int64_t cell[3];
        cell[u] = cu;
        cell[v] = cv;
        cell[w] = cw;
        const Vec3 centre = (Vec3(static_cast<double>(cell[0]), static_cast<double>(cell[1]),
                                  static_cast<double>(cell[2])) + Vec3::Constant(0.5)) * side;
        if (!interior && !triangle_overlaps_box(centre, half, a, b, c)) continue;
        Index index = kInvalidIndex;
        if (std::min({cell[0], cell[1], cell[2]}) >= 0 && std::max({cell[0], cell[1], cell[2]}) < cells) {
          const std::uint64_t key = SolidOctree::key(static_cast<std::uint64_t>(cell[0]),
                                                     static_cast<std::uint64_t>(cell[1]),
                                                     static_cast<std::uint64_t>(cell[2]));
          const auto it = std::lower_bound(grey.begin(), grey.end(), key);
          if (it != grey.end() && *it == key) index = static_cast<Index>(it - grey.begin());
        }
        if (!visit(index)) return false;
      }
    }
  }
  return true;
}

/// The per-collapse test of simplify_feasibly() as a simplify() observer. It keeps its own copy of the triangles
/// (input indices are stable during simplify()) and, per grey cell, how many triangles enter it.
class FeasibleCollapses final : public SimplifyObserver {
 public:
  FeasibleCollapses(const SolidOctree& octree, const LevelSurface& surface) : octree_(octree), surface_(surface) {}

  void on_start(const IndexedMesh& input) override {
    positions_ = input.positions;
    corners_ = input.indices;
    faces_of_.assign(positions_.size(), {});
    entering_.assign(octree_.grey_cells(surface_.level).size(), 0);
    for (Index f = 0; 3 * f < corners_.size(); ++f) {
      for (int k = 0; k < 3; ++k) faces_of_[corners_[3 * f + k]].push_back(f);
      (void)for_each_entered_cell(octree_, surface_, positions_[corners_[3 * f]], positions_[corners_[3 * f + 1]],
                                  positions_[corners_[3 * f + 2]], [&](Index cell) {
                                    if (cell != kInvalidIndex) ++entering_[cell];
                                    return true;
                                  });
    }
  }

  bool allow_collapse(Index kept, Index removed, const Vec3& new_position) override {
    pending_ = {kept, removed};
    delta_.clear();
    // New triangles first: a refused collapse (the usual case late in the run) then costs no old ones.
    for (const bool after : {true, false}) {
      for (const Index v : {kept, removed}) {
        for (const Index f : faces_of_[v]) {
          const Index* t = &corners_[3 * f];
          if (t[0] == kInvalidIndex || (v == removed && (t[0] == kept || t[1] == kept || t[2] == kept))) continue;
          if (!after) {
            count(positions_[t[0]], positions_[t[1]], positions_[t[2]], -1);
            continue;
          }
          if (v == kept && (t[0] == removed || t[1] == removed || t[2] == removed)) continue;  // deleted face
          Vec3 p[3];
          for (int k = 0; k < 3; ++k) p[k] = t[k] == kept || t[k] == removed ? new_position : positions_[t[k]];
          if (!count(p[0], p[1], p[2], +1)) return false;
        }
      }
    }
    std::sort(delta_.begin(), delta_.end());
    for (std::size_t n = 0; n < delta_.size();) {
      const Index cell = delta_[n].first;
      int change = 0;
      for (; n < delta_.size() && delta_[n].first == cell; ++n) change += delta_[n].second;
      if (static_cast<long long>(entering_[cell]) + change <= 0) return false;  // the surface would leave it
    }
    return true;
  }

  void on_collapse(const CollapseRecord& record) override {
    if (record.kept != pending_[0] || record.removed != pending_[1]) {
      throw std::logic_error("solid: a collapse was applied without being allowed");
    }
    for (const auto& [cell, change] : delta_) {
      entering_[cell] = static_cast<Index>(static_cast<long long>(entering_[cell]) + change);
    }
    for (const Index f : record.removed_faces) std::fill_n(&corners_[3 * f], 3, kInvalidIndex);
    std::vector<Index>& kept_faces = faces_of_[record.kept];
    std::erase_if(kept_faces, [&](Index f) { return corners_[3 * f] == kInvalidIndex; });
    for (const Index f : faces_of_[record.removed]) {
      Index* t = &corners_[3 * f];
      if (t[0] == kInvalidIndex) continue;
      *std::find(t, t + 3, record.removed) = record.kept;
      kept_faces.push_back(f);
    }
    faces_of_[record.removed] = {};
    positions_[record.kept] = record.new_position;
  }

 private:
  /// Adds `change` to every grey cell the triangle enters; false (and stops) when it enters a uniform cell.
  bool count(const Vec3& a, const Vec3& b, const Vec3& c, int change) {
    return for_each_entered_cell(octree_, surface_, a, b, c, [&](Index cell) {
      if (cell == kInvalidIndex) return false;
      delta_.emplace_back(cell, change);
      return true;
    });
  }

  const SolidOctree& octree_;
  const LevelSurface& surface_;
  std::vector<Vec3> positions_;
  std::vector<Index> corners_;                 ///< 3 per face; kInvalidIndex once deleted
  std::vector<std::vector<Index>> faces_of_;   ///< faces around each vertex (may list deleted ones)
  std::vector<Index> entering_;                ///< per grey cell of the level: triangles entering it
  std::vector<std::pair<Index, int>> delta_;   ///< the allowed collapse's changes to entering_
  std::array<Index, 2> pending_{kInvalidIndex, kInvalidIndex};
};

}  // namespace

bool in_grey_cells(const SolidOctree& octree, const LevelSurface& surface, const Vec3& a, const Vec3& b,
                   const Vec3& c) {
  return for_each_entered_cell(octree, surface, a, b, c, [](Index cell) { return cell != kInvalidIndex; });
}

void simplify_feasibly(const SolidOctree& octree, const LevelSurface& surface, std::vector<bool> locked,
                       IndexedMesh& mesh) {
  FeasibleCollapses feasible(octree, surface);
  (void)simplify(mesh, {.method = SimplifyMethod::qem, .target_faces = 4, .locked_vertices = std::move(locked),
                        .threads = 0},
                 &feasible);
}

}  // namespace meshlod::solid::detail
