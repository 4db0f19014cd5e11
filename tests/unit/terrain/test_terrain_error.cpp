#include "meshlod/terrain/terrain_error.hpp"

#include <gtest/gtest.h>

#include "terrain_test_support.hpp"

namespace meshlod {
namespace {

// Two triangles over a 3 x 3 grid whose centre sample is raised: the verifier must find exactly that sample.
TEST(TerrainError, FindsTheWorstSampleAndRms) {
  HeightField f(3, 3, 10.0f);
  f.at(1, 1) = 13.0f;
  f.at(2, 0) = 11.0f;
  IndexedMesh mesh;
  mesh.positions = {{0, 0, 10}, {2, 0, 10}, {2, -2, 10}, {0, -2, 10}};
  mesh.add_triangle(0, 3, 2);
  mesh.add_triangle(0, 2, 1);
  f.geo.cell_y = -1;
  const TerrainErrorReport r = measure_terrain_error(mesh, f);
  EXPECT_DOUBLE_EQ(r.max_error, 3.0);
  EXPECT_EQ(r.worst_column, 1u);
  EXPECT_EQ(r.worst_row, 1u);
  EXPECT_EQ(r.covered_samples, 9u);
  EXPECT_EQ(r.uncovered_samples, 0u);
  EXPECT_NEAR(r.rms_error, std::sqrt((9.0 + 1.0) / 9.0), 1e-6);
}

TEST(TerrainError, CountsUncoveredAndNoData) {
  HeightField f(4, 4, 1.0f);
  f.geo.cell_y = -1;
  f.set_valid(0, 0, false);
  IndexedMesh mesh;  // one triangle over the lower-left half (rows are y = -row)
  mesh.positions = {{0, 0, 1}, {0, -3, 1}, {3, -3, 1}};
  mesh.add_triangle(0, 1, 2);
  const TerrainErrorReport r = measure_terrain_error(mesh, HeightField(f));
  EXPECT_EQ(r.nodata_samples, 1u);
  EXPECT_EQ(r.covered_samples, 9u);  // 10 samples on or below the diagonal, minus the no-data one
  EXPECT_EQ(r.uncovered_samples, 6u);
  EXPECT_DOUBLE_EQ(r.max_error, 0.0);
}

}  // namespace
}  // namespace meshlod
