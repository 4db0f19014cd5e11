#pragma once

#include <cmath>

#include "meshlod/core/types.hpp"
#include "meshlod/simplify/quadric.hpp"

/// Lindstrom–Turk's volume-preservation constraint on the quadric placement of an edge collapse (P. Lindstrom and
/// G. Turk, "Fast and memory efficient polygonal simplification", IEEE Visualization 1998, section 4.1):
///
///     the faces t = (x0, x1, x2) around the edge (both endpoints' faces, the two shared ones once) each become
///     (p, ·, ·) or vanish; the volume between the old and the new surface is Σ_t det(p − x0, x1 − x0, x2 − x0) / 6
///     = (g·p − h) / 6 with  g = Σ_t n_t,  h = Σ_t n_t·x0,  n_t = (x1 − x0) × (x2 − x0)
///     constraint:  g·p = h   (the collapse neither adds nor removes volume)
///     placement:   the quadric's optimum s moved onto that plane along the direction that raises the quadric
///                  least: p = s + d (h − g·s) / (g·d),  d = (A + μI)⁻¹ g,  μ = ε trace(A) / 3
///
/// The memoryless constraint (from the current faces) complements the quadric, which remembers the input planes
/// but not how the new faces span the ring: on a curved surface the quadric's optimum lies near the surface and
/// the new faces, chords to the ring, cut inside it (convex parts) or outside (concave ones); the volume
/// constraint lifts p so that the chords straddle the surface, which is what the mean distance measures.
/// μ keeps d finite where A is singular (flat and cylindrical stars): along A's null directions p may slide, but
/// only by the small part of g that points there.
namespace meshlod::detail {

/// The volume constraint g·p = h of the faces around an edge, accumulated face by face.
struct VolumeConstraint {
  Vec3 gradient = Vec3::Zero();  // g: the sum of the faces' doubled-area normals (length²)
  double offset = 0;             // h (length³)

  void add_face(const Vec3& x0, const Vec3& x1, const Vec3& x2) {
    const Vec3 n = (x1 - x0).cross(x2 - x0);
    gradient += n;
    offset += n.dot(x0);
  }
};

/// The point of the plane g·p = h reached from `start` along (A + μI)⁻¹ g (A: the quadric's matrix), i.e. the
/// minimiser of Q(p) + μ|p − start|² under the constraint when `start` minimises Q. Returns `start` when the
/// constraint is degenerate (g·d ≤ 0 or not finite).
[[nodiscard]] inline Vec3 volume_preserving_position(const Quadric& q, const Vec3& start,
                                                     const VolumeConstraint& volume) {
  constexpr double kRegularisation = 1e-2;  // ε: the share of the mean eigenvalue added to A
  Quadric shifted = q;
  const double mu = kRegularisation * (q.a00 + q.a11 + q.a22) * (1.0 / 3.0);
  shifted.a00 += mu, shifted.a11 += mu, shifted.a22 += mu;
  // minimizer() solves A p = −b: with b = −g it returns d = A⁻¹ g.
  shifted.b0 = -volume.gradient.x(), shifted.b1 = -volume.gradient.y(), shifted.b2 = -volume.gradient.z();
  Vec3 d;
  if (!shifted.minimizer(d, 1e-12)) return start;
  const double gd = volume.gradient.dot(d);
  if (!(gd > 0) || !std::isfinite(gd)) return start;
  return start + ((volume.offset - volume.gradient.dot(start)) / gd) * d;
}

}  // namespace meshlod::detail
