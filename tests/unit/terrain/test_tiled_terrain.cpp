#include "meshlod/terrain/tiled_terrain.hpp"

#include <cmath>
#include <map>
#include <set>
#include <utility>

#include <gtest/gtest.h>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/terrain/terrain_error.hpp"
#include "terrain_test_support.hpp"

namespace meshlod {
namespace {

using GridPoint = std::pair<long, long>;  // column, row

GridPoint grid_point(const Vec3& p, const HeightField& f) {
  return {std::lround(f.geo.column(p.x())), std::lround(f.geo.row(p.y()))};
}

// Edges used by one face only, as grid points.
std::vector<std::pair<GridPoint, GridPoint>> boundary_edges(const IndexedMesh& mesh, const HeightField& f) {
  std::map<std::pair<Index, Index>, int> uses;
  for (std::size_t t = 0; t < mesh.face_count(); ++t) {
    const auto tri = mesh.triangle(t);
    for (int i = 0; i < 3; ++i) ++uses[std::minmax(tri[i], tri[(i + 1) % 3])];
  }
  std::vector<std::pair<GridPoint, GridPoint>> result;
  for (const auto& [e, n] : uses) {
    if (n == 1) result.emplace_back(grid_point(mesh.positions[e.first], f), grid_point(mesh.positions[e.second], f));
  }
  return result;
}

bool on_outline(const GridPoint& a, const GridPoint& b, const HeightField& f) {
  const long xmax = static_cast<long>(f.width()) - 1, ymax = static_cast<long>(f.height()) - 1;
  return (a.first == b.first && (a.first == 0 || a.first == xmax)) ||
         (a.second == b.second && (a.second == 0 || a.second == ymax));
}

// One conforming mesh of the whole field: manifold, oriented, one component, a disk whose only boundary is the
// raster's outline (a crack or T-junction between tiles would leave boundary edges inside), within the tolerance.
void expect_seamless(const TiledTerrainResult& r, const HeightField& f, double tolerance) {
  ASSERT_NO_THROW(check_consistent(r.mesh));
  const MeshInfo info = mesh_info(r.mesh);
  EXPECT_TRUE(info.manifold);
  EXPECT_TRUE(info.oriented);
  EXPECT_EQ(info.components, 1u);
  EXPECT_EQ(info.boundary_loops, 1u);
  EXPECT_EQ(info.euler_characteristic, 1);
  EXPECT_EQ(info.degenerate_faces, 0u);
  EXPECT_EQ(info.unreferenced_vertices, 0u);
  for (const auto& [a, b] : boundary_edges(r.mesh, f)) {
    EXPECT_TRUE(on_outline(a, b, f)) << "boundary edge inside: (" << a.first << ", " << a.second << ") - ("
                                     << b.first << ", " << b.second << ")";
  }
  const TerrainErrorReport report = measure_terrain_error(r.mesh, f);
  EXPECT_EQ(report.uncovered_samples, 0u);
  EXPECT_LE(report.max_error, tolerance + 1e-9) << "at " << report.worst_column << ", " << report.worst_row;
  EXPECT_LE(r.bound, tolerance);
  EXPECT_LE(report.max_error, r.bound + 1e-9);
}

TEST(TiledTerrain, GreedyTilesWeldIntoOneMeshWithinTheTolerance) {
  for (unsigned seed : {1u, 2u}) {
    HeightField f = terrain_test::random_field(300, 200, seed, 3.0);
    f.geo = {1000.0, 5000.0, 2.0, -2.0, false};  // north-up: the tiles' grid orientation is flipped in world units
    for (double tolerance : {0.5, 2.0}) {
      SCOPED_TRACE(testing::Message() << "seed " << seed << " tolerance " << tolerance);
      const TiledTerrainResult r = tiled_triangulate(f, {TerrainMethod::delaunay, tolerance, 64, 0});
      EXPECT_EQ(r.tiles_x, 5u);  // 299 cells: 4 of 64 and one of 43
      EXPECT_EQ(r.tiles_y, 4u);  // 199 cells: 3 of 64 and one of 7
      expect_seamless(r, f, tolerance);
      double area = 0;
      for (std::size_t t = 0; t < r.mesh.face_count(); ++t) {
        const auto tri = r.mesh.triangle(t);
        const Vec3 &a = r.mesh.positions[tri[0]], &b = r.mesh.positions[tri[1]], &c = r.mesh.positions[tri[2]];
        const double z = (b - a).cross(c - a).z();
        EXPECT_GT(z, 0.0) << "face " << t << " is not counter-clockwise seen from above";
        area += 0.5 * z;
      }
      EXPECT_NEAR(area, 299.0 * 199.0 * 4.0, 1e-6);
    }
  }
}

// The grid points of the mesh on column x (or row y when `row`).
std::set<long> vertices_on_line(const IndexedMesh& mesh, const HeightField& f, long line, bool row) {
  std::set<long> result;
  for (const Vec3& p : mesh.positions) {
    const GridPoint g = grid_point(p, f);
    if ((row ? g.second : g.first) == line) result.insert(row ? g.first : g.second);
  }
  return result;
}

TEST(TiledTerrain, GreedyBorderVerticesDependOnTheBorderSamplesAlone) {
  const HeightField f = terrain_test::random_field(300, 200, 3, 3.0);
  HeightField bumped = f;
  for (std::size_t y = 1; y < 64; ++y) {
    for (std::size_t x = 1; x < 64; ++x) bumped.at(x, y) += 40.0 * std::sin(0.3 * static_cast<double>(x * y));
  }
  const TiledTerrainResult a = tiled_triangulate(f, {TerrainMethod::delaunay, 1.0, 64, 0});
  const TiledTerrainResult b = tiled_triangulate(bumped, {TerrainMethod::delaunay, 1.0, 64, 0});
  EXPECT_GT(b.mesh.vertex_count(), a.mesh.vertex_count());  // the bump did change the tile's inside
  EXPECT_EQ(vertices_on_line(a.mesh, f, 64, false), vertices_on_line(b.mesh, f, 64, false));
  EXPECT_EQ(vertices_on_line(a.mesh, f, 64, true), vertices_on_line(b.mesh, f, 64, true));
  EXPECT_GT(vertices_on_line(a.mesh, f, 64, false).size(), 2u);
  expect_seamless(b, bumped, 1.0);
}

TEST(TiledTerrain, OutputDoesNotDependOnTheThreadCount) {
  const HeightField f = terrain_test::random_field(300, 200, 4, 3.0);
  for (TerrainMethod method : {TerrainMethod::delaunay, TerrainMethod::quadtree}) {
    const HeightField g = method == TerrainMethod::quadtree ? f.extended(513, 257) : f;
    const TiledTerrainResult one = tiled_triangulate(g, {method, 1.0, 64, 1});
    const TiledTerrainResult two = tiled_triangulate(g, {method, 1.0, 64, 2});
    EXPECT_EQ(one.mesh.indices, two.mesh.indices);
    EXPECT_EQ(one.mesh.positions, two.mesh.positions);
    EXPECT_EQ(one.bound, two.bound);
  }
}

TEST(TiledTerrain, QuadtreeTilesAgreeOnTheirBorders) {
  for (unsigned seed : {5u, 6u}) {
    const HeightField f = terrain_test::random_field(257, 129, seed, 3.0);  // 4 x 2 tiles of 64 cells
    for (double tolerance : {0.5, 2.0}) {
      SCOPED_TRACE(testing::Message() << "seed " << seed << " tolerance " << tolerance);
      const TiledTerrainResult r = tiled_triangulate(f, {TerrainMethod::quadtree, tolerance, 64, 0});
      EXPECT_EQ(r.tiles_x * r.tiles_y, 8u);
      // At 0.5 every triangle splits to the finest level at once; at 2 some border midpoint splits on one side only
      // at first, so the exchange itself is exercised.
      if (tolerance == 2.0) {
        EXPECT_GE(r.rounds, 2u);
      }
      expect_seamless(r, f, tolerance);
    }
  }
}

TEST(TiledTerrain, NoDataStaysAHoleAcrossTileBorders) {
  for (TerrainMethod method : {TerrainMethod::delaunay, TerrainMethod::quadtree}) {
    const HeightField f = terrain_test::holed_field(7);  // 65 x 65, hole at (30, 36) across the tiles at 32
    const TiledTerrainResult r = tiled_triangulate(f, {method, 1.0, 16, 0});
    ASSERT_NO_THROW(check_consistent(r.mesh));
    EXPECT_TRUE(mesh_info(r.mesh).manifold);
    terrain_test::expect_holes_respected(r.mesh, f);
    EXPECT_LE(measure_terrain_error(r.mesh, f).max_error, 1.0 + 1e-9);
    // Every boundary edge is on the outline or beside no-data: none is a crack between tiles.
    auto beside_nodata = [&](const GridPoint& p) {
      for (long y = p.second - 1; y <= p.second + 1; ++y) {
        for (long x = p.first - 1; x <= p.first + 1; ++x) {
          if (x >= 0 && y >= 0 && x < 65 && y < 65 && !f.is_valid(static_cast<std::size_t>(x), static_cast<std::size_t>(y))) {
            return true;
          }
        }
      }
      return false;
    };
    for (const auto& [a, b] : boundary_edges(r.mesh, f)) {
      EXPECT_TRUE(on_outline(a, b, f) || (beside_nodata(a) && beside_nodata(b)))
          << "crack at (" << a.first << ", " << a.second << ") - (" << b.first << ", " << b.second << ")";
    }
  }
}

TEST(TiledTerrain, RefusesWhatItCannotTile) {
  const HeightField f = terrain_test::random_field(300, 200, 8, 1.0);
  EXPECT_THROW((void)tiled_triangulate(f, {TerrainMethod::delaunay, 1.0, 1, 0}), InvalidInput);
  EXPECT_THROW((void)tiled_triangulate(f, {TerrainMethod::delaunay, -1.0, 64, 0}), InvalidInput);
  EXPECT_THROW((void)tiled_triangulate(f, {TerrainMethod::quadtree, 1.0, 64, 0}), InvalidInput);  // 299 cells
  EXPECT_THROW((void)tiled_triangulate(f.extended(513, 257), {TerrainMethod::quadtree, 1.0, 48, 0}), InvalidInput);
}

}  // namespace
}  // namespace meshlod
