#pragma once
// Separating-axis test of a triangle against a closed axis-aligned box (Akenine-Möller, "Fast 3D triangle-box
// overlap testing", 2001): the box's three axes, the triangle's normal and the nine edge cross products.
// Every comparison is closed, so a triangle that only touches the box (a vertex or an edge on a cell face) overlaps
// it; the caller widens the box by a margin above the rounding error of the products, which makes the test
// conservative: a box reported separate is separate.
#include <algorithm>
#include <cmath>

#include "meshlod/core/types.hpp"

namespace meshlod::solid::detail {

/// Whether triangle (a, b, c) meets the closed box of centre `centre` and half side `half`.
inline bool triangle_overlaps_box(const Vec3& centre, double half, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = a - centre, v1 = b - centre, v2 = c - centre;
  for (int axis = 0; axis < 3; ++axis) {
    if (std::min({v0[axis], v1[axis], v2[axis]}) > half || std::max({v0[axis], v1[axis], v2[axis]}) < -half) {
      return false;
    }
  }
  const auto separates = [&](const Vec3& direction) {
    const double p0 = direction.dot(v0), p1 = direction.dot(v1), p2 = direction.dot(v2);
    const double r = half * direction.cwiseAbs().sum();
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
  };
  const Vec3 edges[3] = {v1 - v0, v2 - v1, v0 - v2};
  if (separates(edges[0].cross(edges[1]))) return false;
  for (const Vec3& edge : edges) {
    for (int axis = 0; axis < 3; ++axis) {
      if (separates(Vec3::Unit(axis).cross(edge))) return false;
    }
  }
  return true;
}

}  // namespace meshlod::solid::detail
