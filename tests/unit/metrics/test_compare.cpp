#include "meshlod/metrics/compare.hpp"

#include <gtest/gtest.h>

#include "meshlod/core/error.hpp"
#include "skip_under_sanitizers.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

IndexedMesh translated(IndexedMesh mesh, const Vec3& by) {
  for (Vec3& p : mesh.positions) p += by;
  return mesh;
}

void expect_one_sided(const OneSidedDistance& d, double value, double tol) {
  EXPECT_NEAR(d.max, value, tol);
  EXPECT_NEAR(d.mean, value, tol);
  EXPECT_NEAR(d.rms, value, tol);
}

TEST(Compare, PlaneAgainstItsOffsetIsTheOffsetBothWays) {
  const IndexedMesh a = generate::grid(12, 9, 2.0, 1.5);
  const double d = 0.037;
  const IndexedMesh b = translated(generate::grid(5, 7, 2.0, 1.5), Vec3(0, 0, d));  // another tessellation
  const CompareResult r = compare(a, b, {.samples = 20000});
  expect_one_sided(r.a_to_b, d, 1e-14);
  expect_one_sided(r.b_to_a, d, 1e-14);
  EXPECT_NEAR(r.hausdorff, d, 1e-14);
  EXPECT_NEAR(r.diagonal, 2.5, 1e-14);
  EXPECT_EQ(r.samples, 20000u);
  EXPECT_EQ(r.a_to_b.samples, 20000u + a.vertex_count());
  EXPECT_EQ(r.b_to_a.samples, 20000u + b.vertex_count());
}

// Without the power-of-two rescaling, coordinates of 1e155 gave an infinite diagonal and NaN distances, and
// 1e-170 squared distances that underflowed to 0. The figures must be the unit case's, scaled (exactly).
TEST(Compare, ExtremeCoordinateScalesGiveTheUnitScaleFigures) {
  const IndexedMesh a = generate::grid(6, 5, 2.0, 1.5);
  const IndexedMesh b = translated(generate::grid(4, 3, 2.0, 1.5), Vec3(0, 0, 0.037));
  const CompareResult unit = compare(a, b, {.samples = 5000, .per_vertex_error = true});
  for (const double s : {0x1p500, 0x1p-560}) {
    IndexedMesh as = a, bs = b;
    for (Vec3& p : as.positions) p *= s;
    for (Vec3& p : bs.positions) p *= s;
    const CompareResult r = compare(as, bs, {.samples = 5000, .per_vertex_error = true});
    EXPECT_EQ(r.hausdorff, unit.hausdorff * s) << s;
    EXPECT_EQ(r.a_to_b.mean, unit.a_to_b.mean * s) << s;
    EXPECT_EQ(r.b_to_a.rms, unit.b_to_a.rms * s) << s;
    EXPECT_EQ(r.diagonal, unit.diagonal * s) << s;
    ASSERT_EQ(r.a_vertex_distance.size(), unit.a_vertex_distance.size());
  }
}

TEST(Compare, IdenticalMeshesGiveZero) {
  for (const test::KnownMesh& km : test::manifold_suite()) {
    SCOPED_TRACE(km.name);
    const CompareResult r = compare(km.mesh, km.mesh, {.samples = 20000});
    EXPECT_LT(r.hausdorff, 1e-12 * r.diagonal);
    EXPECT_LT(r.a_to_b.rms, 1e-12 * r.diagonal);
  }
}

TEST(Compare, SphereAgainstAScaledSphere) {
  // For convex polyhedra P inside 1.1·P, every distance lies in [0.1·h_min, 0.1], h_min the smallest distance of a
  // face plane from the centre (see the argument in docs/METRO.md); level 5 has h_min > 0.9995.
  const IndexedMesh a = generate::icosphere(5, 1.0);
  const IndexedMesh b = generate::icosphere(5, 1.1);
  const CompareResult r = compare(a, b, {.samples = 200000, .threads = 0});
  for (const OneSidedDistance* d : {&r.a_to_b, &r.b_to_a}) {
    EXPECT_LE(d->max, 0.1 + 1e-12);
    EXPECT_GE(d->mean, 0.09995);
    EXPECT_GE(d->rms, d->mean);
    EXPECT_LE(d->rms, d->max);
  }
  EXPECT_NEAR(r.hausdorff, 0.1, 5e-5);
}

TEST(Compare, ResultDoesNotDependOnTheThreadCount) {
  const IndexedMesh a = generate::trefoil(120, 16);
  const IndexedMesh b = generate::trefoil(60, 10);
  CompareSettings s{.samples = 50000, .seed = 5, .per_vertex_error = true};
  s.threads = 1;
  const CompareResult r1 = compare(a, b, s);
  for (int threads : {2, 3, 0}) {
    s.threads = threads;
    const CompareResult r = compare(a, b, s);
    EXPECT_EQ(r.a_to_b.max, r1.a_to_b.max);
    EXPECT_EQ(r.a_to_b.mean, r1.a_to_b.mean);
    EXPECT_EQ(r.a_to_b.rms, r1.a_to_b.rms);
    EXPECT_EQ(r.b_to_a.max, r1.b_to_a.max);
    EXPECT_EQ(r.b_to_a.mean, r1.b_to_a.mean);
    EXPECT_EQ(r.b_to_a.rms, r1.b_to_a.rms);
    EXPECT_EQ(r.a_vertex_distance, r1.a_vertex_distance);
    EXPECT_EQ(r.b_vertex_distance, r1.b_vertex_distance);
  }
}

