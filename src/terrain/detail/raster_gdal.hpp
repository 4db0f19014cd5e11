#pragma once

// GDAL rasters (GeoTIFF and every other raster driver of the installed GDAL). Compiled only when CMake found
// GDAL (MESHLOD_HAVE_GDAL).
#include <filesystem>

#include "meshlod/terrain/height_field.hpp"

namespace meshlod::terrain_detail {

/// Band 1 of a GDAL raster: heights = value * band scale + band offset, then the caller's z_scale / z_offset.
/// The geotransform gives the georeference (sample centres: half a pixel in from the corner); a geographic
/// spatial reference sets is_geographic. The band's no-data value and NaN samples are no-data.
/// Throws IoError for a file GDAL cannot open, a raster without bands, a rotated geotransform, or a size above
/// max_samples.
[[nodiscard]] HeightField read_gdal_raster(const std::filesystem::path& path, const RasterReadOptions& options);

}  // namespace meshlod::terrain_detail
