// GDAL's C API (stable across GDAL versions, unlike the C++ classes).
#include "terrain/detail/raster_gdal.hpp"

#include <cmath>
#include <memory>
#include <vector>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "terrain/detail/gdal_api.hpp"

namespace meshlod::terrain_detail {
namespace {

// GDAL prints its errors to stderr by default; they are turned into IoError messages instead.
void CPL_STDCALL quiet_handler(CPLErr, CPLErrorNum, const char*) {}

struct DatasetCloser {
  const GdalApi* gdal;
  void operator()(void* ds) const { gdal->close(ds); }
};

// Keeps GDAL quiet for the whole read, whichever way it ends.
class QuietGdal {
 public:
  explicit QuietGdal(const GdalApi& gdal) : gdal_(gdal) { gdal_.push_error_handler(quiet_handler); }
  ~QuietGdal() { gdal_.pop_error_handler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;

 private:
  const GdalApi& gdal_;
};

}  // namespace

HeightField read_gdal_raster(const std::filesystem::path& path, const RasterReadOptions& options) {
  const std::string name = path.string();
  const GdalApi& gdal = gdal_api(name.c_str());
  const QuietGdal quiet(gdal);
  gdal.error_reset();
  std::unique_ptr<void, DatasetCloser> ds(gdal.open(name.c_str(), GA_ReadOnly), DatasetCloser{&gdal});
  auto fail = [&](const std::string& reason) { throw IoError(name, {}, reason); };
  if (!ds) {
    const std::string message = gdal.last_error_message();
    fail(message.empty() ? "not a raster GDAL can read" : "GDAL: " + message);
  }
  if (gdal.raster_count(ds.get()) < 1) fail("the raster has no band");
  const auto width = static_cast<std::uint64_t>(gdal.raster_x_size(ds.get()));
  const auto height = static_cast<std::uint64_t>(gdal.raster_y_size(ds.get()));
  if (width * height > options.max_samples) {
    fail(fmt::format("{} x {} samples exceed the limit of {}", width, height, options.max_samples));
  }
  HeightField field(width, height);
  double gt[6] = {0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  if (gdal.geo_transform(ds.get(), gt) == CE_None) {
    if (gt[2] != 0.0 || gt[4] != 0.0) fail("rotated or sheared geotransform (not an axis-aligned grid)");
    field.geo = {.origin_x = gt[0] + 0.5 * gt[1], .origin_y = gt[3] + 0.5 * gt[5], .cell_x = gt[1], .cell_y = gt[5]};
    if (OGRSpatialReferenceH srs = gdal.spatial_ref(ds.get())) field.geo.is_geographic = gdal.is_geographic(srs) != 0;
  } else {
    field.geo = {.origin_x = 0.0, .origin_y = 0.0, .cell_x = 1.0, .cell_y = -1.0};  // as for a PNG
  }
  if (!(field.geo.cell_x > 0.0)) fail("the geotransform's column step is not positive");

  GDALRasterBandH band = gdal.raster_band(ds.get(), 1);
  std::vector<double> row(width);
  int has_nodata = 0;
  const double nodata = gdal.no_data_value(band, &has_nodata);
  const double scale = gdal.raster_scale(band, nullptr), offset = gdal.raster_offset(band, nullptr);
  for (std::uint64_t y = 0; y < height; ++y) {
    if (gdal.raster_io(band, GF_Read, 0, static_cast<int>(y), static_cast<int>(width), 1, row.data(),
                     static_cast<int>(width), 1, GDT_Float64, 0, 0) != CE_None) {
      fail(fmt::format("row {}: GDAL: {}", y, gdal.last_error_message()));
    }
    for (std::uint64_t x = 0; x < width; ++x) {
      const double v = row[x];
      if ((has_nodata && v == nodata) || std::isnan(v)) {
        field.set_valid(x, y, false);
      } else {
        const double z = (v * scale + offset) * options.z_scale + options.z_offset;
        if (!std::isfinite(z)) fail(fmt::format("row {}, column {}: the height is not finite ({})", y, x, v));
        field.at(x, y) = z;
      }
    }
  }
  return field;
}

}  // namespace meshlod::terrain_detail
