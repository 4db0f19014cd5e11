#pragma once

// GDAL's C API, loaded with dlopen on the first GDAL raster rather than linked: libgdal brings ~110 shared
// libraries, whose loading cost every meshlod process about 0.1 s of CPU at start whether it read a raster or not.
// Only the object library of raster_gdal.cpp and gdal_api.cpp includes this (it needs GDAL's headers).
#include <cpl_error.h>
#include <gdal.h>
#include <ogr_srs_api.h>

namespace meshlod::terrain_detail {

/// The GDAL functions meshlod calls, with GDAL's own signatures.
struct GdalApi {
  decltype(&GDALAllRegister) all_register;
  decltype(&GDALOpen) open;
  decltype(&GDALClose) close;
  decltype(&GDALGetRasterCount) raster_count;
  decltype(&GDALGetRasterXSize) raster_x_size;
  decltype(&GDALGetRasterYSize) raster_y_size;
  decltype(&GDALGetGeoTransform) geo_transform;
  decltype(&GDALGetSpatialRef) spatial_ref;
  decltype(&OSRIsGeographic) is_geographic;
  decltype(&GDALGetRasterBand) raster_band;
  decltype(&GDALGetRasterNoDataValue) no_data_value;
  decltype(&GDALGetRasterScale) raster_scale;
  decltype(&GDALGetRasterOffset) raster_offset;
  decltype(&GDALRasterIO) raster_io;
  decltype(&CPLErrorReset) error_reset;
  decltype(&CPLGetLastErrorMsg) last_error_message;
  decltype(&CPLPushErrorHandler) push_error_handler;
  decltype(&CPLPopErrorHandler) pop_error_handler;
};

/// GDAL loaded once per process (the library found at configure time, by its soname) with its drivers registered.
/// Throws IoError naming `file` when the library or one of its functions cannot be loaded.
[[nodiscard]] const GdalApi& gdal_api(const char* file);

}  // namespace meshlod::terrain_detail
