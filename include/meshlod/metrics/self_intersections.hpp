#pragma once
// Self-intersections of a triangle mesh: pairs of triangles that share no vertex and yet meet.
//
//   tree  <- a bounding-box hierarchy over the triangles (median splits of the centroids, 4 per leaf)
//   for each triangle t (in parallel): every triangle u > t whose box meets t's, sharing no vertex index with t:
//     meets(t, u) <- some edge of either crosses the other (exact orientations of the edge's ends against the plane
//                    and of the plane's corners around the edge; coplanar pairs seen along the axis of the largest
//                    exact shadow); a zero-area triangle is the union of its edges: segment against triangle, and
//                    two of them segment against segment (coplanar by orient3d, then their shadows along x, y, z)
// Two faces of a closed 2-manifold that share no vertex meet only where the surface passes through itself, so the
// count is 0 for an embedded surface. Pairs sharing a vertex or an edge are not tested (a fold there is a flipped
// face, which mesh_info() and the simplifiers' flip checks see).
#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Result of find_self_intersections().
struct SelfIntersections {
  std::size_t pairs = 0;                          ///< pairs of vertex-disjoint triangles that meet
  std::vector<std::pair<Index, Index>> examples;  ///< up to `max_examples` of them (triangle indices, first < second)
};

/// Whether the closed triangles s and t meet (touching included), exactly for the given doubles; a zero-area
/// triangle counts as the union of its edges. The pair test of find_self_intersections().
[[nodiscard]] bool triangles_meet(const std::array<Vec3, 3>& s, const std::array<Vec3, 3>& t);

/// The vertex-disjoint triangle pairs of `mesh` (polygons triangulated as core's triangulate() does) that meet,
/// touching included. Exact for the given doubles (orient3d and orient2d with exact signs). O(T log T) for a
/// surface whose triangles are not stacked on each other; threads from TBB.
[[nodiscard]] SelfIntersections find_self_intersections(const IndexedMesh& mesh, std::size_t max_examples = 16);

}  // namespace meshlod
