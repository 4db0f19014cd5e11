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

// A sample whose exact error is 1 (the plane through heights 662, 743, 740 gives 716 at it, on edge a-b two thirds
// of the way, and the sample is 715; the triangle and heights of the Jacksboro DEM at 1 m, translated): the
// barycentric evaluation in double reads 1.0000000000001137 there; the maximum must read exactly 1.
TEST(TerrainError, AnErrorEqualToAnIntegerReadsExactly) {
  HeightField f(2, 4, 700.0);
  f.geo.cell_y = -1;
  f.at(0, 0) = 662.0;
  f.at(0, 3) = 743.0;
  f.at(1, 3) = 740.0;
  f.at(0, 1) = 689.0;  // on the plane
  f.at(0, 2) = 715.0;
  IndexedMesh mesh;
  mesh.positions = {{0, 0, 662}, {0, -3, 743}, {1, -3, 740}};
  mesh.add_triangle(0, 1, 2);
  const TerrainErrorReport r = measure_terrain_error(mesh, f);
  EXPECT_EQ(r.max_error, 1.0);
  EXPECT_EQ(r.worst_column, 0u);
  EXPECT_EQ(r.worst_row, 2u);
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
