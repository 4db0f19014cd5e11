#include "meshlod/metrics/surface_sampling.hpp"

#include <gtest/gtest.h>

#include "meshlod/core/error.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

/// Two triangles of areas 1/2 and 3/2 side by side.
IndexedMesh two_triangles() {
  IndexedMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {4, 0, 0}, {1, 1, 0}};
  mesh.add_triangle(0, 1, 2);
  mesh.add_triangle(1, 3, 4);
  return mesh;
}

TEST(SurfaceSampling, SamplesLieOnTheirFace) {
  for (const test::KnownMesh& km : test::manifold_suite()) {
    SCOPED_TRACE(km.name);
    const auto samples = sample_surface(km.mesh, 2000, 7, true);
    for (const SurfaceSample& s : samples) {
      ASSERT_LT(s.face, km.mesh.face_count());
      const auto [a, b, c] = km.mesh.triangle(s.face);
      const Vec3 q = s.barycentric[0] * km.mesh.positions[a] + s.barycentric[1] * km.mesh.positions[b] +
                     s.barycentric[2] * km.mesh.positions[c];
      EXPECT_NEAR((q - s.position).norm(), 0, 1e-12);
      EXPECT_GE(s.barycentric.minCoeff(), -1e-15);
      EXPECT_NEAR(s.barycentric.sum(), 1, 1e-15);
    }
  }
}

TEST(SurfaceSampling, CountPerFaceIsProportionalToAreaWithinOne) {
  const IndexedMesh mesh = two_triangles();
  const SurfaceSampler sampler(mesh);
  EXPECT_DOUBLE_EQ(sampler.total_area(), 2.0);
  const auto samples = sample_surface(mesh, 1000, 3);
  std::size_t on_first = 0;
  for (const SurfaceSample& s : samples) on_first += s.face == 0;
  EXPECT_NEAR(static_cast<double>(on_first), 250.0, 1.0);
}

TEST(SurfaceSampling, UniformWithinATriangle) {
  // Split the unit right triangle into 4 congruent sub-triangles by its midpoints: each should get a quarter.
  IndexedMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.add_triangle(0, 1, 2);
  const auto samples = sample_surface(mesh, 40000, 11);
  int counts[4] = {0, 0, 0, 0};
  for (const SurfaceSample& s : samples) {
    const double x = s.position.x(), y = s.position.y();
    if (x + y > 1 + 1e-12 || x < 0 || y < 0) ADD_FAILURE() << "outside";
    const int region = x > 0.5 ? 1 : y > 0.5 ? 2 : x + y < 0.5 ? 0 : 3;
    ++counts[region];
  }
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);  // 4 sigma of a binomial(40000, 1/4)
}

TEST(SurfaceSampling, SubrangesEqualTheFullSet) {
  const IndexedMesh mesh = generate::torus(24, 12);
  const SurfaceSampler sampler(mesh);
  std::vector<SurfaceSample> all(1000), part(137);
  sampler.generate(1000, 99, 0, all);
  sampler.generate(1000, 99, 400, part);
  for (std::size_t i = 0; i < part.size(); ++i) {
    EXPECT_EQ(part[i].position, all[400 + i].position);
    EXPECT_EQ(part[i].face, all[400 + i].face);
  }
  std::vector<SurfaceSample> other(1000);
  sampler.generate(1000, 100, 0, other);
  EXPECT_NE(other[0].position, all[0].position);  // another seed, another set
}

TEST(SurfaceSampling, VerticesAreAppendedOncePerReferencedVertex) {
  IndexedMesh mesh = two_triangles();
  mesh.positions.push_back({9, 9, 9});  // unreferenced
  const auto samples = sample_surface(mesh, 10, 1, true);
  ASSERT_EQ(samples.size(), 10u + 5u);
  for (std::size_t v = 0; v < 5; ++v) EXPECT_EQ(samples[10 + v].position, mesh.positions[v]);
}

TEST(SurfaceSampling, ZeroAreaAndPolygonMeshesAreRejected) {
  IndexedMesh flat;
  flat.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.add_triangle(0, 1, 2);
  EXPECT_THROW((void)sample_surface(flat, 10, 1), InvalidInput);
  EXPECT_EQ(sample_surface(flat, 0, 1, true).size(), 3u);
  IndexedMesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.indices = {0, 1, 2, 3};
  quad.face_offsets = {0, 4};
  EXPECT_THROW(SurfaceSampler{quad}, InvalidInput);
}

}  // namespace
}  // namespace meshlod
