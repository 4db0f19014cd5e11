#pragma once
// The input inside each grey cell of one depth, as the corners of its clipped pieces: what the guarantee
// dist(P -> P_k) <= 2^(m-k)·ε asks of a cell, checked without sampling.
//
//   V(c) <- the corners of the input's triangles clipped to the closed grey cell c (Sutherland–Hodgman on its six
//           planes): the input in c lies in the convex hulls of the clipped pieces
// A point's distance is convex, so its largest over a piece is at the piece's corners: a point q lies within the
// cell diagonal of all input in c iff it does of every point of V(c). The level surface leaves a grey cell without a
// sign change unrefined only when every crossing of a neighbour with loops is such a point (marching cubes' patches
// there lie in the convex hulls of their crossings).
#include <vector>

#include "meshlod/solid/solid_octree.hpp"

namespace meshlod::solid::detail {

struct CellCoverage {
  /// Cell c's V(c) (octree.grey_cells(level) order): input_corners[input_offsets[c] .. input_offsets[c + 1]), in
  /// cells of the depth; none when no input reaches it (the octree's conservative margin made it grey).
  std::vector<Index> input_offsets;
  std::vector<Vec3> input_corners;
};

/// Whether a squared distance, in cells of the depth, is at most the cell diagonal (less a rounding margin).
[[nodiscard]] inline bool within_diagonal(double squared) { return squared <= 3 * (1 - 1e-9); }

/// V(c) for every grey cell of depth `level`. O(T · cells per triangle).
[[nodiscard]] CellCoverage cell_coverage(const SolidOctree& octree, int level);

}  // namespace meshlod::solid::detail
