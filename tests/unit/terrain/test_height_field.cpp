#include "meshlod/terrain/height_field.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-function"
#endif
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#if __has_include(<stb/stb_image_write.h>)
#include <stb/stb_image_write.h>
#else
#include <stb_image_write.h>
#endif
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#include "terrain_test_support.hpp"

namespace meshlod {
namespace {

std::span<const std::byte> bytes_of(const std::string& s) { return std::as_bytes(std::span(s.data(), s.size())); }

HeightField parse_asc(const std::string& text, const RasterReadOptions& options = {.encoding = RasterEncoding::ascii_grid}) {
  return read_height_field_from_memory(bytes_of(text), "test.asc", options);
}

// The line the IoError names, or 0 if no IoError / no line.
std::uint64_t error_line(const std::string& text) {
  try {
    (void)parse_asc(text);
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), "test.asc");
    return e.where().line.value_or(0);
  }
  ADD_FAILURE() << "no IoError for:\n" << text;
  return 0;
}

std::string png_bytes(int w, int h, int channels, const std::vector<unsigned char>& pixels) {
  std::string out;
  stbi_write_png_to_func(
      [](void* context, void* data, int size) { static_cast<std::string*>(context)->append(static_cast<char*>(data), static_cast<std::size_t>(size)); },
      &out, w, h, channels, pixels.data(), w * channels);
  return out;
}

