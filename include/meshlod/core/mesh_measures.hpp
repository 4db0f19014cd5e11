#pragma once

#include "meshlod/core/indexed_mesh.hpp"

/// Elementary measures of triangles and meshes, as free functions.
namespace meshlod {

/// Area-weighted normal of triangle (a, b, c): (b−a)×(c−a), length twice the area, counter-clockwise is front.
[[nodiscard]] inline Vec3 triangle_area_vector(const Vec3& a, const Vec3& b, const Vec3& c) {
  return (b - a).cross(c - a);
}

[[nodiscard]] inline double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * triangle_area_vector(a, b, c).norm();
}

/// Signed volume of the tetrahedron (origin, a, b, c); summed over a closed, outward mesh it gives its volume.
[[nodiscard]] inline double signed_tetrahedron_volume(const Vec3& a, const Vec3& b, const Vec3& c) {
  return a.dot(b.cross(c)) / 6.0;
}

/// Sum of the triangle areas. Precondition: a triangle mesh.
[[nodiscard]] double surface_area(const IndexedMesh& mesh);

/// Enclosed volume by the divergence theorem, positive for outward orientation; meaningful only for a closed mesh.
/// Precondition: a triangle mesh.
[[nodiscard]] double signed_volume(const IndexedMesh& mesh);

}  // namespace meshlod
