#pragma once

#include <string>
#include <vector>

#include "meshlod/core/generators.hpp"
#include "meshlod/geometry/subdivision.hpp"

namespace meshlod::test {

/// A mesh for the MAPS tests and the feature angle to use on it (0: none).
struct MapsMesh {
  std::string name;
  IndexedMesh mesh;
  double feature_angle = 0;
};

/// A smooth 3-holed torus: the voxel plate with three holes (136 triangles), √3-subdivided `iterations` times
/// (136 · 3^iterations triangles; 4 iterations give 11,016, the size class of the paper's 11,776).
inline IndexedMesh smooth_three_holed_torus(int iterations) {
  IndexedMesh mesh = generate::holed_plate(3);
  geometry::subdivide(mesh, {.scheme = geometry::SubdivisionScheme::sqrt3, .iterations = iterations});
  return mesh;
}

/// Small closed and bounded manifolds of genus 0, 1 and 3, one with sharp features.
inline std::vector<MapsMesh> maps_suite() {
  return {
      {"icosphere", generate::icosphere(3)},
      {"torus", generate::torus(32, 12)},
      {"three_holed_torus", smooth_three_holed_torus(2)},
      {"grid", generate::grid(16, 12)},
      {"cube", generate::cube(6), 45.0},
  };
}

}  // namespace meshlod::test
