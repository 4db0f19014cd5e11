#include "terrain/detail/gdal_api.hpp"

#include <dlfcn.h>

#include <string>

#include "meshlod/core/error.hpp"

namespace meshlod::terrain_detail {
namespace {

struct LoadedGdal {
  GdalApi api{};
  std::string error;  // empty when every function was found
};

template <class Function>
void bind(void* library, const char* symbol, Function& function, std::string& error) {
  function = reinterpret_cast<Function>(dlsym(library, symbol));
  if (!function && error.empty()) error = std::string("GDAL has no function ") + symbol;
}

LoadedGdal load() {
  LoadedGdal loaded;
  // Once loaded, never closed: GDAL's drivers stay registered for the life of the process.
  void* library = dlopen(MESHLOD_GDAL_SONAME, RTLD_NOW | RTLD_LOCAL);
  if (!library) {
    const char* reason = dlerror();
    loaded.error = std::string("cannot load GDAL (" MESHLOD_GDAL_SONAME "): ") + (reason ? reason : "unknown");
    return loaded;
  }
  GdalApi& a = loaded.api;
  std::string& e = loaded.error;
  bind(library, "GDALAllRegister", a.all_register, e);
  bind(library, "GDALOpen", a.open, e);
  bind(library, "GDALClose", a.close, e);
  bind(library, "GDALGetRasterCount", a.raster_count, e);
  bind(library, "GDALGetRasterXSize", a.raster_x_size, e);
  bind(library, "GDALGetRasterYSize", a.raster_y_size, e);
  bind(library, "GDALGetGeoTransform", a.geo_transform, e);
  bind(library, "GDALGetSpatialRef", a.spatial_ref, e);
  bind(library, "OSRIsGeographic", a.is_geographic, e);
  bind(library, "GDALGetRasterBand", a.raster_band, e);
  bind(library, "GDALGetRasterNoDataValue", a.no_data_value, e);
  bind(library, "GDALGetRasterScale", a.raster_scale, e);
  bind(library, "GDALGetRasterOffset", a.raster_offset, e);
  bind(library, "GDALRasterIO", a.raster_io, e);
  bind(library, "CPLErrorReset", a.error_reset, e);
  bind(library, "CPLGetLastErrorMsg", a.last_error_message, e);
  bind(library, "CPLPushErrorHandler", a.push_error_handler, e);
  bind(library, "CPLPopErrorHandler", a.pop_error_handler, e);
  if (!e.empty()) {
    dlclose(library);
    return loaded;
  }
  a.all_register();
  return loaded;
}

}  // namespace

const GdalApi& gdal_api(const char* file) {
  static const LoadedGdal loaded = load();  // thread-safe, once
  if (!loaded.error.empty()) throw IoError(file, {}, loaded.error);
  return loaded.api;
}

}  // namespace meshlod::terrain_detail
