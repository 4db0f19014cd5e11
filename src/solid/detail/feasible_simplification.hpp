#pragma once
// Face-minimising simplification of a feasible polyhedron that keeps it feasible (see reconstruct_solid.hpp).
//
//   quadric edge collapses (simplify(), method qem: manifoldness and genus kept, flips refused), each accepted only if
//     every new triangle overlaps no uniform cell of depth k (exact separating-axis test against the cell shrunk by
//     a rounding margin): P_k stays in the union of the closed grey cells, dist(P_k -> P) <= the cell diagonal
//     every grey cell the surface met before (its closed box: touching it counts) is still met by a triangle after:
//     dist(P -> P_k) stays within the diagonal for the input points in those cells (the cells of features the grid
//     cannot represent stay lost); counting only cells entered beyond their faces let the surface slide off a cell
//     whose dual vertex sat on its face (cheese's P_5 at 1.45x, then 1.63x the bound)
#include "meshlod/core/indexed_mesh.hpp"
#include "solid/detail/level_surface.hpp"

namespace meshlod::solid::detail {

/// Whether triangle (a, b, c) (grid units) meets no uniform cell of depth surface.level beyond its boundary, i.e.
/// lies in the union of the closed grey cells.
[[nodiscard]] bool in_grey_cells(const SolidOctree& octree, const LevelSurface& surface, const Vec3& a, const Vec3& b,
                                 const Vec3& c);

/// Collapses edges of the closed triangle mesh `mesh` (grid units, every triangle in the grey cells of depth
/// surface.level) while both conditions above hold, until no collapse is accepted; `locked` vertices (one entry per
/// vertex) keep their place. With `refuse_crossings`, a collapse is also refused when one of its new triangles
/// meets a triangle that shares no vertex with it (exact test; candidates from the cells each triangle meets), so
/// a mesh that crossed nothing still crosses nothing. Positions stay in grid units.
void simplify_feasibly(const SolidOctree& octree, const LevelSurface& surface, std::vector<bool> locked,
                       bool refuse_crossings, IndexedMesh& mesh);

}  // namespace meshlod::solid::detail
