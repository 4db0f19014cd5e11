#pragma once

// Exact closest point on a triangle (Ericson, "Real-Time Collision Detection", 2005, section 5.1.5), made robust for
// degenerate triangles.
//
//   classify p against the Voronoi regions of the triangle's features, in this order:
//     vertex a, vertex b, edge ab, vertex c, edge ac, edge bc, face
//   vertex region        -> the vertex
//   edge region          -> projection of p onto the edge (a zero-length edge gives its first end)
//   face region          -> projection of p onto the plane, unless the triangle is (nearly) degenerate:
//                           then the closest of the three edge segments
//
// The vertex tests are exact half-space tests that hold for any triangle, degenerate or not; each edge test returns
// a point of the edge whose projection lies inside the segment, which is the right answer for a collinear triangle
// as well. Only the face case divides by the squared double area, so it falls back to the edges when that area is
// below a relative 1e-12 of |ab|²|ac|² (a needle or cap whose plane is not numerically defined).

#include <algorithm>
#include <cmath>

#include "meshlod/core/types.hpp"

namespace meshlod {

/// The point of a triangle closest to a query point.
struct TrianglePoint {
  Vec3 point;                   ///< closest point on the triangle, in the input's units
  Vec3 barycentric;             ///< weights of a, b, c: each in [0, 1] and sum 1 (up to rounding), point = wa·a + wb·b + wc·c
  double squared_distance = 0;  ///< |p - point|², in squared input units
};

namespace detail {

/// Closest point of segment [a, b] to p as the weight t of b (point = a + t·(b - a)); 0 for a zero-length segment.
inline double segment_parameter(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (!(len2 > 0)) return 0.0;
  return std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
}

/// n / d clamped to [0, 1], 0 when d is not positive (a zero-length edge).
inline double safe_ratio(double n, double d) { return d > 0 ? std::clamp(n / d, 0.0, 1.0) : 0.0; }

inline TrianglePoint make_triangle_point(const Vec3& p, const Vec3& q, double wa, double wb, double wc) {
  return {q, Vec3(wa, wb, wc), (p - q).squaredNorm()};
}

/// The closest of the three edge segments: the answer for a triangle without a well-defined plane.
inline TrianglePoint closest_on_edges(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const double tab = segment_parameter(p, a, b);
  const double tac = segment_parameter(p, a, c);
  const double tbc = segment_parameter(p, b, c);
  TrianglePoint best = make_triangle_point(p, a + tab * (b - a), 1 - tab, tab, 0);
  TrianglePoint other = make_triangle_point(p, a + tac * (c - a), 1 - tac, 0, tac);
  if (other.squared_distance < best.squared_distance) best = other;
  other = make_triangle_point(p, b + tbc * (c - b), 0, 1 - tbc, tbc);
  if (other.squared_distance < best.squared_distance) best = other;
  return best;
}

}  // namespace detail

/// Closest point to `p` on the closed triangle (a, b, c), with its barycentric coordinates and squared distance.
/// Any triangle is accepted: a degenerate one (repeated corners, collinear corners, a needle) is treated as the
/// segment or point it collapses to. Inputs must be finite. Units: those of the inputs. O(1), no allocation.
[[nodiscard]] inline TrianglePoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                                             const Vec3& c) {
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const Vec3 ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return detail::make_triangle_point(p, a, 1, 0, 0);

  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return detail::make_triangle_point(p, b, 0, 1, 0);

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = detail::safe_ratio(d1, d1 - d3);
    return detail::make_triangle_point(p, a + v * ab, 1 - v, v, 0);
  }

  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return detail::make_triangle_point(p, c, 0, 0, 1);

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = detail::safe_ratio(d2, d2 - d6);
    return detail::make_triangle_point(p, a + w * ac, 1 - w, 0, w);
  }

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = detail::safe_ratio(d4 - d3, (d4 - d3) + (d5 - d6));
    return detail::make_triangle_point(p, b + w * (c - b), 0, 1 - w, w);
  }

  // Face region. va + vb + vc = |ab × ac|², the squared double area.
  const double denom = va + vb + vc;
  if (!(denom > 1e-12 * ab.squaredNorm() * ac.squaredNorm())) return detail::closest_on_edges(p, a, b, c);
  const double v = vb / denom;
  const double w = vc / denom;
  return detail::make_triangle_point(p, a + v * ab + w * ac, 1 - v - w, v, w);
}

/// Euclidean distance from `p` to the triangle (a, b, c), in the inputs' units. See closest_point_on_triangle.
[[nodiscard]] inline double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::sqrt(closest_point_on_triangle(p, a, b, c).squared_distance);
}

}  // namespace meshlod
