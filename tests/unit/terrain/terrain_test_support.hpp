#pragma once

// Height fields for the terrain tests: smooth random relief with noise, and the shared real tile.
#include <cmath>
#include <filesystem>
#include <optional>
#include <random>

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

inline std::filesystem::path tile_path() {
  return std::filesystem::path(MESHLOD_TERRAIN_DATA_DIR) / "bayhills-14-2625-6369.png";
}

/// The shared 512 x 512 terrain-RGB tile, or nothing when the data directory is absent.
inline std::optional<HeightField> real_tile() {
  if (!std::filesystem::exists(tile_path())) return std::nullopt;
  return read_height_field(tile_path(), {.encoding = RasterEncoding::mapbox});
}

}  // namespace meshlod::terrain_test
