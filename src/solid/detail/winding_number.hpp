#pragma once

#include <span>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod::solid::detail {

/// Generalised winding number of `point` with respect to the triangles of `mesh`: the sum of their signed solid
/// angles over 4π (Van Oosterom–Strackee). An integer for a closed oriented surface and a point off it; accurate to
/// rounding when the point is not close to the surface relative to the mesh size. O(T).
[[nodiscard]] double winding_number(const IndexedMesh& mesh, const Vec3& point);
/// The same over the listed faces of `mesh` only (one shell of it, say).
[[nodiscard]] double winding_number(const IndexedMesh& mesh, std::span<const Index> faces, const Vec3& point);

}  // namespace meshlod::solid::detail
