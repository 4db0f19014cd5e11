#pragma once
// Distance to the input surface and the side a point lies on, for the corners the octree leaves free.
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"

namespace meshlod::solid::detail {

/// Closest point of the surface to a query point, with the side the point lies on.
struct FieldSample {
  double distance = 0;  ///< mesh units
  bool inside = false;  ///< on the surface counts as inside (the solid is closed)
  Vec3 point;           ///< closest surface point, mesh units
  Vec3 normal;          ///< unit normal of the face holding `point`
};

/// Unsigned distance plus the sign of the angle-weighted pseudo-normal of the closest feature (Bærentzen and
/// Aanæs, "Signed distance computation using the angle weighted pseudonormal", 2005): exact for a closed oriented
/// 2-manifold, and only used where any answer keeps the reconstruction feasible.
class SurfaceField {
 public:
  /// `mesh`: a closed triangle mesh (SolidOctree::surface()); it must outlive the field.
  explicit SurfaceField(const IndexedMesh& mesh);
  /// Thread-safe.
  [[nodiscard]] FieldSample sample(const Vec3& point) const;

 private:
  const IndexedMesh& mesh_;
  TriangleBvh bvh_;
  std::vector<Vec3> face_normals_;    ///< unit
  std::vector<Vec3> vertex_normals_;  ///< angle-weighted sums of unit face normals
  std::vector<Vec3> edge_normals_;    ///< per corner k of face f: the sum over the faces of edge (k, k+1)
};

}  // namespace meshlod::solid::detail
