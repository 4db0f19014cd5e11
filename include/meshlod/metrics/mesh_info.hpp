#pragma once

#include <cstddef>
#include <optional>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Counts, topology and validity of a mesh: what `meshlod info` prints and what tests assert after every mutation.
struct MeshInfo {
  std::size_t vertices = 0;
  std::size_t faces = 0;        ///< faces as stored (polygons count once)
  std::size_t triangles = 0;    ///< faces after triangulation
  std::size_t polygons = 0;     ///< faces with more than three corners
  std::size_t unreferenced_vertices = 0;
  std::size_t edges = 0;
  std::size_t components = 0;   ///< connected through shared edges
  std::size_t boundary_edges = 0;
  std::size_t boundary_loops = 0;
  std::size_t nonmanifold_edges = 0;     ///< edges of three or more faces
  std::size_t nonmanifold_vertices = 0;  ///< several fans at a vertex on no non-manifold edge (MeshLab's count)
  std::size_t inconsistent_edges = 0;    ///< two faces that traverse their shared edge in the same direction
  std::size_t degenerate_faces = 0;      ///< a repeated vertex or zero area (≤ 1e-12 · diagonal²)
  std::size_t duplicate_faces = 0;       ///< same vertex set as an earlier face
  long long euler_characteristic = 0;    ///< V − E + F over referenced vertices, without faces that repeat a vertex
  std::optional<long long> genus;        ///< total genus; set only when closed, manifold and consistently oriented
  bool closed = false;                   ///< no boundary edge
  bool manifold = false;                 ///< no non-manifold edge or vertex
  bool oriented = false;                 ///< no inconsistent edge
  double area = 0;
  std::optional<double> volume;          ///< signed (negative: inside out); set only when closed, manifold and oriented
  BoundingBox bbox;
  /// Triangles whose normal points against the reference surface's at their closest point; set by mesh_info()
  /// only when a reference mesh is given.
  std::optional<std::size_t> flipped_faces;
};

/// Computes MeshInfo. `reference`, when given, also counts flipped faces: a triangle of `mesh` is flipped when
/// its normal has a negative dot product with the normal of the reference triangle closest to its centroid.
/// Polygon meshes are measured on a triangulated copy (faces and polygons count the stored faces).
/// Throws InvalidInput for an inconsistent mesh (check_consistent). O(V + F), plus O(F log F_ref) with a reference.
[[nodiscard]] MeshInfo mesh_info(const IndexedMesh& mesh, const IndexedMesh* reference = nullptr);

}  // namespace meshlod
