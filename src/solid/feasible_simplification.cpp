#include "solid/detail/feasible_simplification.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "meshlod/metrics/self_intersections.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "solid/detail/triangle_box_overlap.hpp"

namespace meshlod::solid::detail {
namespace {

/// Half side of a cell shrunk by a margin above the rounding of the separating-axis test: a triangle touching a
/// uniform cell's face stays feasible, and one that only touches a grey cell's face does not count as entering it.
double shrunk_half(const LevelSurface& surface) { return 0.5 * surface.cell_side * (1 - 1e-7); }

/// Visits the cells of depth surface.level that the triangle (a, b, c) meets when each is taken as the box of half
/// side `half` around its centre: visit(cell coordinates, which may lie outside the root); stops when visit returns
/// false. Cells are scanned in columns along the axis w nearest the triangle's normal, each column only over the
/// range its plane crosses there (the whole bounding box for a degenerate triangle), so the work follows the
/// triangle's area rather than its box's volume.
template <class Visit>
bool for_each_cell_met(const LevelSurface& surface, const Vec3& a, const Vec3& b, const Vec3& c, double half,
                       Visit&& visit) {
  const double side = surface.cell_side;
  const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
  const Vec3 normal = (b - a).cross(c - a);
  int w = 2;
  normal.cwiseAbs().maxCoeff(&w);
  const int u = (w + 1) % 3, v = (w + 2) % 3;
  const bool flat = std::abs(normal[w]) > 1e-12 * (hi - lo).squaredNorm();
  const double margin = 1e-6 * side;
  const double inset = 0.5 * side - half;  // how far the visited box's faces lie inside the cell's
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
        if (!visit(cell)) return false;
      }
    }
  }
  return true;
}

/// Visits the cells of depth surface.level that the triangle (a, b, c) meets as boxes of half side `half` (by
/// default shrunk_half(): the cells it enters): visit(grey index, or kInvalidIndex for a uniform cell or one outside
/// the root; the cell's coordinates); stops when visit returns false.
template <class Visit>
bool for_each_entered_cell(const SolidOctree& octree, const LevelSurface& surface, const Vec3& a, const Vec3& b,
                           const Vec3& c, Visit&& visit, double half = 0) {
  const std::vector<std::uint64_t>& grey = octree.grey_cells(surface.level);
  const std::int64_t cells = std::int64_t{1} << surface.level;
  if (half == 0) half = shrunk_half(surface);
  return for_each_cell_met(surface, a, b, c, half, [&](const std::int64_t* cell) {
    Index index = kInvalidIndex;
    if (std::min({cell[0], cell[1], cell[2]}) >= 0 && std::max({cell[0], cell[1], cell[2]}) < cells) {
      const std::uint64_t key = SolidOctree::key(static_cast<std::uint64_t>(cell[0]), static_cast<std::uint64_t>(cell[1]),
                                                 static_cast<std::uint64_t>(cell[2]));
      const auto it = std::lower_bound(grey.begin(), grey.end(), key);
      if (it != grey.end() && *it == key) index = static_cast<Index>(it - grey.begin());
    }
    return visit(index, cell);
  });
}

/// The triangles meeting each cell of depth surface.level (its closed box widened by a rounding margin, so the
/// cells outside the root and uniform ones count too). Two triangles that meet share a point, which lies in some
/// closed cell, so both are listed in that cell: the candidates for a crossing are the triangles of the cells met.
class FacesByCell {
 public:
  explicit FacesByCell(const LevelSurface& surface) : surface_(surface) {}

