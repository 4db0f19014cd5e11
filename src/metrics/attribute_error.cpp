#include "meshlod/metrics/attribute_error.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"

namespace meshlod {
namespace {

// Accumulates one attribute's deviations.
struct Tally {
  double max = 0, weighted = 0, weight = 0;
  std::size_t samples = 0;
  void add(double deviation, double w) {
    max = std::max(max, deviation);
    weighted += w * deviation;
    weight += w;
    ++samples;
  }
  [[nodiscard]] AttributeDeviation result() const {
    return {max, weight > 0 ? weighted / weight : 0.0, samples};
  }
};

template <typename T, typename W>
T interpolate(const std::vector<T>& values, const std::array<Index, 3>& t, const W& w) {
  return w.x() * values[t[0]] + w.y() * values[t[1]] + w.z() * values[t[2]];
}

double angle_degrees(Vec3 n, Vec3 m) {
  if (n.norm() == 0 || m.norm() == 0) return 180.0;  // no direction to compare: the worst case
  n.normalize(), m.normalize();
  return std::atan2(n.cross(m).norm(), n.dot(m)) * (180.0 / std::numbers::pi);
}

}  // namespace

AttributeErrorResult attribute_error(const IndexedMesh& a_in, const IndexedMesh& b_in) {
  check_consistent(a_in);
  check_consistent(b_in);
  if (a_in.face_count() == 0) throw InvalidInput("attribute_error: the reference mesh has no face");
  IndexedMesh a_storage, b_storage;
  const IndexedMesh* a = &a_in;
  const IndexedMesh* b = &b_in;
  if (!a->is_triangle_mesh()) a_storage = a_in, triangulate(a_storage), a = &a_storage;
  if (!b->is_triangle_mesh()) b_storage = b_in, triangulate(b_storage), b = &b_storage;
  const bool normals = !a->normals.empty() && !b->normals.empty();
  const bool colors = !a->colors.empty() && !b->colors.empty();
  const bool uvs = !a->uvs.empty() && !b->uvs.empty();
  AttributeErrorResult result;
  if (!normals && !colors && !uvs) return result;

  const TriangleBvh bvh(*a);
  Tally normal, color, uv;
  Index hint = kInvalidIndex;
  // One sample of B: its attributes at barycentric weights w of B's face t, against A's at the closest point.
  const auto sample = [&](const std::array<Index, 3>& t, const Vec3& w, double weight) {
    const Vec3 p = interpolate(b->positions, t, w);
    const ClosestPoint cp = bvh.closest_point(p, std::numeric_limits<double>::infinity(), hint);
    if (!cp.found()) return;
    hint = cp.face;
    const auto ta = a->triangle(cp.face);
    if (normals) normal.add(angle_degrees(interpolate(b->normals, t, w), interpolate(a->normals, ta, cp.barycentric)), weight);
    if (colors) {
      const Color cb = interpolate(b->colors, t, Eigen::Vector3f(w.cast<float>()));
      const Color ca = interpolate(a->colors, ta, Eigen::Vector3f(cp.barycentric.cast<float>()));
      color.add(static_cast<double>((cb - ca).norm()), weight);
    }
    if (uvs) uv.add((interpolate(b->uvs, t, w) - interpolate(a->uvs, ta, cp.barycentric)).norm(), weight);
  };
  constexpr double kSixth = 1.0 / 6.0, kTwoThirds = 2.0 / 3.0, kThird = 1.0 / 3.0;
  std::vector<bool> vertex_done(b->vertex_count(), false);
  for (std::size_t f = 0; f < b->face_count(); ++f) {
    const auto t = b->triangle(f);
    const double area = 0.5 * (b->positions[t[1]] - b->positions[t[0]])
                                  .cross(b->positions[t[2]] - b->positions[t[0]])
                                  .norm();
    sample(t, Vec3(kThird, kThird, kThird), 0.25 * area);
    sample(t, Vec3(kTwoThirds, kSixth, kSixth), 0.25 * area);
    sample(t, Vec3(kSixth, kTwoThirds, kSixth), 0.25 * area);
    sample(t, Vec3(kSixth, kSixth, kTwoThirds), 0.25 * area);
    for (int k = 0; k < 3; ++k) {
      if (vertex_done[t[k]]) continue;
      vertex_done[t[k]] = true;
      sample(t, Vec3::Unit(k), 0.0);  // in the max only
    }
  }
  if (normals) result.normal = normal.result();
  if (colors) result.color = color.result();
  if (uvs) result.uv = uv.result();
  return result;
}

}  // namespace meshlod
