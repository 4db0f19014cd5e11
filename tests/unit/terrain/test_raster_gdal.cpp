// GDAL input: GeoTIFF fixtures are generated here through GDAL's own API (nothing committed).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gdal.h>
#include <ogr_srs_api.h>

#include "meshlod/core/error.hpp"
#include "meshlod/terrain/greedy_insertion.hpp"
#include "meshlod/terrain/height_field.hpp"
#include "meshlod/terrain/terrain_error.hpp"
#include "terrain_test_support.hpp"

namespace meshlod {
namespace {

constexpr float kNoData = -32768.0f;

// Writes `f` as a Float32 GeoTIFF with geotransform `gt`, spatial reference EPSG:`epsg` (0: none) and no-data
// value kNoData for the invalid samples.
std::filesystem::path write_geotiff(const HeightField& f, const double gt[6], int epsg, const std::string& name) {
  GDALAllRegister();
  const auto path = std::filesystem::temp_directory_path() / name;
  GDALDriverH driver = GDALGetDriverByName("GTiff");
  EXPECT_NE(driver, nullptr);
  GDALDatasetH ds = GDALCreate(driver, path.c_str(), static_cast<int>(f.width()), static_cast<int>(f.height()), 1,
                               GDT_Float32, nullptr);
  EXPECT_NE(ds, nullptr);
  GDALSetGeoTransform(ds, const_cast<double*>(gt));
  if (epsg != 0) {
    OGRSpatialReferenceH srs = OSRNewSpatialReference(nullptr);
    EXPECT_EQ(OSRImportFromEPSG(srs, epsg), OGRERR_NONE);
    GDALSetSpatialRef(ds, srs);
    OSRDestroySpatialReference(srs);
  }
  GDALRasterBandH band = GDALGetRasterBand(ds, 1);
  GDALSetRasterNoDataValue(band, kNoData);
  std::vector<float> data(f.size());
  for (std::size_t y = 0; y < f.height(); ++y) {
    for (std::size_t x = 0; x < f.width(); ++x) {
      data[y * f.width() + x] = f.is_valid(x, y) ? static_cast<float>(f.at(x, y)) : kNoData;
    }
  }
  EXPECT_EQ(GDALRasterIO(band, GF_Write, 0, 0, static_cast<int>(f.width()), static_cast<int>(f.height()),
                         data.data(), static_cast<int>(f.width()), static_cast<int>(f.height()), GDT_Float32, 0, 0),
            CE_None);
  GDALClose(ds);
  return path;
}

TEST(GdalRaster, GeoTiffKeepsGeotransformSpatialReferenceAndNoData) {
  const HeightField source = terrain_test::holed_field(31);
  // UTM zone 10N, 30 m pixels, top-left pixel corner at (500000, 4200000).
  const double gt[6] = {500000.0, 30.0, 0.0, 4200000.0, 0.0, -30.0};
  const auto path = write_geotiff(source, gt, 32610, "meshlod_utm.tif");
  const HeightField f = read_height_field(path);
  std::filesystem::remove(path);
  ASSERT_EQ(f.width(), source.width());
  ASSERT_EQ(f.height(), source.height());
  EXPECT_DOUBLE_EQ(f.geo.origin_x, 500015.0);  // sample centres: half a pixel in
  EXPECT_DOUBLE_EQ(f.geo.origin_y, 4199985.0);
  EXPECT_DOUBLE_EQ(f.geo.cell_x, 30.0);
  EXPECT_DOUBLE_EQ(f.geo.cell_y, -30.0);
  EXPECT_FALSE(f.geo.is_geographic);
  EXPECT_EQ(f.invalid_count(), source.invalid_count());
  for (std::size_t y = 0; y < f.height(); ++y) {
    for (std::size_t x = 0; x < f.width(); ++x) {
      ASSERT_EQ(f.is_valid(x, y), source.is_valid(x, y));
      if (f.is_valid(x, y)) {
        ASSERT_EQ(f.at(x, y), static_cast<double>(static_cast<float>(source.at(x, y))));
      }
    }
  }
  // The mesh is in the raster's units (metres of UTM), with the holes.
  const GreedyResult r = greedy_insertion(f, {.max_error = 1.0});
  for (const Vec3& p : r.mesh.positions) {
    EXPECT_GE(p.x(), 500015.0);
    EXPECT_LE(p.x(), 500015.0 + 64 * 30.0);
    EXPECT_LE(p.y(), 4199985.0);
    EXPECT_GE(p.y(), 4199985.0 - 64 * 30.0);
  }
  EXPECT_LE(measure_terrain_error(r.mesh, f).max_error, 1.0 + 1e-9);
  (void)terrain_test::expect_holes_respected(r.mesh, f);
}

TEST(GdalRaster, GeographicSpatialReferenceAndZScale) {
  const HeightField source = terrain_test::random_field(17, 9, 4);
  const double gt[6] = {-122.5, 0.5 / 17, 0.0, 38.0, 0.0, -0.25 / 9};
  const auto path = write_geotiff(source, gt, 4326, "meshlod_wgs84.tif");
  const HeightField f = read_height_field(path, {.z_scale = 2.0, .z_offset = 10.0});
  std::filesystem::remove(path);
  EXPECT_TRUE(f.geo.is_geographic);
  EXPECT_TRUE(f.is_complete());
  EXPECT_DOUBLE_EQ(f.at(3, 5), static_cast<double>(static_cast<float>(source.at(3, 5))) * 2.0 + 10.0);
}

TEST(GdalRaster, UnreadableAndRotatedRastersGiveIoErrors) {
  const auto bad = std::filesystem::temp_directory_path() / "meshlod_not_a_raster.tif";
  std::ofstream(bad) << "this is not a GeoTIFF";
  try {
    (void)read_height_field(bad);
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("meshlod_not_a_raster.tif"), std::string::npos) << e.what();
  }
  std::filesystem::remove(bad);
  const double rotated[6] = {0.0, 1.0, 0.2, 0.0, 0.1, -1.0};
  const auto path = write_geotiff(terrain_test::random_field(5, 5, 1), rotated, 0, "meshlod_rotated.tif");
  EXPECT_THROW((void)read_height_field(path), IoError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace meshlod