TEST(Compare, DefaultSampleCountIsStableToOnePercentBetweenSeeds) {
  MESHLOD_SKIP_UNDER_SANITIZERS();
  const IndexedMesh a = generate::trefoil();
  const IndexedMesh b = generate::trefoil(90, 12);
  std::vector<CompareResult> runs;
  for (std::uint64_t seed : {1, 2, 3}) runs.push_back(compare(a, b, {.seed = seed, .threads = 0}));
  auto within = [](double x, double y) { return std::abs(x - y) <= 0.01 * std::max(x, y); };
  for (const CompareResult& r : runs) {
    EXPECT_GE(r.samples, 1'000'000u);
    for (auto field : {&OneSidedDistance::max, &OneSidedDistance::mean, &OneSidedDistance::rms}) {
      EXPECT_TRUE(within(r.a_to_b.*field, runs[0].a_to_b.*field)) << r.a_to_b.*field << " " << runs[0].a_to_b.*field;
      EXPECT_TRUE(within(r.b_to_a.*field, runs[0].b_to_a.*field)) << r.b_to_a.*field << " " << runs[0].b_to_a.*field;
    }
  }
  EXPECT_NE(runs[1].a_to_b.mean, runs[0].a_to_b.mean);  // the seed does change the samples
}

TEST(Compare, PolygonMeshesAreTriangulated) {
  IndexedMesh quads;
  quads.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 1, 0}};
  quads.indices = {0, 1, 2, 3, 1, 4, 5, 2};
  quads.face_offsets = {0, 4, 8};
  const IndexedMesh tris = translated(generate::grid(3, 2, 2.0, 1.0), Vec3(0, 0, 0.25));
  const CompareResult r = compare(quads, tris, {.samples = 5000});
  expect_one_sided(r.a_to_b, 0.25, 1e-14);
  expect_one_sided(r.b_to_a, 0.25, 1e-14);
}

TEST(Compare, PerVertexErrorHasOneValuePerVertex) {
  const IndexedMesh a = generate::grid(4, 4);
  const IndexedMesh b = translated(generate::grid(3, 3), Vec3(0, 0, 0.5));
  const CompareResult r = compare(a, b, {.samples = 1000, .include_vertices = false, .per_vertex_error = true});
  ASSERT_EQ(r.a_vertex_distance.size(), a.vertex_count());
  ASSERT_EQ(r.b_vertex_distance.size(), b.vertex_count());
  for (float d : r.a_vertex_distance) EXPECT_FLOAT_EQ(d, 0.5f);
  for (float d : r.b_vertex_distance) EXPECT_FLOAT_EQ(d, 0.5f);
  EXPECT_EQ(r.a_to_b.samples, 1000u);  // vertices measured but not counted
}

TEST(Compare, EmptyMeshIsRejectedWithAClearMessage) {
  const IndexedMesh a = generate::icosphere(1);
  try {
    (void)compare(a, IndexedMesh{});
    FAIL() << "no exception";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("mesh B is empty"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)compare(IndexedMesh{}, a), InvalidInput);
  EXPECT_THROW((void)compare(a, a, {.threads = -1}), InvalidInput);
}

TEST(Compare, ProgressIsMonotoneAndCanCancel) {
  const IndexedMesh a = generate::icosphere(3);
  const IndexedMesh b = generate::icosphere(2);
  std::vector<double> seen;
  CompareSettings s{.samples = 40000, .threads = 2};
  s.progress = [&](double f) {
    seen.push_back(f);
    return true;
  };
  (void)compare(a, b, s);
  ASSERT_FALSE(seen.empty());
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_DOUBLE_EQ(seen.back(), 1.0);

  s.progress = [](double f) { return f < 0.3; };
  EXPECT_THROW((void)compare(a, b, s), Cancelled);
}

TEST(Compare, ZeroAreaMeshIsMeasuredAtItsVertices) {
  IndexedMesh segment;
  segment.positions = {{0, 0, 1}, {1, 0, 1}, {0.5, 0, 1}};
  segment.add_triangle(0, 1, 2);
  const IndexedMesh plane = generate::grid(2, 2);
  const CompareResult r = compare(segment, plane, {.samples = 100});
  EXPECT_EQ(r.a_to_b.samples, 3u);
  EXPECT_NEAR(r.a_to_b.max, 1.0, 1e-15);
  EXPECT_THROW((void)compare(segment, plane, {.samples = 100, .include_vertices = false}), InvalidInput);
}

}  // namespace
}  // namespace meshlod