  /// The keys of the cells triangle (a, b, c) meets, in `keys` (cleared first).
  void cells_met(const Vec3& a, const Vec3& b, const Vec3& c, std::vector<std::uint64_t>& keys) const {
    keys.clear();
    (void)for_each_cell_met(surface_, a, b, c, 0.5 * surface_.cell_side * (1 + 1e-7), [&](const std::int64_t* cell) {
      std::uint64_t key = 0;
      for (int axis = 0; axis < 3; ++axis) key = (key << 21) | static_cast<std::uint64_t>(cell[axis] + 2);
      keys.push_back(key);
      return true;
    });
  }
  void add(Index face, const std::vector<std::uint64_t>& keys) {
    for (const std::uint64_t key : keys) faces_[key].push_back(face);
  }
  void remove(Index face, const std::vector<std::uint64_t>& keys) {
    for (const std::uint64_t key : keys) std::erase(faces_[key], face);
  }
  /// Triangles listed in the cell `key`, or none.
  [[nodiscard]] const std::vector<Index>& in_cell(std::uint64_t key) const {
    const auto it = faces_.find(key);
    return it == faces_.end() ? none_ : it->second;
  }

 private:
  const LevelSurface& surface_;
  std::unordered_map<std::uint64_t, std::vector<Index>> faces_;
  std::vector<Index> none_;
};

/// The per-collapse test of simplify_feasibly() as a simplify() observer. It keeps its own copy of the triangles
/// (input indices are stable during simplify()) and, per grey cell, how many triangles enter it.
class FeasibleCollapses final : public SimplifyObserver {
 public:
  FeasibleCollapses(const SolidOctree& octree, const LevelSurface& surface, bool refuse_crossings)
      : octree_(octree), surface_(surface), refuse_crossings_(refuse_crossings) {}

  void on_start(const IndexedMesh& input) override {
    positions_ = input.positions;
    corners_ = input.indices;
    faces_of_.assign(positions_.size(), {});
    entering_.assign(octree_.grey_cells(surface_.level).size(), 0);
    cells_of_face_.assign(corners_.size() / 3, {});
    visited_.assign(corners_.size() / 3, 0);
    for (Index f = 0; 3 * f < corners_.size(); ++f) {
      for (int k = 0; k < 3; ++k) faces_of_[corners_[3 * f + k]].push_back(f);
      const Vec3 &a = positions_[corners_[3 * f]], &b = positions_[corners_[3 * f + 1]],
                 &c = positions_[corners_[3 * f + 2]];
      (void)count(a, b, c, 1);
      for (const auto& entry : delta_) ++entering_[entry.first];
      delta_.clear();
      if (!refuse_crossings_) continue;
      by_cell_.cells_met(a, b, c, cells_of_face_[f]);
      by_cell_.add(f, cells_of_face_[f]);
    }
  }

  bool allow_collapse(Index kept, Index removed, const Vec3& new_position) override {
    pending_ = {kept, removed};
    delta_.clear();
    changed_.clear();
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
          Changed& changed = changed_.emplace_back();
          changed.face = f;
          for (int k = 0; k < 3; ++k) {
            changed.corners[k] = t[k] == removed ? kept : t[k];
            changed.points[k] = changed.corners[k] == kept ? new_position : positions_[t[k]];
          }
          const auto& p = changed.points;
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
    return !refuse_crossings_ || !crosses_others(kept, removed);
  }

