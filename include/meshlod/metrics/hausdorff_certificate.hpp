#pragma once

// A certified upper bound on the two-sided Hausdorff distance, cheap when the answer is "within the threshold".
//
// For a triangle t, p ↦ d(p, t) is convex, so on a triangle T whose three corners lie within r of t every point of
// T lies within r of t, hence within r of the surface. And d(·, surface) is 1-Lipschitz, so every point of T lies
// within d(c, surface) + R of it, c the centroid and R the largest corner distance from c. Per direction X -> Y:
//
//   for each vertex v of X: d(v), f(v) <- closest point of Y (BVH)
//   for each triangle T = (p0, p1, p2) of X, recursively:
//     u <- min over t in {f(p0), f(p1), f(p2)} of max_i d(p_i, t)             (convex: T lies within u of Y)
//     if u <= threshold: T is proved, bound u
//     d(c), f(c) <- closest point of Y to the centroid c
//     u <- min(u, min over t in {f(c)} ∪ faces sharing a vertex with f(c) of max_i d(p_i, t), d(c) + R)
//     if u <= threshold: proved, bound u
//     if some evaluated distance exceeds the threshold, or depth = max_depth: stop, bound u (not proved)
//     split T 1:4 at its edge midpoints (each queried), bound <- min(u, max of the four children's bounds)
//   upper bound X -> Y: max of the triangles' bounds; lower bound: the largest distance evaluated
//
// "Proved" is exact up to rounding: every bound is widened by 1e-12 of the largest coordinate magnitude, which
// covers the rounding of the distance arithmetic and of the midpoints (each off the true midpoint by an ulp, so the
// children tile their parent only to that precision). A proved result means the true Hausdorff distance, and so
// every sampled compare() of the same meshes, is at most the threshold. A region where a distance over the
// threshold was evaluated is not refined: it is disproved there, and the lower bound says by how much. Surfaces
// with coordinates beyond 2^±200 are first scaled by one power of two (exact) so the largest lies in [0.5, 1): the
// distance arithmetic would overflow above ~1e77 and underflow below ~1e-150; a NaN, a zero or a missing closest
// face counts as "not proved", never as a proof.
//
// Determinism: each triangle is bounded independently and the maxima are exact, so the result is the same for every
// thread count.

#include <cstddef>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Options of certify_hausdorff_within().
struct HausdorffCertificateSettings {
  int max_depth = 10;  ///< 1:4 splits of one triangle at most (4^max_depth pieces), in [0, 16]
  int threads = 1;    ///< worker threads, >= 0; 0 = all cores. The result does not depend on it.
};

/// Bounds on the distance from surface X to surface Y, absolute (mesh units).
struct OneSidedCertificate {
  double upper_bound = 0;  ///< every point of X lies within this of Y (certified)
  double lower_bound = 0;  ///< the largest distance evaluated: some point of X lies this far from Y
  std::size_t unproved = 0;     ///< pieces of X whose bound exceeds the threshold
  std::size_t evaluations = 0;  ///< closest-point queries made
};

/// Outcome of certify_hausdorff_within(). Distances absolute, in mesh units.
struct HausdorffCertificate {
  bool is_within = false;  ///< proved: the two-sided Hausdorff distance of A and B is at most the threshold
  double upper_bound = 0;  ///< max of the one-sided upper bounds: Hausdorff(A, B) <= upper_bound
  double lower_bound = 0;  ///< max of the one-sided lower bounds: Hausdorff(A, B) >= lower_bound
  OneSidedCertificate a_to_b;  ///< points of A against B
  OneSidedCertificate b_to_a;  ///< points of B against A
};

/// Tries to prove Hausdorff(A, B) <= threshold (absolute, mesh units) both ways (see the pseudocode above).
/// Refinement stops where a piece is proved, so upper_bound is tight only near the largest distances: it is at
/// most the threshold when proved, and where not proved it is a valid but possibly loose bound.
/// Polygon faces are triangulated in a copy. Throws InvalidInput when a mesh has no face or fails
/// check_consistent(), when the threshold is negative or not finite, when max_depth is outside [0, 16] or threads < 0.
/// O((V + T·k) log T) time for k pieces per triangle (1 where proved at once), O(V + T) memory.
[[nodiscard]] HausdorffCertificate certify_hausdorff_within(const IndexedMesh& a, const IndexedMesh& b,
                                                            double threshold,
                                                            const HausdorffCertificateSettings& settings = {});

}  // namespace meshlod
