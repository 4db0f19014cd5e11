#pragma once
// Closed solids for the solid module's tests: convex ones with an exact inside test, and boxes placed so that faces
// lie exactly on octree cell faces.
#include <cmath>

#include "meshlod/core/generators.hpp"

namespace meshlod::solid::test {

/// The axis-aligned box [lo, hi] as 12 triangles, outward.
inline IndexedMesh box(const Vec3& lo, const Vec3& hi) {
  IndexedMesh mesh = generate::cube(1);
  for (Vec3& p : mesh.positions) p = lo + p.cwiseProduct(hi - lo);
  return mesh;
}

/// `mesh` rotated by `radians` about the axis (1, 2, 3).
inline IndexedMesh rotated(IndexedMesh mesh, double radians) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(radians, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (Vec3& p : mesh.positions) p = r * p;
  return mesh;
}

/// Appends `b`'s vertices and faces to `a` (two disjoint shells make one solid).
inline IndexedMesh combined(IndexedMesh a, const IndexedMesh& b) {
  const auto offset = static_cast<Index>(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (Index v : b.indices) a.indices.push_back(v + offset);
  return a;
}

/// Inside test for a convex closed outward mesh: on the inner side of every face plane.
inline bool inside_convex(const IndexedMesh& mesh, const Vec3& p) {
  for (std::size_t t = 0; t < mesh.face_count(); ++t) {
    const auto [a, b, c] = mesh.triangle(t);
    const Vec3 n = (mesh.positions[b] - mesh.positions[a]).cross(mesh.positions[c] - mesh.positions[a]);
    if (n.dot(p - mesh.positions[a]) > 0) return false;
  }
  return true;
}

}  // namespace meshlod::solid::test
