#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "meshlod/core/error.hpp"
#include "meshlod/core/types.hpp"

/// A height field: a regular grid of heights (a raster) with a no-data mask and a georeference.
///
///   column c, row r (0-based, row 0 first in the file: north for a north-up raster)
///   x = origin_x + c * cell_x,   y = origin_y + r * cell_y   (cell_y < 0 for north-up rasters)
///
/// Samples sit at grid points (cell centres): a W x H raster spans (W-1) x (H-1) cells of the mesh.
namespace meshlod {

/// Affine (axis-aligned) georeference of a grid: where sample (0, 0) is and the step between samples.
/// Units are those of the raster (metres for a projected DEM, raster columns/rows for a plain image).
struct GeoReference {
  double origin_x = 0.0;  ///< x of sample (column 0, row 0)
  double origin_y = 0.0;  ///< y of sample (column 0, row 0)
  double cell_x = 1.0;    ///< x step from one column to the next (> 0)
  double cell_y = 1.0;    ///< y step from one row to the next (negative for a north-up raster)
  /// x, y are WGS84 longitude and latitude in degrees (a geographic raster: GDAL's spatial reference says so, or
  /// the caller declares it); false for projected and unreferenced rasters.
  bool is_geographic = false;

  [[nodiscard]] double x(double column) const { return origin_x + column * cell_x; }
  [[nodiscard]] double y(double row) const { return origin_y + row * cell_y; }
  [[nodiscard]] double column(double x_world) const { return (x_world - origin_x) / cell_x; }
  [[nodiscard]] double row(double y_world) const { return (y_world - origin_y) / cell_y; }
};

/// A W x H grid of heights. Heights are double (Height): float would hold any DEM's precision, but decoded
/// decimal heights (terrain-RGB's 0.1 m steps) then carry float rounding into every error, and a tolerance of
/// exactly 1 m is missed by 1e-6 m on samples whose true error is exactly 1 m (measured: 8 extra triangles of
/// 5,259 on the shared tile). A 16k x 16k grid needs 2 GiB.
///
/// The no-data mask is either empty (every sample valid) or holds one byte per sample, 1 for valid.
/// No-data samples keep a finite placeholder height (0) so arithmetic on them never produces NaN, but every
/// algorithm must consult is_valid(): they are holes, not height 0.
class HeightField {
 public:
  using Height = double;

  HeightField() = default;
  /// A width x height grid filled with `fill`. Throws InvalidInput if a dimension is 0 or the count overflows.
  HeightField(std::size_t width, std::size_t height, double fill = 0.0);

  [[nodiscard]] std::size_t width() const { return width_; }
  [[nodiscard]] std::size_t height() const { return height_; }
  [[nodiscard]] std::size_t size() const { return heights_.size(); }
  [[nodiscard]] bool empty() const { return heights_.empty(); }

  /// Height of sample (column x, row y). Precondition: x < width(), y < height().
  [[nodiscard]] Height at(std::size_t x, std::size_t y) const { return heights_[y * width_ + x]; }
  [[nodiscard]] Height& at(std::size_t x, std::size_t y) { return heights_[y * width_ + x]; }
  /// Row-major heights, width() * height() of them.
  [[nodiscard]] std::span<const Height> heights() const { return heights_; }
  [[nodiscard]] std::span<Height> heights() { return heights_; }

  /// True if every sample is valid (no mask).
  [[nodiscard]] bool is_complete() const { return valid_.empty(); }
  [[nodiscard]] bool is_valid(std::size_t x, std::size_t y) const {
    return valid_.empty() || valid_[y * width_ + x] != 0;
  }
  /// Marks a sample as no-data (creating the mask on first use) or valid again. Its height is set to 0 when
  /// marked invalid.
  void set_valid(std::size_t x, std::size_t y, bool is_valid_sample);
  /// The mask: empty, or one byte per sample (1 valid, 0 no-data).
  [[nodiscard]] std::span<const std::uint8_t> valid_mask() const { return valid_; }
  /// Number of no-data samples. O(size()).
  [[nodiscard]] std::size_t invalid_count() const;