TEST(AsciiGrid, ReadsHeaderGeoreferenceAndNoData) {
  const HeightField f = parse_asc(
      "ncols 3\nNROWS 2\nxllcorner 100\nyllcorner 200.5\ncellsize 10\nNODATA_value -9999\n"
      "1 2 3\n4 -9999 6.5\n");
  ASSERT_EQ(f.width(), 3u);
  ASSERT_EQ(f.height(), 2u);
  EXPECT_FLOAT_EQ(f.at(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(f.at(2, 1), 6.5f);
  EXPECT_FALSE(f.is_valid(1, 1));
  EXPECT_TRUE(f.is_valid(0, 1));
  EXPECT_EQ(f.invalid_count(), 1u);
  // Sample centres: x of column 0 = 100 + 5; row 0 is the north row: y = 200.5 + 5 + 10.
  EXPECT_DOUBLE_EQ(f.geo.x(0), 105.0);
  EXPECT_DOUBLE_EQ(f.geo.y(0), 215.5);
  EXPECT_DOUBLE_EQ(f.geo.y(1), 205.5);
  EXPECT_DOUBLE_EQ(f.geo.x(2), 125.0);
}

TEST(AsciiGrid, CenterVariantsScaleAndLineBreaksAnywhere) {
  const HeightField f = parse_asc("ncols 2\nnrows 2\nxllcenter 0\nyllcenter 0\ndx 2\ndy 3\n1\n2 3\n\n4\r\n",
                                  {.encoding = RasterEncoding::ascii_grid, .z_scale = 2.0, .z_offset = 1.0});
  EXPECT_FLOAT_EQ(f.at(1, 1), 9.0f);
  EXPECT_DOUBLE_EQ(f.geo.y(1), 0.0);
  EXPECT_DOUBLE_EQ(f.geo.y(0), 3.0);
  EXPECT_DOUBLE_EQ(f.geo.x(1), 2.0);
}

TEST(AsciiGrid, MalformedInputNamesTheLine) {
  const std::string header = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n";
  EXPECT_EQ(error_line("nrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3 4\n"), 5u);  // no ncols
  EXPECT_EQ(error_line(header + "1 2\n3 x\n"), 7u);                                     // not a number
  EXPECT_EQ(error_line(header + "1 2\n3\n"), 8u);                                       // truncated (end of file)
  EXPECT_EQ(error_line(header + "1 2\n3 4\n5\n"), 8u);                                  // trailing data
  EXPECT_EQ(error_line("ncols 2\nncols 2\n"), 2u);                                     // duplicate key
  EXPECT_EQ(error_line("ncols -2\n"), 1u);                                              // bad count
  EXPECT_EQ(error_line("ncols 2.5\n"), 1u);
  EXPECT_EQ(error_line("ncols\n2\n"), 1u);                                              // value on the next line
  EXPECT_EQ(error_line("bogus 1\n"), 1u);
  EXPECT_EQ(error_line("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize -1\n1 2 3 4\n"), 6u);
  EXPECT_EQ(error_line(header + "1 2\n3 nan\n"), 7u);
  EXPECT_EQ(error_line(header + "1 2\n3 1e999\n"), 7u);
  // A header promising far more samples than the file holds is rejected before allocating.
  EXPECT_GT(error_line("ncols 100000\nnrows 100000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n"), 0u);
  EXPECT_GT(error_line("ncols 1000000000000\nnrows 1000000000000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n"), 0u);
  EXPECT_THROW((void)read_height_field_from_memory({}, "empty.asc", {.encoding = RasterEncoding::ascii_grid}), IoError);
  EXPECT_THROW((void)read_height_field("/nonexistent/dir/x.asc"), IoError);
}

TEST(AsciiGrid, RoundTripThroughWriter) {
  HeightField f = terrain_test::random_field(7, 5, 3);
  f.geo = {.origin_x = 1000, .origin_y = 2000, .cell_x = 30, .cell_y = -30};
  f.set_valid(3, 2, false);
  const auto path = std::filesystem::temp_directory_path() / "meshlod_terrain_roundtrip.asc";
  write_ascii_grid(f, path);
  const HeightField g = read_height_field(path);
  ASSERT_EQ(g.width(), 7u);
  ASSERT_EQ(g.height(), 5u);
  for (std::size_t y = 0; y < 5; ++y) {
    for (std::size_t x = 0; x < 7; ++x) {
      EXPECT_EQ(g.is_valid(x, y), f.is_valid(x, y));
      if (f.is_valid(x, y)) {
        EXPECT_FLOAT_EQ(g.at(x, y), f.at(x, y));
      }
    }
  }
  EXPECT_DOUBLE_EQ(g.geo.x(3), f.geo.x(3));
  EXPECT_DOUBLE_EQ(g.geo.y(4), f.geo.y(4));
  std::filesystem::remove(path);
}

TEST(AsciiGrid, SidecarPrjSaysWhetherTheGridIsLonLat) {
  const auto dir = std::filesystem::temp_directory_path() / "meshlod_terrain_prj";
  std::filesystem::create_directories(dir);
  const auto grid = dir / "dem.asc";
  std::ofstream(grid) << "ncols 2\nnrows 2\nxllcorner -84.4\nyllcorner 36.2\ncellsize 0.001\n1 2\n3 4\n";
  EXPECT_FALSE(read_height_field(grid).geo.is_geographic);  // no sidecar
  const std::pair<const char*, bool> cases[] = {
      {"GEOGCS[\"GCS_WGS_1984\",DATUM[\"D_WGS_1984\",SPHEROID[\"WGS_1984\",6378137.0,298.257223563]]]", true},
      {"\xEF\xBB\xBF  geogcrs[\"WGS 84\",DATUM[\"World Geodetic System 1984\"]]", true},
      {"PROJCS[\"WGS_1984_UTM_Zone_16N\",GEOGCS[\"GCS_WGS_1984\"]]", false},
      {"", false}};
  for (const auto& [wkt, geographic] : cases) {
    std::ofstream(dir / "dem.prj") << wkt;
    EXPECT_EQ(read_height_field(grid).geo.is_geographic, geographic) << wkt;
  }
  std::filesystem::remove_all(dir);
}

TEST(PngRaster, GrayScaleOffsetAndAlphaNoData) {
  std::vector<unsigned char> pixels = {0, 255, 10, 255, 20, 0, 30, 255};  // gray + alpha, 2 x 2
  const std::string png = png_bytes(2, 2, 2, pixels);
  const HeightField f = read_height_field_from_memory(bytes_of(png), "g.png", {.encoding = RasterEncoding::gray, .z_scale = 0.5, .z_offset = 100});
  ASSERT_EQ(f.width(), 2u);
  EXPECT_FLOAT_EQ(f.at(0, 0), 100.0f);
  EXPECT_FLOAT_EQ(f.at(1, 0), 105.0f);
  EXPECT_FALSE(f.is_valid(0, 1));
  EXPECT_FLOAT_EQ(f.at(1, 1), 115.0f);
  EXPECT_DOUBLE_EQ(f.geo.cell_y, -1.0);
}

TEST(PngRaster, MapboxAndTerrariumDecoding) {
  // Mapbox: -10000 + (R*65536 + G*256 + B) * 0.1; Terrarium: R*256 + G + B/256 - 32768.
  const std::vector<unsigned char> rgb = {1, 134, 160, 128, 0, 64};
  const std::string png = png_bytes(2, 1, 3, rgb);
  const HeightField m = read_height_field_from_memory(bytes_of(png), "m.png", {.encoding = RasterEncoding::mapbox});
  EXPECT_NEAR(m.at(0, 0), -10000 + (1 * 65536 + 134 * 256 + 160) * 0.1, 1e-3);
  const HeightField t = read_height_field_from_memory(bytes_of(png), "t.png", {.encoding = RasterEncoding::terrarium});
  EXPECT_NEAR(t.at(1, 0), 128 * 256 + 0 + 64 / 256.0 - 32768, 1e-4);
  const std::string gray = png_bytes(2, 1, 1, {1, 2});
  EXPECT_THROW((void)read_height_field_from_memory(bytes_of(gray), "g.png", {.encoding = RasterEncoding::mapbox}), IoError);
}

TEST(PngRaster, MalformedFilesGiveIoError) {
  const std::string png = png_bytes(4, 4, 1, std::vector<unsigned char>(16, 7));
  const RasterReadOptions gray{.encoding = RasterEncoding::gray};
  EXPECT_THROW((void)read_height_field_from_memory(bytes_of(png.substr(0, 40)), "cut.png", gray), IoError);
  std::string bad_sig = png;
  bad_sig[1] = 'Q';
  EXPECT_THROW((void)read_height_field_from_memory(bytes_of(bad_sig), "sig.png", gray), IoError);
  std::string corrupt = png;
  for (std::size_t i = 45; i < corrupt.size() - 12; ++i) corrupt[i] = static_cast<char>(0xA5);
  EXPECT_THROW((void)read_height_field_from_memory(bytes_of(corrupt), "corrupt.png", gray), IoError);
  // A header declaring more samples than allowed is rejected before decoding.
  RasterReadOptions small = gray;
  small.max_samples = 15;
  EXPECT_THROW((void)read_height_field_from_memory(bytes_of(png), "big.png", small), IoError);
  EXPECT_THROW((void)read_height_field_from_memory(bytes_of(std::string("\x89PNG\r\n\x1a\n", 8)), "empty.png", gray), IoError);
}

TEST(PngRaster, RealTerrainRgbTile) {
  const auto tile = terrain_test::real_tile();
  if (!tile) GTEST_SKIP() << "shared terrain tile not found at " << terrain_test::tile_path();
  EXPECT_EQ(tile->width(), 512u);
  EXPECT_EQ(tile->height(), 512u);
  const auto [lo, hi] = tile->height_range();
  EXPECT_GT(lo, 10.0f);
  EXPECT_LT(lo, 30.0f);
  EXPECT_GT(hi, 240.0f);
  EXPECT_LT(hi, 260.0f);
  const HeightField ext = tile->extended(513, 513);
  EXPECT_EQ(ext.at(512, 512), tile->at(511, 511));
  EXPECT_EQ(ext.at(512, 3), tile->at(511, 3));
}

}  // namespace
}  // namespace meshlod
