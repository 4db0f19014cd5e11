#pragma once

// Greedy insertion for one tile of a tiled triangulation (tiled_terrain.cpp). Neighbouring tiles share their
// border rows and columns, and both must put exactly the same vertices on them; so the frame is settled before
// the tile is refined, from the border samples alone (border_polyline.hpp), and the tile's builder leaves it alone.
#include <array>
#include <cstdint>
#include <vector>

#include "meshlod/terrain/greedy_insertion.hpp"

namespace meshlod::terrain_detail {

/// Greedy insertion on `tile` that starts from its four corners plus `frame_vertices` (tile-grid points on its
/// outer rows and columns, no corner, no repeat) and never scans a frame sample: it neither measures their error
/// (the caller bounds it) nor inserts one, and the redundant-vertex pass keeps every frame vertex. A frame vertex
/// without data makes its triangles no-data ones. The mesh is in the tile's world units (its GeoReference).
/// Throws like greedy_insertion().
[[nodiscard]] GreedyResult greedy_insertion_with_fixed_frame(
    const HeightField& tile, const GreedySettings& settings,
    const std::vector<std::array<std::uint32_t, 2>>& frame_vertices);

}  // namespace meshlod::terrain_detail
