#pragma once

#include <cmath>
#include <vector>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/indexed_mesh.hpp"

/// Face, edge and vertex normals as free functions.
///
///   face normal    n_f = normalize(Σ_i p_i × p_{i+1})            (Newell's method: exact for planar polygons,
///                                                                  the area vector for triangles)
///   vertex normal  n_v = normalize(Σ_{f ∋ v} w_f(v) n_f)          w = 1 (uniform), area of f, or the corner angle
///   edge normal    n_e = normalize(Σ_{f ∋ e} n_f)
///
/// Degenerate faces (zero area) get a zero normal and contribute nothing; a vertex or edge whose weighted sum
/// vanishes gets a zero normal. Triangle and polygon meshes (IndexedMesh::face_offsets) are both accepted.
namespace meshlod::geometry {

/// How the normals of the faces around a vertex are weighted into the vertex normal.
enum class NormalWeight {
  uniform,  ///< every incident face counts once (Gouraud)
  area,     ///< by face area: the normalized gradient of the area, good for smooth meshes
  angle,    ///< by the face's interior angle at the vertex (Thürmer–Wüthrich): independent of the tessellation
};

/// Unit normal of every face (Newell's method for polygons), counter-clockwise is front; zero for degenerate faces.
/// O(corners).
[[nodiscard]] std::vector<Vec3> face_normals(const IndexedMesh& mesh);

/// Area vector of every face: unit normal × area (Newell's method, ½ Σ p_i × p_{i+1}). O(corners).
[[nodiscard]] std::vector<Vec3> face_area_vectors(const IndexedMesh& mesh);

/// Unit normal of every vertex, the weighted average of its faces' normals. Vertices no face uses, and vertices whose
/// weighted sum vanishes, get a zero vector. Non-manifold vertices average all their faces. O(corners).
[[nodiscard]] std::vector<Vec3> vertex_normals(const IndexedMesh& mesh, NormalWeight weight = NormalWeight::angle);

/// Unit normal of every undirected edge of `topology` (indexed like Connectivity::edge()), the normalized sum of the
/// unit normals of its faces. Precondition: `topology` was built from `mesh`. O(F).
[[nodiscard]] std::vector<Vec3> edge_normals(const IndexedMesh& mesh, const Connectivity& topology);

/// Sets mesh.normals to vertex_normals(mesh, weight).
void compute_vertex_normals(IndexedMesh& mesh, NormalWeight weight = NormalWeight::angle);

/// Interior angle in radians, in [0, π], at `at` between the rays to `a` and `b`; 0 if either ray is degenerate.
/// Computed as atan2(|u × v|, u · v), accurate for angles near 0 and π.
[[nodiscard]] inline double corner_angle(const Vec3& at, const Vec3& a, const Vec3& b) {
  const Vec3 u = a - at, v = b - at;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

}  // namespace meshlod::geometry
