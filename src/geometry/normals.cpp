#include "meshlod/geometry/normals.hpp"

#include "meshlod/core/error.hpp"

namespace meshlod::geometry {
namespace {

Vec3 newell_area_vector(const IndexedMesh& mesh, std::size_t f) {
  const auto corners = mesh.face(f);
  if (corners.size() == 3) {
    const Vec3& a = mesh.positions[corners[0]];
    return 0.5 * (mesh.positions[corners[1]] - a).cross(mesh.positions[corners[2]] - a);
  }
  // Relative to the first corner so that large coordinates do not cancel digits.
  const Vec3& origin = mesh.positions[corners[0]];
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
    sum += (mesh.positions[corners[i]] - origin).cross(mesh.positions[corners[i + 1]] - origin);
  }
  return 0.5 * sum;
}

Vec3 normalized_or_zero(const Vec3& v) {
  const double length = v.norm();
  return length > 0 ? Vec3(v / length) : Vec3::Zero();
}

}  // namespace

std::vector<Vec3> face_area_vectors(const IndexedMesh& mesh) {
  std::vector<Vec3> result(mesh.face_count());
  for (std::size_t f = 0; f < result.size(); ++f) result[f] = newell_area_vector(mesh, f);
  return result;
}

std::vector<Vec3> face_normals(const IndexedMesh& mesh) {
  std::vector<Vec3> result = face_area_vectors(mesh);
  for (Vec3& n : result) n = normalized_or_zero(n);
  return result;
}

std::vector<Vec3> vertex_normals(const IndexedMesh& mesh, NormalWeight weight) {
  std::vector<Vec3> sum(mesh.vertex_count(), Vec3::Zero());
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const Vec3 area_vector = newell_area_vector(mesh, f);
    const Vec3 unit = normalized_or_zero(area_vector);
    const auto corners = mesh.face(f);
    const std::size_t n = corners.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Index v = corners[i];
      switch (weight) {
        case NormalWeight::uniform: sum[v] += unit; break;
        case NormalWeight::area: sum[v] += area_vector; break;
        case NormalWeight::angle:
          sum[v] += corner_angle(mesh.positions[v], mesh.positions[corners[(i + 1) % n]],
                                 mesh.positions[corners[(i + n - 1) % n]]) *
                    unit;
          break;
      }
    }
  }
  for (Vec3& n : sum) n = normalized_or_zero(n);
  return sum;
}

std::vector<Vec3> edge_normals(const IndexedMesh& mesh, const Connectivity& topology) {
  if (topology.face_count() != mesh.face_count()) throw InvalidInput("edge_normals: connectivity of another mesh");
  const std::vector<Vec3> faces = face_normals(mesh);
  std::vector<Vec3> result(topology.edge_count(), Vec3::Zero());
  for (Index h = 0; h < topology.halfedge_count(); ++h) result[topology.edge(h)] += faces[Connectivity::face(h)];
  for (Vec3& n : result) n = normalized_or_zero(n);
  return result;
}

void compute_vertex_normals(IndexedMesh& mesh, NormalWeight weight) { mesh.normals = vertex_normals(mesh, weight); }

}  // namespace meshlod::geometry
