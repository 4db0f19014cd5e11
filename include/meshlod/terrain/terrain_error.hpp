#pragma once

#include <cstddef>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/terrain/height_field.hpp"

/// The verifier: rasterises any triangle mesh back onto a height field's grid and measures the vertical error.
///
///   for every triangle (x, y mapped to grid columns/rows through the field's GeoReference):
///     for every grid sample in its bounding box whose barycentric coordinates are all >= -1e-9:
///       error(sample) = max(error(sample), |height(sample) - interpolated z|)
///   max, RMS over the valid samples covered by at least one triangle; uncovered valid samples are counted
///
/// Independent of the builders (different rasterisation: floating-point barycentrics with a tolerance instead
/// of exact integer spans), so tests and the CLI's --check use it to verify what the builders claim.
namespace meshlod {

/// What measure_terrain_error() reports. Errors are vertical, in height units.
struct TerrainErrorReport {
  double max_error = 0.0;
  double rms_error = 0.0;
  double mean_error = 0.0;
  std::size_t covered_samples = 0;    ///< valid samples inside some triangle
  std::size_t uncovered_samples = 0;  ///< valid samples inside no triangle (holes, or a mesh smaller than the grid)
  std::size_t nodata_samples = 0;     ///< samples without data (excluded)
  std::size_t worst_column = 0, worst_row = 0;  ///< where max_error is
};

/// Measures `mesh` (a triangle mesh with x, y in the field's world units) against `field`. Triangles of any
/// orientation are accepted; degenerate ones are skipped. Throws InvalidInput if the mesh is not a triangle mesh.
/// O(samples covered + triangles); O(samples) memory (one float per sample).
[[nodiscard]] TerrainErrorReport measure_terrain_error(const IndexedMesh& mesh, const HeightField& field);

}  // namespace meshlod
