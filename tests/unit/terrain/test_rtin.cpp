#include "meshlod/terrain/rtin.hpp"

#include <map>
#include <set>

#include <gtest/gtest.h>

#include "meshlod/terrain/terrain_error.hpp"
#include "terrain_test_support.hpp"

namespace meshlod {
namespace {

// Crack-free: no vertex of the mesh lies strictly inside an edge of another triangle (no T-junction), every
// edge has one or two triangles, and the triangles tile the square exactly.
void expect_conforming(const IndexedMesh& mesh, const HeightField& f) {
  std::set<std::pair<long, long>> vertices;
  auto key = [&](const Vec3& p) { return std::pair<long, long>(std::lround(f.geo.column(p.x())), std::lround(f.geo.row(p.y()))); };
  for (const Vec3& p : mesh.positions) vertices.insert(key(p));
  std::map<std::pair<Index, Index>, int> edges;
  double area = 0;
  for (std::size_t t = 0; t < mesh.face_count(); ++t) {
    const auto tri = mesh.triangle(t);
    const Vec3 &a = mesh.positions[tri[0]], &b = mesh.positions[tri[1]], &c = mesh.positions[tri[2]];
    const double z = (b - a).cross(c - a).z();
    EXPECT_GT(z, 0) << "face " << t;
    area += 0.5 * z;
    for (int i = 0; i < 3; ++i) {
      const Index u = tri[i], v = tri[(i + 1) % 3];
      ++edges[{std::min(u, v), std::max(u, v)}];
      const auto [x0, y0] = key(mesh.positions[u]);
      const auto [x1, y1] = key(mesh.positions[v]);
      const long steps = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
      for (long s = 1; s < steps; ++s) {
        EXPECT_FALSE(vertices.count({x0 + (x1 - x0) / steps * s, y0 + (y1 - y0) / steps * s}))
            << "T-junction on edge of face " << t;
      }
    }
  }
  for (const auto& [edge, count] : edges) EXPECT_LE(count, 2);
  const double expected = static_cast<double>((f.width() - 1) * (f.height() - 1));
  EXPECT_NEAR(area, expected, 1e-9 * expected);
}

TEST(Rtin, TrueBoundOnRandomFields) {
  unsigned seed = 100;
  for (std::size_t n : {3u, 5u, 17u, 65u, 129u}) {
    const HeightField f = terrain_test::random_field(n, n, seed++, 4.0);
    const RtinModel model(f);
    for (double tol : {0.0, 0.3, 1.0, 3.0, 10.0, 50.0}) {
      double bound = -1;
      const IndexedMesh mesh = model.extract(tol, &bound);
      SCOPED_TRACE(testing::Message() << n << " tol " << tol);
      ASSERT_NO_THROW(check_consistent(mesh));
      const TerrainErrorReport report = measure_terrain_error(mesh, f);
      EXPECT_EQ(report.uncovered_samples, 0u);
      EXPECT_LE(report.max_error, tol + 1e-9);
      EXPECT_LE(report.max_error, bound + 1e-6);
      EXPECT_LE(bound, tol);
      EXPECT_EQ(model.count_faces(tol), mesh.face_count());
      expect_conforming(mesh, f);
    }
  }
}

TEST(Rtin, NoDataHoleAndBorderAreHolesInTheMesh) {
  const HeightField f = terrain_test::holed_field(29);
  const RtinModel model(f);
  for (double tolerance : {0.5, 2.0}) {
    double bound = 0.0;
    const IndexedMesh mesh = model.extract(tolerance, &bound);
    const TerrainErrorReport report = measure_terrain_error(mesh, f);
    EXPECT_LE(report.max_error, tolerance + 1e-9);
    EXPECT_LE(bound, tolerance);
    const std::size_t uncovered = terrain_test::expect_holes_respected(mesh, f);
    EXPECT_EQ(uncovered, report.uncovered_samples);
    // Split to the finest level at the border: a valid sample is lost only if every half-cell around it has a
    // no-data corner, i.e. some 8-neighbour is no-data.
    EXPECT_LE(uncovered, terrain_test::nodata_border_samples(f));
  }
}

// The one-tolerance model skips scans only where bounds decide the split the same way, so its mesh is the exact
// model's, triangle for triangle, and its bound is still a bound.
TEST(Rtin, OneToleranceModelGivesTheExactModelsMesh) {
  unsigned seed = 200;
  std::vector<HeightField> fields;
  for (std::size_t n : {3u, 5u, 17u, 65u, 129u}) fields.push_back(terrain_test::random_field(n, n, seed++, 4.0));
  fields.push_back(terrain_test::holed_field(31));
  HeightField smooth = terrain_test::random_field(129, 129, seed++, 0.0);  // where the upper bound decides most
  fields.push_back(smooth);
  for (const HeightField& f : fields) {
    const RtinModel exact(f);
    for (double tol : {0.0, 0.3, 1.0, 3.0, 10.0, 50.0}) {
      SCOPED_TRACE(testing::Message() << f.width() << " tol " << tol);
      const RtinModel fast(f, RtinBorderErrors{}, tol);
      double bound = -1.0;
      const IndexedMesh mesh = fast.extract(tol, &bound);
      const IndexedMesh expected = exact.extract(tol);
      EXPECT_EQ(mesh.indices, expected.indices);
      EXPECT_EQ(mesh.positions, expected.positions);
      EXPECT_LE(bound, tol);
      EXPECT_LE(measure_terrain_error(mesh, f).max_error, bound + 1e-9);
      EXPECT_THROW((void)fast.extract(tol + 1.0), InvalidInput);
    }
  }
}

TEST(Rtin, RejectsOtherGridSizes) {
  EXPECT_THROW(RtinModel(HeightField(10, 10)), InvalidInput);
  EXPECT_THROW(RtinModel(HeightField(17, 33)), InvalidInput);
}

TEST(Rtin, RealTileNeverAboveTheBound) {
  const auto tile = terrain_test::real_tile();
  if (!tile) GTEST_SKIP() << "shared terrain tile not found";
  const HeightField f = tile->extended(513, 513);
  const RtinModel model(f);
  // martini needs 14,122 / 1,974 / 343 triangles for these verified bounds.
  for (const auto& [tol, martini] : {std::pair{1.0, 14122u}, {5.0, 1974u}, {20.0, 343u}}) {
    const IndexedMesh mesh = model.extract(tol);
    const TerrainErrorReport report = measure_terrain_error(mesh, f);
    EXPECT_LE(report.max_error, tol + 1e-9);
    EXPECT_EQ(report.uncovered_samples, 0u);
    EXPECT_LE(mesh.face_count(), martini) << "tolerance " << tol;
    expect_conforming(mesh, f);
  }
}

}  // namespace
}  // namespace meshlod
