#include "solid/detail/surface_field.hpp"

#include <algorithm>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/geometry/normals.hpp"

namespace meshlod::solid::detail {

SurfaceField::SurfaceField(const IndexedMesh& mesh) : mesh_(mesh), bvh_(mesh) {
  const std::size_t faces = mesh.face_count();
  face_normals_.resize(faces);
  vertex_normals_.assign(mesh.vertex_count(), Vec3::Zero());
  for (std::size_t f = 0; f < faces; ++f) {
    const auto corners = mesh.triangle(f);
    const Vec3& a = mesh.positions[corners[0]];
    const Vec3 n = (mesh.positions[corners[1]] - a).cross(mesh.positions[corners[2]] - a);
    const double length = n.norm();
    face_normals_[f] = length > 0 ? Vec3(n / length) : Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = mesh.positions[corners[k]];
      const double angle = geometry::corner_angle(p, mesh.positions[corners[(k + 1) % 3]],
                                                  mesh.positions[corners[(k + 2) % 3]]);
      vertex_normals_[corners[k]] += angle * face_normals_[f];
    }
  }
  const Connectivity connectivity(mesh);
  edge_normals_.assign(3 * faces, Vec3::Zero());
  for (Index h = 0; h < 3 * faces; ++h) {
    for (Index other : connectivity.edge_halfedges(connectivity.edge(h))) {
      edge_normals_[h] += face_normals_[Connectivity::face(other)];
    }
  }
}

FieldSample SurfaceField::sample(const Vec3& point) const {
  const ClosestPoint closest = bvh_.closest_point(point);
  FieldSample s;
  s.distance = closest.distance;
  s.point = closest.point;
  s.normal = face_normals_[closest.face];
  if (!(closest.distance > 0)) {
    s.inside = true;
    return s;
  }
  // The closest feature: a corner whose weight is ~1 (vertex), one weight ~0 (the edge opposite it), or the face.
  constexpr double kFeatureTolerance = 1e-9;
  const Vec3& w = closest.barycentric;
  const int zeros = (w[0] < kFeatureTolerance) + (w[1] < kFeatureTolerance) + (w[2] < kFeatureTolerance);
  const auto corners = mesh_.triangle(closest.face);
  Vec3 pseudo_normal = s.normal;
  if (zeros >= 2) {
    int k = 0;
    w.maxCoeff(&k);
    pseudo_normal = vertex_normals_[corners[k]];
  } else if (zeros == 1) {
    int k = 0;
    w.minCoeff(&k);
    pseudo_normal = edge_normals_[3 * closest.face + (k + 1) % 3];
  }
  s.inside = (point - closest.point).dot(pseudo_normal) < 0;
  return s;
}

}  // namespace meshlod::solid::detail
