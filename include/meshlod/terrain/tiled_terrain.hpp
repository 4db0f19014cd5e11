#pragma once

#include <cstddef>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/terrain/height_field.hpp"

/// Tiled triangulation of large height fields: the grid is cut into square tiles of `tile_size` cells that share
/// their border rows and columns, each tile is triangulated on its own (on several threads), and the tiles are welded
/// into one conforming mesh.
///
///   greedy insertion: each border is first reduced to a polyline by 1D greedy insertion over its own samples
///     (deterministic from those samples alone, so both tiles sharing it get the same vertices); a tile starts from
///     its frame's polyline vertices and refines only its interior, never inserting on its frame
///   quadtree: tiles of 2^k cells are the global bintree cut at the tile level; a border midpoint's diamond has a
///     triangle in each tile, so neighbours exchange their border errors and rebuild until no border error changes
///     (each tile then splits a border midpoint iff its neighbour does)
///   weld: a vertex on a tile frame is merged with the same grid sample of the neighbour; interior ones are unique
///
/// The bound holds everywhere: interior samples by the tile's own exact error, frame samples by the polyline's
/// (greedy) or by the exchanged errors (quadtree). Output is deterministic and independent of the thread count.
namespace meshlod {

enum class TerrainMethod { delaunay, quadtree };

/// Settings of tiled_triangulate().
struct TiledTerrainSettings {
  TerrainMethod method = TerrainMethod::delaunay;
  double max_error = 0.0;        ///< height units, >= 0
  std::size_t tile_size = 1024;  ///< cells per tile side, >= 2 (the last row and column of tiles may be smaller);
                                 ///< a power of two for the quadtree, which also needs (width - 1) and
                                 ///< (height - 1) to be multiples of it
  std::size_t threads = 0;       ///< 0: all cores
};

/// What tiled_triangulate() returns.
struct TiledTerrainResult {
  IndexedMesh mesh;       ///< x, y in world units (the field's GeoReference), z = height; CCW seen from +z
  double bound = 0.0;     ///< guaranteed max vertical error (<= max_error)
  std::size_t tiles_x = 0, tiles_y = 0;
  std::size_t rounds = 1;  ///< quadtree: builds of every tile until the border errors were settled
  double time_ms = 0.0;
};

/// Triangulates `field` tile by tile at `settings.max_error` into one mesh: manifold, no cracks or T-junctions,
/// its only boundary the raster's outline (and holes at no-data samples). Memory: the field, the output, and per
/// worker thread one tile's copy and builder; besides these, greedy insertion holds one row of tiles' meshes, the
/// quadtree every tile's mesh (its borders settle only when all tiles agree). Throws InvalidInput for a field
/// smaller than 2 x 2, a negative max_error, a tile_size below 2, or (quadtree) a tile_size or grid the quadtree
/// cannot tile.
[[nodiscard]] TiledTerrainResult tiled_triangulate(const HeightField& field, const TiledTerrainSettings& settings);

}  // namespace meshlod
