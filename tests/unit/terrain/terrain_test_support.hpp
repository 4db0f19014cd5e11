#pragma once

// Height fields for the terrain tests: smooth random relief with noise, and the shared real tile.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>
#include <filesystem>
#include <optional>
#include <random>

#include <gtest/gtest.h>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/terrain/height_field.hpp"

namespace meshlod::terrain_test {

/// A w x h field of a few random sine waves plus white noise of amplitude `noise` (height units ~ 0..100).
inline HeightField random_field(std::size_t w, std::size_t h, unsigned seed, double noise = 1.0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  HeightField f(w, h);
  double fx[4], fy[4], ph[4], am[4];
  for (int k = 0; k < 4; ++k) {
    fx[k] = u(rng) * 0.2;
    fy[k] = u(rng) * 0.2;
    ph[k] = u(rng) * 6.28;
    am[k] = 5 + 20 * u(rng);
  }
  for (std::size_t y = 0; y < h; ++y) {
    for (std::size_t x = 0; x < w; ++x) {
      double z = 50;
      for (int k = 0; k < 4; ++k) z += am[k] * std::sin(fx[k] * static_cast<double>(x) + fy[k] * static_cast<double>(y) + ph[k]);
      f.at(x, y) = z + noise * (u(rng) - 0.5);
    }
  }
  return f;
}

/// A 65 x 65 random field read back from an ESRI ASCII grid whose NODATA_value marks a 3-sample border ring and
/// a disk-shaped hole (radius 7 around column 30, row 36): the no-data path of a real file.
inline HeightField holed_field(unsigned seed) {
  HeightField f = random_field(65, 65, seed, 1.0);
  for (std::size_t y = 0; y < 65; ++y) {
    for (std::size_t x = 0; x < 65; ++x) {
      const double dx = static_cast<double>(x) - 30.0, dy = static_cast<double>(y) - 36.0;
      if (x < 3 || y < 3 || x > 61 || y > 61 || dx * dx + dy * dy <= 49.0) f.set_valid(x, y, false);
    }
  }
  const auto path = std::filesystem::temp_directory_path() / ("meshlod_holed_" + std::to_string(seed) + ".asc");
  write_ascii_grid(f, path);
  HeightField read = read_height_field(path);
  std::filesystem::remove(path);
  return read;
}

/// Checks a mesh of a field with no-data: every vertex is a valid sample (so never a no-data placeholder), no
/// triangle holds a no-data sample inside, on an edge or at a corner, and returns how many valid samples the mesh
/// leaves uncovered.
inline std::size_t expect_holes_respected(const IndexedMesh& mesh, const HeightField& f) {
  const GeoReference& g = f.geo;
  auto grid = [&](const Vec3& p) { return Vec2(g.column(p.x()), g.row(p.y())); };
  for (const Vec3& p : mesh.positions) {
    const Vec2 q = grid(p);
    const auto c = static_cast<std::size_t>(std::lround(q.x())), r = static_cast<std::size_t>(std::lround(q.y()));
    EXPECT_TRUE(f.is_valid(c, r)) << "vertex at no-data sample " << c << ", " << r;
    EXPECT_EQ(p.z(), f.at(c, r));
  }
  std::vector<std::uint8_t> covered(f.size(), 0);
  for (std::size_t t = 0; t < mesh.face_count(); ++t) {
    const auto tri = mesh.triangle(t);
    const Vec2 a = grid(mesh.positions[tri[0]]), b = grid(mesh.positions[tri[1]]), c = grid(mesh.positions[tri[2]]);
    auto cross = [](const Vec2& o, const Vec2& p, const Vec2& q) { return (p - o).x() * (q - o).y() - (p - o).y() * (q - o).x(); };
    const double area = cross(a, b, c);
    const Vec2 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    for (auto y = static_cast<std::size_t>(std::max(0.0, std::ceil(lo.y() - 1e-6))); y < f.height() && y <= hi.y() + 1e-6; ++y) {
      for (auto x = static_cast<std::size_t>(std::max(0.0, std::ceil(lo.x() - 1e-6))); x < f.width() && x <= hi.x() + 1e-6; ++x) {
        const Vec2 p(static_cast<double>(x), static_cast<double>(y));
        const double l0 = cross(b, c, p) / area, l1 = cross(c, a, p) / area, l2 = cross(a, b, p) / area;
        if (l0 < -1e-9 || l1 < -1e-9 || l2 < -1e-9) continue;
        EXPECT_TRUE(f.is_valid(x, y)) << "triangle " << t << " holds no-data sample " << x << ", " << y;
        covered[y * f.width() + x] = 1;
      }
    }
  }
  std::size_t uncovered = 0;
  for (std::size_t i = 0; i < f.size(); ++i) uncovered += f.is_valid(i % f.width(), i / f.width()) && !covered[i];
  return uncovered;
}

/// Valid samples with a no-data sample among their 8 neighbours.
inline std::size_t nodata_border_samples(const HeightField& f) {
  std::size_t n = 0;
  for (std::size_t y = 0; y < f.height(); ++y) {
    for (std::size_t x = 0; x < f.width(); ++x) {
      if (!f.is_valid(x, y)) continue;
      bool beside = false;
      for (std::size_t yy = y ? y - 1 : 0; yy <= std::min(y + 1, f.height() - 1); ++yy) {
        for (std::size_t xx = x ? x - 1 : 0; xx <= std::min(x + 1, f.width() - 1); ++xx) beside = beside || !f.is_valid(xx, yy);
      }
      n += beside;
    }
  }
  return n;
}

/// The USGS Jacksboro fault DEM that scripts/fetch-data.sh converts into $MESHLOD_DATA_CACHE/terrain/ (403 x 344,
/// WGS84 degrees), or nothing when MESHLOD_DATA_CACHE is unset or the file is absent.
inline std::optional<HeightField> jacksboro_dem() {
  const char* cache = std::getenv("MESHLOD_DATA_CACHE");
  if (cache == nullptr) return std::nullopt;
  const auto path = std::filesystem::path(cache) / "terrain" / "jacksboro_fault_dem.asc";
  if (!std::filesystem::exists(path)) return std::nullopt;
  HeightField f = read_height_field(path);
  f.geo.is_geographic = true;
  return f;
}

inline std::filesystem::path tile_path() {
  return std::filesystem::path(MESHLOD_TERRAIN_DATA_DIR) / "bayhills-14-2625-6369.png";
}

/// The shared 512 x 512 terrain-RGB tile, or nothing when the data directory is absent.
inline std::optional<HeightField> real_tile() {
  if (!std::filesystem::exists(tile_path())) return std::nullopt;
  return read_height_field(tile_path(), {.encoding = RasterEncoding::mapbox});
}

}  // namespace meshlod::terrain_test
