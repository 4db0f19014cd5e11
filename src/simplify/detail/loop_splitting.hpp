#pragma once

#include <array>
#include <span>
#include <vector>

#include "simplify/detail/mutable_triangles.hpp"

/// Hole retriangulation by recursive loop splitting (Schroeder, Zarge, Lorensen, "Decimation of triangle
/// meshes", SIGGRAPH 1992, §4.3):
///
///     split(loop):
///         if loop has 3 vertices: emit it as a triangle
///         for every split line (w_i, w_j) of non-adjacent loop vertices:
///             split plane: through the line, orthogonal to the loop's average plane (normal (w_j − w_i) × N)
///             valid if the two half-loops lie strictly on opposite sides and w_i–w_j is not already an edge
///             aspect ratio = smallest distance of a loop vertex to the plane / |w_j − w_i|
///         take the valid line of the best aspect ratio (the first on ties); split(w_i..w_j); split(w_j..w_i)
///
///          w3 ---- w2                w3 ---- w2
///         /          \              /  \      \        the split line w0–w3 separates w1, w2 from w4, w5;
///       w4     v      w1    ==>   w4    \      w1      each half is split again until triangles remain
///         \          /              \    \    /
///          w5 ---- w0                w5 ---- w0
namespace meshlod::detail {

using LoopTriangles = std::vector<std::array<Index, 3>>;

/// Triangulates `loop` (mesh vertex ids, counter-clockwise seen from `normal`, at least 3) into `out`
/// (appended, counter-clockwise). Returns false when some sub-loop has no valid split, or a final triangle
/// would repeat a live face other than those in `replaced` (the faces the new triangles replace).
/// O(n³) for n loop vertices.
[[nodiscard]] bool split_loop(const MutableTriangles& mesh, std::span<const Index> loop, const Vec3& normal,
                              std::span<const Index> replaced, LoopTriangles& out);

}  // namespace meshlod::detail
