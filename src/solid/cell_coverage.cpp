#include "solid/detail/cell_coverage.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace meshlod::solid::detail {
namespace {

/// A convex polygon clipped by the planes of a box: at most 3 + 6 corners.
struct Polygon {
  std::array<Vec3, 9> corners;
  int size = 0;
};

/// Keeps the part of `in` on the side x[axis] >= bound (keep_above) or <= bound.
Polygon clip(const Polygon& in, int axis, double bound, bool keep_above) {
  Polygon out;
  const auto inside = [&](const Vec3& p) { return keep_above ? p[axis] >= bound : p[axis] <= bound; };
  for (int i = 0; i < in.size; ++i) {
    const Vec3& p = in.corners[i];
    const Vec3& q = in.corners[(i + 1) % in.size];
    if (inside(p)) out.corners[out.size++] = p;
    if (inside(p) != inside(q)) {
      const double t = (bound - p[axis]) / (q[axis] - p[axis]);
      Vec3 x = p + t * (q - p);
      x[axis] = bound;
      out.corners[out.size++] = x;
    }
  }
  return out;
}

}  // namespace

CellCoverage cell_coverage(const SolidOctree& octree, int level) {
  const std::vector<std::uint64_t>& grey = octree.grey_cells(level);
  const double side = std::ldexp(1.0, octree.depth() - level);  // grid units per cell of the level
  const IndexedMesh& surface = octree.surface();
  const auto index_of = [&](std::int64_t i, std::int64_t j, std::int64_t l) -> std::ptrdiff_t {
    if (std::min({i, j, l}) < 0) return -1;
    const std::uint64_t key = SolidOctree::key(static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j),
                                               static_cast<std::uint64_t>(l));
    const auto it = std::lower_bound(grey.begin(), grey.end(), key);
    return it != grey.end() && *it == key ? it - grey.begin() : -1;
  };
  std::vector<std::pair<Index, Vec3>> corners;  // (grey cell, corner of a clipped piece)
  for (std::size_t f = 0; f < surface.face_count(); ++f) {
    Polygon triangle;
    for (Index v : surface.triangle(f)) {
      triangle.corners[triangle.size++] = octree.to_grid_units(surface.positions[v]) / side;
    }
    Vec3 lo = triangle.corners[0], hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(triangle.corners[k]);
      hi = hi.cwiseMax(triangle.corners[k]);
    }
    // The lowest and highest cell whose closed extent holds x.
    const auto first = [](double x) { return static_cast<std::int64_t>(std::ceil(x)) - 1; };
    const auto last = [](double x) { return static_cast<std::int64_t>(std::floor(x)); };
    for (std::int64_t l = first(lo[2]); l <= last(hi[2]); ++l) {
      for (std::int64_t j = first(lo[1]); j <= last(hi[1]); ++j) {
        for (std::int64_t i = first(lo[0]); i <= last(hi[0]); ++i) {
          const std::ptrdiff_t cell = index_of(i, j, l);
          if (cell < 0) continue;
          Polygon part = triangle;
          const std::int64_t at[3] = {i, j, l};
          for (int axis = 0; axis < 3 && part.size > 0; ++axis) {
            part = clip(part, axis, static_cast<double>(at[axis]), true);
            part = clip(part, axis, static_cast<double>(at[axis] + 1), false);
          }
          for (int k = 0; k < part.size; ++k) corners.emplace_back(static_cast<Index>(cell), part.corners[k]);
        }
      }
    }
  }
  std::stable_sort(corners.begin(), corners.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  CellCoverage coverage;
  coverage.input_offsets.assign(grey.size() + 1, 0);
  coverage.input_corners.reserve(corners.size());
  for (const auto& [cell, corner] : corners) {
    ++coverage.input_offsets[cell + 1];
    coverage.input_corners.push_back(corner);
  }
  for (std::size_t c = 0; c < grey.size(); ++c) coverage.input_offsets[c + 1] += coverage.input_offsets[c];
  return coverage;
}

}  // namespace meshlod::solid::detail
