#include "meshlod/core/mesh_measures.hpp"

namespace meshlod {

double surface_area(const IndexedMesh& mesh) {
  double area = 0;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto [a, b, c] = mesh.triangle(f);
    area += triangle_area(mesh.positions[a], mesh.positions[b], mesh.positions[c]);
  }
  return area;
}

double signed_volume(const IndexedMesh& mesh) {
  // Relative to the bounding-box centre, so large coordinate offsets do not cancel digits.
  const BoundingBox box = mesh.bounding_box();
  const Vec3 origin = box.is_empty() ? Vec3::Zero() : Vec3((box.min + box.max) / 2);
  double volume = 0;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto [a, b, c] = mesh.triangle(f);
    volume += signed_tetrahedron_volume(mesh.positions[a] - origin, mesh.positions[b] - origin,
                                        mesh.positions[c] - origin);
  }
  return volume;
}

}  // namespace meshlod
