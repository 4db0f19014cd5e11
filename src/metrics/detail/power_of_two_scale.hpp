#pragma once

// Exact rescaling of meshes by a power of two, for distance arithmetic that would overflow or underflow: the
// point-triangle distance multiplies up to four coordinates (overflow above ~1e77, underflow below ~1e-77).
#include <algorithm>
#include <cmath>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod::metrics_detail {

/// The largest |coordinate| of the mesh's positions (0 for none).
inline double largest_magnitude(const IndexedMesh& mesh) {
  double m = 0;
  for (const Vec3& p : mesh.positions) m = std::max(m, p.cwiseAbs().maxCoeff());
  return m;
}

/// e such that the largest |coordinate| of a and b, times 2^-e, lies in [0.5, 1); 0 when every coordinate is 0 or
/// one is not finite (check_consistent() refuses those).
inline int unit_scale_exponent(const IndexedMesh& a, const IndexedMesh& b) {
  const double largest = std::max(largest_magnitude(a), largest_magnitude(b));
  int exponent = 0;
  if (std::isfinite(largest)) std::frexp(largest, &exponent);
  return exponent;
}

/// Coordinates up to 2^200 (~1.6e60) keep the distance arithmetic's products of four coordinates finite and normal:
/// only meshes beyond it need scaled copies.
inline constexpr int kLargestSafeExponent = 200;

/// Multiplies every position by 2^exponent: exact, barring underflow far below any distance that matters.
inline void scale_positions(IndexedMesh& mesh, int exponent) {
  for (Vec3& p : mesh.positions) {
    p = Vec3(std::ldexp(p.x(), exponent), std::ldexp(p.y(), exponent), std::ldexp(p.z(), exponent));
  }
}

}  // namespace meshlod::metrics_detail
