#pragma once

#include "meshlod/core/types.hpp"

/// Robust geometric predicates in the plane and orient3d in space (Shewchuk 1997, "Adaptive precision floating-point
/// arithmetic and fast robust geometric predicates").
///
///   value = plain double evaluation
///   if |value| > error_bound(magnitudes): return sign(value)        (fast filter: almost every call)
///   else: evaluate the same determinant exactly with floating-point expansions (two_sum / two_product) and
///         return the sign of the exact value
///
/// The sign is always exact for any finite double inputs whose products do not underflow (|coordinates| within
/// about 1e-140 .. 1e140 apart from exact zeros). No global state, thread-safe.
namespace meshlod {

/// Twice the signed area of triangle (a, b, c): > 0 if a, b, c turn counter-clockwise, < 0 clockwise, 0 if
/// collinear. The sign is exact; the magnitude is the plain double approximation (exact 0 when collinear).
[[nodiscard]] double orient2d(const Vec2& a, const Vec2& b, const Vec2& c);

/// Six times the signed volume of tetrahedron (a, b, c, d), det[a − d; b − d; c − d]: > 0 if d lies below the
/// plane through a, b, c (they turn counter-clockwise seen from above it), < 0 above, 0 if the four are coplanar.
/// The sign is exact (Shewchuk's orient3d filter, then expansions); the magnitude is the double approximation.
[[nodiscard]] double orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// > 0 if d lies strictly inside the circle through a, b, c (which must be counter-clockwise; the sign flips for
/// clockwise), < 0 if outside, 0 if the four points are cocircular (or a, b, c collinear). Sign exact.
[[nodiscard]] double incircle(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

/// The exact-arithmetic paths alone (no filter): for tests and for callers that know the filter fails.
[[nodiscard]] double orient2d_exact(const Vec2& a, const Vec2& b, const Vec2& c);
[[nodiscard]] double incircle_exact(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);
[[nodiscard]] double orient3d_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

/// The plain, non-robust double evaluations (what the filter computes), for tests and benchmarks.
[[nodiscard]] double orient2d_fast(const Vec2& a, const Vec2& b, const Vec2& c);
[[nodiscard]] double incircle_fast(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

}  // namespace meshlod
