#pragma once

#include <cstddef>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Merges vertices closer than `tolerance` (absolute units; 0 merges only identical positions). Each vertex joins
/// the lowest-index vertex within the tolerance that is itself kept, so the result does not depend on chaining
/// order beyond that rule. Corners are re-pointed; per-vertex attributes of the kept vertex win; corner attributes
/// (seams) are untouched. Returns the number of vertices removed. Expected O(V) with a hash grid.
std::size_t weld_vertices(IndexedMesh& mesh, double tolerance);

/// Removes faces that use a vertex twice, and, when area_epsilon > 0, triangles of area at most area_epsilon.
/// Returns the number removed. Precondition for the area test: a triangle mesh.
std::size_t remove_degenerate_faces(IndexedMesh& mesh, double area_epsilon = 0.0);

/// Removes every face whose vertex set equals an earlier face's (either orientation). Returns the number removed.
std::size_t remove_duplicate_faces(IndexedMesh& mesh);

/// Flips faces so that every regular edge is traversed in opposite directions by its two faces, component by
/// component (breadth-first from each component's first face); then flips each closed component whose signed
/// volume is negative, so normals point outward. Faces of a non-orientable component keep the orientation the
/// traversal reached. Returns the number of faces flipped. Precondition: a triangle mesh.
std::size_t orient_consistently(IndexedMesh& mesh);

/// Duplicates vertices so that the mesh becomes a manifold: each extra fan at a non-manifold vertex gets its own
/// copy, which also separates the faces of non-manifold edges. Returns the number of vertices added.
/// Precondition: a triangle mesh.
std::size_t split_nonmanifold(IndexedMesh& mesh);

/// What repair() should do; every step is on by default except welding with a tolerance.
struct RepairSettings {
  double weld_tolerance = 0.0;     ///< absolute; < 0 disables welding
  bool remove_degenerate = true;
  bool remove_duplicates = true;
  bool remove_unreferenced = true;
  bool orient = true;
  bool make_manifold = false;      ///< split non-manifold vertices and edges
};

/// What repair() changed.
struct RepairReport {
  std::size_t welded_vertices = 0;
  std::size_t degenerate_faces = 0;
  std::size_t duplicate_faces = 0;
  std::size_t unreferenced_vertices = 0;
  std::size_t flipped_faces = 0;
  std::size_t split_vertices = 0;
};

/// Runs the steps in the order weld, degenerate, duplicates, manifold split, orient, unreferenced. Polygons are
/// triangulated first. Throws InvalidInput for an inconsistent mesh (see check_consistent).
RepairReport repair(IndexedMesh& mesh, const RepairSettings& settings = {});

}  // namespace meshlod
