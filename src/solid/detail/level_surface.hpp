#pragma once
// The corner signs and cell loops of one octree level, shared by both reconstructions (see reconstruct_solid.hpp).
#include <cstdint>
#include <vector>

#include "meshlod/solid/solid_octree.hpp"
#include "solid/detail/cell_coverage.hpp"

namespace meshlod::solid::detail {

/// Marching cubes' vertices are the crossings kept this far (a fraction of the edge) from the grid corners, so no
/// triangle degenerates.
constexpr double kCrossingCornerGap = 0.01;

/// Sign-changing grid edges and the loops of the grey cells of one depth. Lengths in grid units.
struct LevelSurface {
  int level = 0;
  double cell_side = 0;  ///< side of a depth-k cell, grid units
  /// Sign-changing edges, sorted: key(lower corner, on the grid of the finest refinement) · 4 + axis.
  std::vector<std::uint64_t> crossing_edges;
  std::vector<Vec3> crossings;        ///< where the interpolated distance field vanishes on each edge
  std::vector<Vec3> surface_points;   ///< closest input point to each crossing (planar method only)
  std::vector<Vec3> surface_normals;  ///< unit normal of the input face there (planar method only)
  std::vector<double> edge_sides;      ///< length of each crossing's edge: cell_side, or less in a refined cell
  /// Loop l: crossings loop_vertices[loop_offsets[l] .. loop_offsets[l+1]), oriented with the outside on the
  /// left of the cell seen from outside the loop's cell; loop_cube_edges gives each one's edge in the cell
  /// (axis·4 + the two other coordinate bits), loop_cell_lo and loop_cell_side the cell's lowest corner and side:
  /// a cell of depth k, or a smaller one inside a grey cell that a coarse grid would lose (see build_level_surface).
  std::vector<Index> loop_vertices;
  std::vector<std::uint8_t> loop_cube_edges;
  std::vector<Index> loop_offsets{0};
  std::vector<Vec3> loop_cell_lo;
  std::vector<double> loop_cell_side;
  /// Per grey cell of depth k: the corners of the input clipped to it (cell_coverage.hpp).
  CellCoverage coverage;

  [[nodiscard]] std::size_t loop_count() const { return loop_offsets.size() - 1; }
};

/// Corner signs, crossings and loops of depth `level`; Hermite data too when `with_hermite_data`.
[[nodiscard]] LevelSurface build_level_surface(const SolidOctree& octree, int level, bool with_hermite_data);

/// The two faces of a cell (axis·2 + side) that contain cube edge `edge` (axis·4 + bit of axis+1 + 2·bit of axis+2).
[[nodiscard]] inline std::array<int, 2> faces_of_cube_edge(int edge) {
  const int axis = edge / 4, u = (axis + 1) % 3, v = (axis + 2) % 3;
  return {u * 2 + (edge & 1), v * 2 + ((edge >> 1) & 1)};
}

}  // namespace meshlod::solid::detail
