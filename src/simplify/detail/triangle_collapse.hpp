#pragma once

#include "meshlod/simplify/simplify.hpp"
#include "simplify/detail/edge_collapse.hpp"

namespace meshlod::detail {

/// SimplifyMethod::triangle_collapse (after B. Hamann, "A data reduction scheme for triangulated surfaces",
/// CAGD 1994) on a triangle mesh in place:
///
///     Q[v] = area-weighted plane quadrics of v's faces (+ boundary_weight × perpendicular planes on borders)
///     κ[v] = Σ |dihedral angle| · length / 4 over v's edges, divided by a third of v's face area (mean curvature)
///     priority(t) = area(t) · (mean κ of t's corners + 1 / diagonal)     // curvature-weighted size
///                   + RMS distance of Q[a] + Q[b] + Q[c] at its optimum    // so creases are not cut
///     while no stop rule holds: pop the triangle (a, b, c) of least priority
///         p = the minimiser of Q[a] + Q[b] + Q[c] (a fixed corner's position; on the boundary segment when two
///             corners share a boundary edge; the best of corners and centroid when singular)
///         refuse it if the merged vertex's link is not one simple cycle (boundaries closed by a virtual vertex:
///             topology would change), a face would flip or become a sliver, or an observer objects
///         merge a, b, c into the corner nearest p, moved to p; re-queue the faces around it and its ring
///
/// Reported to the observer as two edge collapses (b → a, c → a). Dead faces get kInvalidIndex corners.
/// `error` is the largest RMS quadric distance of an applied collapse, as for qem.
void collapse_triangles(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                        SimplifyObserver* observer, SimplifyResult& result);

}  // namespace meshlod::detail
