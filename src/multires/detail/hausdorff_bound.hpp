#pragma once
// A certified upper bound on the Hausdorff distance between two triangle surfaces: the multi-triangulation's error
// of a group (the clusters it consumed against the clusters it made).
//
//     seed: every vertex of either side gets its closest triangle of the other side (BVH); seen = the largest
//           distance, a distance attained, so the true Hausdorff distance is at least seen
//     every triangle of either side is a cell with an upper bound on the distance over it (below)
//     best first: while the largest cell bound exceeds max(seen, bounds of cells at kMaxDepth) by kSlack and the
//                 flat floor, split that cell in four (three midpoint queries; seen grows with them)
//     result = the largest bound left, of a cell popped or settled, or seen
//
// The cell bound, for corners p_j whose closest triangles T_j of the other side lie at distances d_j:
//     d(q) <= min_i max_j dist(p_j, T_i)   (the distance to one triangle is convex: it peaks at a corner)
//     d(q) <= max_j d_j + L / sqrt(3)      (d is 1-Lipschitz; q lies within L / sqrt(3) of a corner, L the longest
//                                           edge)
//     d(q) <= the first bound on each piece of a partition of the cell: a triangle at each corner, cut where the
//             distances to the two corners' triangles balance, bounded by its corner's triangle, and the middle one
//             by the best candidate (tight where the cell straddles an edge of the other side, where the first
//             bound is off by the distance of a corner to that edge)
// The candidates of a first cell are its corners' closest triangles and its centroid's; a corner on the other
// surface (a shared vertex) takes the triangle closest to a point just inside the cell, not any triangle there.
// Both directions share one queue and one seen: a group's coarse triangles have corners on the fine surface
// (distance 0), so by themselves they would split down to the floor; the fine side's removed vertices give the
// level to reach at once. Cells whose bound is already below the level to reach are settled without a queue entry
// (the level only grows).

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod::detail {

/// Work done by hausdorff_bound (for profiling and tests).
struct HausdorffBoundStats {
  std::size_t queries = 0;  ///< closest-point queries
  std::size_t splits = 0;   ///< cells split
};

/// An upper bound on the two-sided Hausdorff distance between the triangle meshes `a` and `b`, in mesh units; at
/// most a few percent above the true distance except where both are flat below a thousandth of their size.
/// Preconditions: triangle meshes with finite positions, each with at least one face. O((F_a + F_b) log F)
/// typically; at most 4^7 cells per triangle.
[[nodiscard]] double hausdorff_bound(const IndexedMesh& a, const IndexedMesh& b, HausdorffBoundStats* stats = nullptr);

}  // namespace meshlod::detail
