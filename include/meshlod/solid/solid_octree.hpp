#pragma once
// The maximal-division classical octree (MDCO) of a closed polyhedron and its pruning family O_1 .. O_m
// (the seed paper on octree approximation of polyhedral solids).
//
//   root <- the solid's bounding box, made a cube and padded by 1/64 of its side on every side
//   visit(node, triangles touching node):                       // depth first: memory O(depth · T)
//     if depth == m: node is a terminal grey node
//     else for each child: keep the triangles whose closed box it overlaps (exact separating-axis test on a
//          box widened by a rounding margin, so a face touching a cell face counts as touching it)
//          child with triangles: grey, visit it; without: a uniform leaf (black or white)
//   uniform leaves joined into regions through shared faces (union-find); a region touching the root's boundary is
//   white, any other is classified once by its winding number at the centre of one of its cells (the centre is at
//   least half a cell from the surface, so the sum of solid angles is far from ±1/2 and rounds exactly)
//
// A node of depth d is grey iff its closed box touches the surface, so the grey nodes of depth k < m are exactly
// the parents of the grey nodes of depth k + 1, and pruning the deepest level of O_(k+1) gives O_k: every level
// is stored once. Any point of a grey cell of depth k lies within its diagonal 2^(m-k)·ε of the surface (ε: the
// diagonal of the finest cells), which is the error bound of every feasible reconstruction.
//
// Cells are addressed by integer coordinates (i, j, l) in [0, 2^d) at depth d; "grid units" measure lengths in
// finest cells, so the root is [0, 2^m]³ in grid units.
#include <array>
#include <cstdint>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod::solid {

/// Colour of an octree leaf.
enum class NodeColor : std::uint8_t {
  white,  ///< outside the solid
  black,  ///< inside the solid
  grey,   ///< touches the boundary
};

/// Build options of SolidOctree.
struct SolidOctreeSettings {
  int depth = 6;  ///< m, the depth of the terminal grey nodes, in [1, 16]
  /// Upper bound on the cells the octree may hold (grey nodes plus uniform leaves over all depths); a deeper
  /// octree throws InvalidInput instead of exhausting memory. About 40 bytes per cell.
  std::size_t max_cells = 60'000'000;
};

/// Cell counts of one pruned octree O_k.
struct OctreeLevelCounts {
  std::size_t nodes = 0;        ///< all nodes of O_k, inner nodes included
  std::size_t grey_leaves = 0;  ///< terminal grey nodes (depth k)
  std::size_t black_leaves = 0;
  std::size_t white_leaves = 0;
};

/// The MDCO of a closed polyhedron with every level of its pruning family. Immutable once built.
class SolidOctree {
 public:
  /// Builds the octree of depth settings.depth over `mesh` (triangles or polygons; polygons are triangulated).
  /// Faces whose windings disagree are oriented first (see reoriented_faces()). Throws InvalidInput when the mesh
  /// has no face, fails check_consistent(), is not closed under any orientation (an edge not used equally often in
  /// both directions: a boundary, or a non-orientable part), when depth is outside [1, 16], or when the octree
  /// would exceed settings.max_cells.
  /// O(Σ_grey-nodes triangles touching them) time; O(cells + depth · T) memory.
  explicit SolidOctree(const IndexedMesh& mesh, const SolidOctreeSettings& settings = {});

  /// m, the depth of the terminal grey nodes.
  [[nodiscard]] int depth() const { return depth_; }
  /// The root cube, in mesh units.
  [[nodiscard]] const BoundingBox& root_box() const { return root_; }
  /// Side of a finest cell, in mesh units.
  [[nodiscard]] double cell_size() const { return cell_size_; }
  /// ε: the main diagonal of a finest cell, in mesh units.
  [[nodiscard]] double finest_diagonal() const { return cell_size_ * 1.7320508075688772; }
  /// The error bound of a feasible reconstruction of O_k: 2^(m-k)·ε, in mesh units. Precondition: 1 ≤ k ≤ m.
  [[nodiscard]] double error_bound(int level) const;

  /// Grey cells of depth d in [0, m], as packed keys (see key()), sorted ascending.
  [[nodiscard]] const std::vector<std::uint64_t>& grey_cells(int d) const { return grey_[d]; }
  /// Whether the cell of depth d at (i, j, l) is grey. Coordinates outside [0, 2^d) are outside the root: false.
  [[nodiscard]] bool is_grey(int d, std::int64_t i, std::int64_t j, std::int64_t l) const;
  /// Colour of the region holding the cell of depth d at (i, j, l) in O_d: grey for a grey cell, else the colour
  /// of the uniform leaf that contains it; white outside the root.
  [[nodiscard]] NodeColor color(int d, std::int64_t i, std::int64_t j, std::int64_t l) const;
  /// Node counts of O_k, for 1 ≤ k ≤ m.
  [[nodiscard]] OctreeLevelCounts counts(int level) const;
  /// Uniform regions found, and winding-number evaluations made (one per region not touching the root boundary).
  [[nodiscard]] std::size_t uniform_regions() const { return regions_; }

  /// The triangulated input, in mesh units (re-oriented if its faces' windings disagreed).
  [[nodiscard]] const IndexedMesh& surface() const { return surface_; }
  /// Faces whose winding was changed because the input's windings disagreed (shells made outward, cavities
  /// inward); 0 for a consistently oriented input.
  [[nodiscard]] std::size_t reoriented_faces() const { return reoriented_faces_; }
  /// A position in grid units (finest cells, root at the origin) to mesh units.
  [[nodiscard]] Vec3 to_mesh_units(const Vec3& grid_point) const { return root_.min + grid_point * cell_size_; }
  /// A position in mesh units to grid units.
  [[nodiscard]] Vec3 to_grid_units(const Vec3& point) const { return (point - root_.min) / cell_size_; }

  /// Packs cell coordinates (each in [0, 2^16]) into a key; keys of one depth sort by (l, j, i).
  [[nodiscard]] static std::uint64_t key(std::uint64_t i, std::uint64_t j, std::uint64_t l) {
    return i | (j << 20) | (l << 40);
  }
  /// Unpacks a key into (i, j, l).
  [[nodiscard]] static std::array<std::int64_t, 3> coords(std::uint64_t key) {
    constexpr std::uint64_t kMask = (std::uint64_t{1} << 20) - 1;
    return {static_cast<std::int64_t>(key & kMask), static_cast<std::int64_t>((key >> 20) & kMask),
            static_cast<std::int64_t>(key >> 40)};
  }

 private:
  void subdivide(const IndexedMesh& grid_mesh, std::size_t max_cells);
  void classify_uniform_leaves(const IndexedMesh& grid_mesh);

  int depth_ = 0;
  BoundingBox root_;
  double cell_size_ = 0;
  IndexedMesh surface_;
  std::size_t reoriented_faces_ = 0;
  std::vector<std::vector<std::uint64_t>> grey_;     ///< per depth, sorted
  std::vector<std::vector<std::uint64_t>> uniform_;  ///< uniform leaves per depth, sorted
  std::vector<std::vector<NodeColor>> uniform_color_;  ///< colour of uniform_[d][n]
  std::size_t regions_ = 0;
};

}  // namespace meshlod::solid