  GeoReference geo;  ///< sample (column, row) -> raster units

  /// Smallest and largest valid height; {0, 0} if there is none. O(size()).
  [[nodiscard]] std::pair<Height, Height> height_range() const;

  /// A copy extended to new_width x new_height (each >= the current size) by repeating the last column and row
  /// (martini's test helper "back-fills" 512x512 tiles to 513x513 this way).
  [[nodiscard]] HeightField extended(std::size_t new_width, std::size_t new_height) const;

 private:
  std::size_t width_ = 0;
  std::size_t height_ = 0;
  std::vector<Height> heights_;
  std::vector<std::uint8_t> valid_;
};

/// How the samples of a raster file encode heights.
enum class RasterEncoding {
  automatic,  ///< from the extension: .asc -> ascii_grid; .png -> gray; anything else -> GDAL (when built with it)
  gray,       ///< 8- or 16-bit grayscale (or the first channel of a colour PNG): h = value * z_scale + z_offset
  mapbox,     ///< Mapbox terrain-RGB: h = -10000 + (R*65536 + G*256 + B) * 0.1
  terrarium,  ///< Mapzen/Tilezen Terrarium: h = R*256 + G + B/256 - 32768
  ascii_grid, ///< ESRI ASCII grid (.asc), heights as written
};

/// The lower-case name of an encoding ("gray", "mapbox", ...).
[[nodiscard]] const char* encoding_name(RasterEncoding encoding);

/// Settings of read_height_field().
struct RasterReadOptions {
  RasterEncoding encoding = RasterEncoding::automatic;
  /// Applied after decoding, to every encoding: h = decoded * z_scale + z_offset. (For gray PNGs this is the
  /// height scale and offset of the raw 0..255 or 0..65535 value.)
  double z_scale = 1.0;
  double z_offset = 0.0;
  /// Upper bound on width * height; a larger raster is rejected with IoError before its samples are allocated.
  /// The default, 2^29 samples, allows 16k x 16k grids (2 GiB of heights) with room to spare.
  std::uint64_t max_samples = std::uint64_t{1} << 29;
};

/// Reads a raster file into a height field. PNG (8/16-bit gray or RGB(A), decoded with stb_image): a sample whose
/// alpha is 0 is no-data; the georeference is the identity (x = column, y = -row, so the mesh is seen from above
/// the right way round). ESRI ASCII grid: NODATA_value samples are no-data; the georeference is taken from the
/// header (xllcorner/xllcenter, yllcorner/yllcenter, cellsize or dx/dy), row 0 being the northernmost; a sidecar
/// .prj (same name) holding a geographic coordinate system (WKT GEOGCS/GEOGCRS) sets geo.is_geographic.
/// Any other file (GeoTIFF, ...), when meshlod was built with GDAL (libgdal-dev): band 1 times the band's scale plus
/// its offset, the geotransform as georeference (sample centres), a geographic spatial reference sets
/// geo.is_geographic, the band's no-data value and NaN are no-data; a rotated geotransform is an IoError.
/// Throws IoError(path, line or byte offset, reason) for a missing file, an unknown format and any malformed
/// content (bad header, truncated data, non-numeric sample, size above max_samples). O(file size).
[[nodiscard]] HeightField read_height_field(const std::filesystem::path& path, const RasterReadOptions& options = {});

/// Like read_height_field() on bytes in memory; `encoding` must not be automatic unless the content is an ASCII
/// grid or a PNG (recognised by its magic bytes; a PNG is then read as gray). `name_for_errors` names the source
/// in IoError messages.
[[nodiscard]] HeightField read_height_field_from_memory(std::span<const std::byte> data,
                                                        const std::string& name_for_errors,
                                                        const RasterReadOptions& options = {});

/// Writes an ESRI ASCII grid (used by tests and for exporting generated fields). Throws IoError.
void write_ascii_grid(const HeightField& field, const std::filesystem::path& path);

}  // namespace meshlod
