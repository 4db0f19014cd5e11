#pragma once

#include <cstdint>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace meshlod {

/// Index of a vertex, face, corner or half-edge. 32 bits: up to 4 G vertices and 1.4 G triangles (3 corners each).
using Index = std::uint32_t;

/// Sentinel for "no element" (a boundary half-edge's missing opposite, an unset map entry).
inline constexpr Index kInvalidIndex = std::numeric_limits<Index>::max();

/// Positions and vectors are double: georeferenced terrain and CAD coordinates need more than float's 24 bits,
/// and quadric sums lose accuracy in float.
using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
/// RGBA in [0, 1].
using Color = Eigen::Vector4f;

/// Axis-aligned bounding box. Empty (min > max) until a point is added.
struct BoundingBox {
  Vec3 min{Vec3::Constant(std::numeric_limits<double>::infinity())};
  Vec3 max{Vec3::Constant(-std::numeric_limits<double>::infinity())};

  void add(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  [[nodiscard]] bool is_empty() const { return (min.array() > max.array()).any(); }
  /// Length of the main diagonal; 0 for an empty box.
  [[nodiscard]] double diagonal() const { return is_empty() ? 0.0 : (max - min).norm(); }
};

}  // namespace meshlod
