#pragma once
// Reconstruction of a feasible polyhedron P_k from the pruned octree O_k: a closed polyhedron whose boundary lies in
// the terminal grey cells of O_k, hence within 2^(m-k)·ε of the input (SolidOctree::error_bound).
//
//   signs  <- at every corner of the depth-k grid touched by a grey cell: the colour of an adjacent uniform leaf
//             (black inside, white outside; forced, which keeps the surface out of uniform cells), or, for a
//             corner touched only by grey cells, the side of the input surface it lies on (closest point and
//             angle-weighted pseudo-normal, Bærentzen–Aanæs 2005): free, so only the shape depends on it
//   refine <- a grey cell with one sign at all eight corners would lose the input inside it (a part thinner than
//             a cell): unless every crossing of one of its 26 neighbours lies within the cell diagonal of all the
//             input in it (the corners of the input clipped to the cell: marching cubes' patch in that neighbour
//             is then within the bound of it), it is split into eight whose new corners sample the input, except
//             those on the boundary of the refined cells, which keep their one sign (so the surface found inside
//             closes up on its own); down to three depths below k. It all stays inside grey cells of depth k.
//   loops  <- per grey cell (or refined cell), the boundary of its inside corners on its six faces: a face with
//             two diagonal inside corners joins them when the input connects them on the face (a grid of samples,
//             4-connected) and cuts each off otherwise; both cells of a face decide alike, so the loops close up
//             into a 2-manifold; loops chained through the cell's edges
//   marching_cubes: one vertex per sign-changing grid edge, at the interpolated crossing of the distance field
//             (kept 1% away from the grid corners), each loop a fan of triangles (a centroid star when no fan
//             corner avoids laying a triangle or a chord on a cell face)
//   planar:   the dual of those loops (the manifold dual contouring of Schaefer, Ju and Warren 2007 on the grid):
//             one vertex per loop at the minimiser of its crossings' quadric error (Ju et al. 2002), constrained
//             to its cell, which places it on the input's sharp edges and corners; one quad per crossing (an edge
//             that two segments of one cell face would both give is split at a segment's midpoint), lying in
//             the convex 2×2×1 block of the four grey cells around its edge; then coplanar triangles are merged
//             into planar polygons and vertices on a straight polygon edge between two polygons dropped, which
//             leaves the surface exactly where it was, so it stays feasible; before merging, quadric edge
//             collapses simplify curved parts, each accepted only if every new triangle stays in the grey cells
//             and every grey cell the surface met (touching counts) is still met (feasible_simplification.hpp);
//             a result that crosses itself is redone from a dual whose crossing vertices are moved into their
//             cells, with collapses that would make triangles cross refused
#include <cstdint>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/solid/solid_octree.hpp"

namespace meshlod::solid {

/// The reconstruction method.
enum class SolidMethod {
  marching_cubes,  ///< the baseline of the seed paper: triangles
  planar,          ///< dual contouring, then coplanar faces merged into planar polygons; sharp features kept
};

/// Options of reconstruct_solid().
struct ReconstructSettings {
  SolidMethod method = SolidMethod::marching_cubes;
  int threads = 0;  ///< worker threads, >= 0; 0 = all cores. The result does not depend on it.
  /// planar only: before merging, collapse edges while P_k stays feasible and keeps entering every grey cell it
  /// entered (far fewer faces on curved parts); false merges the dual's coplanar faces only.
  bool simplify = true;
};

/// P_k and what it was built from.
struct SolidLevel {
  IndexedMesh mesh;              ///< closed, consistently oriented outward; triangles (mc) or polygons (planar)
  int level = 0;                 ///< k
  std::size_t octree_nodes = 0;  ///< nodes of O_k
  std::size_t grey_cells = 0;    ///< terminal grey nodes of O_k
  double error_bound = 0;        ///< 2^(m-k)·ε, mesh units
  double seconds = 0;            ///< time of the reconstruction
};

/// Reconstructs P_k from O_k. Every vertex and face lies in the closed grey cells of depth `level`, so
/// dist(P_k -> P) <= error_bound always. The other direction holds where P_k crosses every grey cell; a grey cell
/// with one sign at its eight corners is refined unless a neighbour's crossings are within the bound of its input
/// (see above), but a part thinner than an eighth of a cell may still be lost there.
/// Throws InvalidInput when level is outside [1, octree.depth()] or threads < 0.
/// O(grey cells of depth k · log) time and memory, times up to 8³ sub-cells (and their field samples) for each grey
/// cell refined because its corners share one sign.
[[nodiscard]] SolidLevel reconstruct_solid(const SolidOctree& octree, int level, const ReconstructSettings& settings = {});

}  // namespace meshlod::solid
