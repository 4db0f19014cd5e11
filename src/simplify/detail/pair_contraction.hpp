#pragma once

#include "meshlod/simplify/simplify.hpp"
#include "simplify/detail/edge_collapse.hpp"

namespace meshlod::detail {

/// SimplifyMethod::pair (M. Garland, P. Heckbert, "Surface simplification using quadric error metrics",
/// SIGGRAPH 1997, section 3: pair selection, and QSlim) on a triangle mesh in place:
///
///     drop faces repeating a vertex, and all but the first of faces on the same three vertices
///     Q[v] = area-weighted plane quadrics of v's faces (+ boundary_weight × perpendicular planes on borders)
///     pairs = edges ∪ {(u, v) : |u − v| < t}        // t = pair_distance, found on a uniform grid of cell t
///     for each pair: p = argmin (Q[u] + Q[v]) (on the segment u–v when singular), cost = that sum at p / weight
///     while no stop rule holds: pop the cheapest pair whose two vertices have not changed since it was pushed
///         kept k = the endpoint nearer p (a locked endpoint is kept and p is its position), removed r
///         faces holding k and r die; r's other faces take k; a face that now repeats a face of k dies, and so
///             does that face if the two are reverses of each other (two sheets fused)
///         refuse it if a changed face turns by more than 90°, becomes degenerate or a new sliver, an observer
///             objects, or — when |k − r| ≥ t — it is not an edge or breaks the link condition
///         move k to p; Q[k] += Q[r]; r's pairs become k's; push every pair of k again
///
///     the non-edge pair (k, r), two cone tips:     r's faces now use k: one vertex with two fans (a
///                                                  non-manifold vertex until later contractions of the
///        a ---- b           a ---- b               pairs around it join the two sheets along edges)
///         \    /            \    /
///          \  /              \  /
///           r                 k
///           .        ==>     /  \ .
///           k               c ---- d
///          /  \ .
///         c ---- d
///
/// Dead faces get kInvalidIndex corners (simplify()'s compaction removes them and unused vertices).
/// `error` is the largest RMS quadric distance of an applied contraction, as for qem.
void contract_pairs(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                    SimplifyObserver* observer, SimplifyResult& result);

}  // namespace meshlod::detail
