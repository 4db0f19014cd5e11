#include "solid/detail/winding_number.hpp"

#include <cmath>
#include <numbers>

namespace meshlod::solid::detail {

namespace {

// Twice the signed solid angle of triangle t seen from `point` (Van Oosterom–Strackee).
double twice_solid_angle(const IndexedMesh& mesh, std::size_t t, const Vec3& point) {
  const auto [ia, ib, ic] = mesh.triangle(t);
  const Vec3 a = mesh.positions[ia] - point, b = mesh.positions[ib] - point, c = mesh.positions[ic] - point;
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double det = a.dot(b.cross(c));
  const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
  return 2.0 * std::atan2(det, denominator);
}

}  // namespace

double winding_number(const IndexedMesh& mesh, const Vec3& point) {
  double total = 0;
  for (std::size_t t = 0; t < mesh.face_count(); ++t) total += twice_solid_angle(mesh, t, point);
  return total / (4.0 * std::numbers::pi);
}

double winding_number(const IndexedMesh& mesh, std::span<const Index> faces, const Vec3& point) {
  double total = 0;
  for (const Index t : faces) total += twice_solid_angle(mesh, t, point);
  return total / (4.0 * std::numbers::pi);
}

}  // namespace meshlod::solid::detail
