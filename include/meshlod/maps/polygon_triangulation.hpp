#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "meshlod/core/types.hpp"

/// Constrained Delaunay triangulation of a simple polygon (the hole left by a removed vertex, flattened).
///
///   ear clipping:  repeatedly cut off an ear (a strictly convex corner whose triangle holds no other polygon
///                  vertex, exact orient2d) until a triangle is left
///   Lawson flips:  while an interior diagonal is not locally Delaunay (incircle > 0) and its quadrilateral is
///                  strictly convex, flip it
///
/// The polygon's sides are the constraints: only diagonals are ever flipped, so the result is the constrained
/// Delaunay triangulation of the polygon (Lawson's flip algorithm converges to it from any triangulation).
/// Complexity: O(n³) worst case for n corners, meant for the small polygons of a 1-ring (n ≤ ~16).
namespace meshlod {

/// Triangles of polygon corner indices, counter-clockwise.
using PolygonTriangles = std::vector<std::array<Index, 3>>;

/// Triangulates the simple, counter-clockwise polygon `polygon` (at least 3 corners). Returns std::nullopt when
/// no ear can be found (the polygon is not simple, is clockwise, or is degenerate, e.g. all corners collinear),
/// so a caller can refuse the operation that needed it rather than produce folded triangles.
/// Every returned triangle has strictly positive orientation.
[[nodiscard]] std::optional<PolygonTriangles> triangulate_polygon_cdt(std::span<const Vec2> polygon);

}  // namespace meshlod
