#pragma once

#include "meshlod/core/indexed_mesh.hpp"
#include "solid/detail/level_surface.hpp"

namespace meshlod::solid::detail {

/// Marching cubes over the loops of one level: triangles, positions in grid units.
[[nodiscard]] IndexedMesh marching_cubes_mesh(const LevelSurface& surface);

/// Dual contouring over the loops of one level, simplified while feasible when `simplify`, coplanar faces merged:
/// polygons, positions in mesh units (whose rounding the last crossing check must see).
[[nodiscard]] IndexedMesh planar_mesh(const SolidOctree& octree, const LevelSurface& surface, bool simplify);

}  // namespace meshlod::solid::detail
