#include "solid/detail/feasible_simplification.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "meshlod/simplify/simplify.hpp"
#include "solid/detail/triangle_box_overlap.hpp"

namespace meshlod::solid::detail {
namespace {

/// Half side of a cell shrunk by a margin above the rounding of the separating-axis test: a triangle touching a
/// uniform cell's face stays feasible, and one that only touches a grey cell's face does not count as entering it.
double shrunk_half(const LevelSurface& surface) { return 0.5 * surface.cell_side * (1 - 1e-7); }

/// Visits the cells of depth surface.level in the bounding box of (a, b, c) that the triangle enters:
/// visit(grey index or kInvalidIndex for a uniform cell or one outside the root); stops when visit returns false.
template <class Visit>
bool for_each_entered_cell(const SolidOctree& octree, const LevelSurface& surface, const Vec3& a, const Vec3& b,
                           const Vec3& c, Visit&& visit) {
  const Vec3 lo = a.cwiseMin(b).cwiseMin(c) / surface.cell_side, hi = a.cwiseMax(b).cwiseMax(c) / surface.cell_side;
  const std::vector<std::uint64_t>& grey = octree.grey_cells(surface.level);
  const std::int64_t cells = std::int64_t{1} << surface.level;
  const double half = shrunk_half(surface);
  for (auto l = static_cast<std::int64_t>(std::floor(lo[2])); l <= static_cast<std::int64_t>(std::floor(hi[2])); ++l) {
    for (auto j = static_cast<std::int64_t>(std::floor(lo[1])); j <= static_cast<std::int64_t>(std::floor(hi[1])); ++j) {
      for (auto i = static_cast<std::int64_t>(std::floor(lo[0])); i <= static_cast<std::int64_t>(std::floor(hi[0]));
           ++i) {
        const Vec3 centre = (Vec3(static_cast<double>(i), static_cast<double>(j), static_cast<double>(l)) +
                             Vec3::Constant(0.5)) * surface.cell_side;
        if (!triangle_overlaps_box(centre, half, a, b, c)) continue;
        Index index = kInvalidIndex;
        if (i >= 0 && j >= 0 && l >= 0 && i < cells && j < cells && l < cells) {
          const std::uint64_t key = SolidOctree::key(static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j),
                                                     static_cast<std::uint64_t>(l));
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
    for (const Index v : {kept, removed}) {
      for (const Index f : faces_of_[v]) {
        const Index* t = &corners_[3 * f];
        if (t[0] == kInvalidIndex || (v == removed && (t[0] == kept || t[1] == kept || t[2] == kept))) continue;
        count(positions_[t[0]], positions_[t[1]], positions_[t[2]], -1);
        if (v == kept && (t[0] == removed || t[1] == removed || t[2] == removed)) continue;  // deleted face
        Vec3 p[3];
        for (int k = 0; k < 3; ++k) p[k] = t[k] == kept || t[k] == removed ? new_position : positions_[t[k]];
        if (!count(p[0], p[1], p[2], +1)) return false;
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