  void on_collapse(const CollapseRecord& record) override {
    if (record.kept != pending_[0] || record.removed != pending_[1]) {
      throw std::logic_error("solid: a collapse was applied without being allowed");
    }
    for (const auto& [cell, change] : delta_) {
      entering_[cell] = static_cast<Index>(static_cast<long long>(entering_[cell]) + change);
    }
    for (const Index f : record.removed_faces) {
      std::fill_n(&corners_[3 * f], 3, kInvalidIndex);
      by_cell_.remove(f, cells_of_face_[f]);
      cells_of_face_[f] = {};
    }
    for (Changed& changed : changed_) {
      by_cell_.remove(changed.face, cells_of_face_[changed.face]);
      cells_of_face_[changed.face] = std::move(changed.cells);
      by_cell_.add(changed.face, cells_of_face_[changed.face]);
    }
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
  /// A triangle as the pending collapse leaves it.
  struct Changed {
    Index face = kInvalidIndex;
    std::array<Index, 3> corners{};
    std::array<Vec3, 3> points;
    std::vector<std::uint64_t> cells;  ///< keys of the cells it meets
  };

  /// Whether a triangle of the pending collapse meets one that shares no vertex with it (the collapse would make
  /// the surface pass through itself). The triangles around `kept` and `removed` are those being replaced.
  bool crosses_others(Index kept, Index removed) {
    for (Changed& changed : changed_) {
      const auto& p = changed.points;
      const Vec3 lo = p[0].cwiseMin(p[1]).cwiseMin(p[2]), hi = p[0].cwiseMax(p[1]).cwiseMax(p[2]);
      by_cell_.cells_met(p[0], p[1], p[2], changed.cells);
      ++stamp_;
      for (const std::uint64_t key : changed.cells) {
        for (const Index g : by_cell_.in_cell(key)) {
          if (visited_[g] == stamp_) continue;
          visited_[g] = stamp_;
          const Index* t = &corners_[3 * g];
          if (std::any_of(t, t + 3, [&](Index v) {
                return v == kept || v == removed || std::find(changed.corners.begin(), changed.corners.end(), v) !=
                                                        changed.corners.end();
              })) {
            continue;
          }
          const std::array<Vec3, 3> q{positions_[t[0]], positions_[t[1]], positions_[t[2]]};
          const Vec3 q_lo = q[0].cwiseMin(q[1]).cwiseMin(q[2]), q_hi = q[0].cwiseMax(q[1]).cwiseMax(q[2]);
          if ((q_lo.array() > hi.array()).any() || (lo.array() > q_hi.array()).any()) continue;
          if (triangles_meet(p, q)) return true;
        }
      }
    }
    return false;
  }

  /// Adds `change` to every grey cell the triangle meets (its closed box: a surface touching a cell is within the
  /// cell diagonal of all the input in it); false (and stops) when it enters a uniform cell.
  bool count(const Vec3& a, const Vec3& b, const Vec3& c, int change) {
    const double side = surface_.cell_side;
    return for_each_entered_cell(
        octree_, surface_, a, b, c,
        [&](Index cell, const std::int64_t* at) {
          if (cell != kInvalidIndex) {
            delta_.emplace_back(cell, change);
            return true;
          }
          const Vec3 centre = (Vec3(static_cast<double>(at[0]), static_cast<double>(at[1]), static_cast<double>(at[2])) +
                               Vec3::Constant(0.5)) * side;
          return !triangle_overlaps_box(centre, shrunk_half(surface_), a, b, c);  // touching a uniform cell is allowed
        },
        0.5 * side);
  }

  const SolidOctree& octree_;
  const LevelSurface& surface_;
  bool refuse_crossings_;
  std::vector<Vec3> positions_;
  std::vector<Index> corners_;                 ///< 3 per face; kInvalidIndex once deleted
  std::vector<std::vector<Index>> faces_of_;   ///< faces around each vertex (may list deleted ones)
  std::vector<Index> entering_;                ///< per grey cell of the level: triangles entering it
  std::vector<std::pair<Index, int>> delta_;   ///< the allowed collapse's changes to entering_
  std::vector<Changed> changed_;               ///< the allowed collapse's new triangles
  FacesByCell by_cell_{surface_};
  std::vector<std::vector<std::uint64_t>> cells_of_face_;  ///< per face: the cells it is listed in
  std::vector<Index> visited_;                 ///< per face: the stamp of the last crossing query that met it
  Index stamp_ = 0;
  std::array<Index, 2> pending_{kInvalidIndex, kInvalidIndex};
};

}  // namespace

bool in_grey_cells(const SolidOctree& octree, const LevelSurface& surface, const Vec3& a, const Vec3& b,
                   const Vec3& c) {
  return for_each_entered_cell(octree, surface, a, b, c, [](Index cell, const std::int64_t*) { return cell != kInvalidIndex; });
}

void simplify_feasibly(const SolidOctree& octree, const LevelSurface& surface, std::vector<bool> locked,
                       bool refuse_crossings, IndexedMesh& mesh) {
  FeasibleCollapses feasible(octree, surface, refuse_crossings);
  (void)simplify(mesh, {.method = SimplifyMethod::qem, .target_faces = 4, .locked_vertices = std::move(locked),
                        .threads = 0},
                 &feasible);
}

}  // namespace meshlod::solid::detail
