// GDAL's C API (stable across GDAL versions, unlike the C++ classes).
#include "terrain/detail/raster_gdal.hpp"

#include <cmath>
#include <memory>
#include <mutex>
#include <vector>

#include <cpl_error.h>
#include <gdal.h>
#include <ogr_srs_api.h>
#include <fmt/format.h>

#include "meshlod/core/error.hpp"

namespace meshlod::terrain_detail {
namespace {

// GDAL prints its errors to stderr by default; they are turned into IoError messages instead.
void CPL_STDCALL quiet_handler(CPLErr, CPLErrorNum, const char*) {}

struct DatasetCloser {
  void operator()(void* ds) const { GDALClose(ds); }
};

// Keeps GDAL quiet for the whole read, whichever way it ends.
struct QuietGdal {
  QuietGdal() { CPLPushErrorHandler(quiet_handler); }
  ~QuietGdal() { CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;
};

}  // namespace

HeightField read_gdal_raster(const std::filesystem::path& path, const RasterReadOptions& options) {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
  const std::string name = path.string();
  const QuietGdal quiet;
  CPLErrorReset();
  std::unique_ptr<void, DatasetCloser> ds(GDALOpen(name.c_str(), GA_ReadOnly));
  auto fail = [&](const std::string& reason) { throw IoError(name, {}, reason); };
  if (!ds) {
    const std::string message = CPLGetLastErrorMsg();
    fail(message.empty() ? "not a raster GDAL can read" : "GDAL: " + message);
  }
  if (GDALGetRasterCount(ds.get()) < 1) fail("the raster has no band");
  const auto width = static_cast<std::uint64_t>(GDALGetRasterXSize(ds.get()));
  const auto height = static_cast<std::uint64_t>(GDALGetRasterYSize(ds.get()));
  if (width * height > options.max_samples) {
    fail(fmt::format("{} x {} samples exceed the limit of {}", width, height, options.max_samples));
  }
  HeightField field(width, height);
  double gt[6] = {0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  if (GDALGetGeoTransform(ds.get(), gt) == CE_None) {
    if (gt[2] != 0.0 || gt[4] != 0.0) fail("rotated or sheared geotransform (not an axis-aligned grid)");
    field.geo = {.origin_x = gt[0] + 0.5 * gt[1], .origin_y = gt[3] + 0.5 * gt[5], .cell_x = gt[1], .cell_y = gt[5]};
    if (OGRSpatialReferenceH srs = GDALGetSpatialRef(ds.get())) field.geo.is_geographic = OSRIsGeographic(srs) != 0;
  } else {
    field.geo = {.origin_x = 0.0, .origin_y = 0.0, .cell_x = 1.0, .cell_y = -1.0};  // as for a PNG
  }
  if (!(field.geo.cell_x > 0.0)) fail("the geotransform's column step is not positive");

  GDALRasterBandH band = GDALGetRasterBand(ds.get(), 1);
  std::vector<double> row(width);
  int has_nodata = 0;
  const double nodata = GDALGetRasterNoDataValue(band, &has_nodata);
  const double scale = GDALGetRasterScale(band, nullptr), offset = GDALGetRasterOffset(band, nullptr);
  for (std::uint64_t y = 0; y < height; ++y) {
    if (GDALRasterIO(band, GF_Read, 0, static_cast<int>(y), static_cast<int>(width), 1, row.data(),
                     static_cast<int>(width), 1, GDT_Float64, 0, 0) != CE_None) {
      fail(fmt::format("row {}: GDAL: {}", y, CPLGetLastErrorMsg()));
    }
    for (std::uint64_t x = 0; x < width; ++x) {
      const double v = row[x];
      if ((has_nodata && v == nodata) || std::isnan(v)) {
        field.set_valid(x, y, false);
      } else {
        field.at(x, y) = (v * scale + offset) * options.z_scale + options.z_offset;
      }
    }
  }
  return field;
}

}  // namespace meshlod::terrain_detail
