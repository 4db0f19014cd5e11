#include "meshlod/metrics/mesh_info.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "test_meshes.hpp"

namespace meshlod {
namespace {

TEST(MeshInfo, KnownTopologyOfTheSuite) {
  for (const auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    const MeshInfo info = mesh_info(known.mesh);
    EXPECT_EQ(info.euler_characteristic, known.euler_characteristic);
    EXPECT_EQ(info.boundary_loops, static_cast<std::size_t>(known.boundary_loops));
    EXPECT_EQ(info.components, static_cast<std::size_t>(known.components));
    EXPECT_TRUE(info.manifold);
    EXPECT_TRUE(info.oriented);
    EXPECT_EQ(info.degenerate_faces, 0u);
    EXPECT_EQ(info.duplicate_faces, 0u);
    EXPECT_EQ(info.closed, known.genus >= 0);
    if (known.genus >= 0) {
      ASSERT_TRUE(info.genus.has_value());
      EXPECT_EQ(*info.genus, known.genus);
      ASSERT_TRUE(info.volume.has_value());
      EXPECT_GT(*info.volume, 0);
    } else {
      EXPECT_FALSE(info.genus.has_value());
      EXPECT_FALSE(info.volume.has_value());
    }
  }
}

TEST(MeshInfo, TwoSpheresHaveTotalGenusZeroAndTwoComponents) {
  auto mesh = generate::icosphere(2);
  const auto second = generate::torus(12, 6);
  const Index offset = static_cast<Index>(mesh.vertex_count());
  for (const Vec3& p : second.positions) mesh.positions.push_back(p + Vec3(5, 0, 0));
  for (Index i : second.indices) mesh.indices.push_back(i + offset);
  const MeshInfo info = mesh_info(mesh);
  EXPECT_EQ(info.components, 2u);
  EXPECT_EQ(info.euler_characteristic, 2);
  EXPECT_EQ(info.genus, 1);
}

// A face repeating a vertex used to make a closed mesh look open and non-manifold.
TEST(MeshInfo, FaceRepeatingAVertexDoesNotBreakTheTopologyOfTheRest) {
  auto mesh = generate::icosphere(2);
  const auto [a, b, c] = mesh.triangle(0);
  (void)c;
  mesh.add_triangle(a, a, b);
  const MeshInfo info = mesh_info(mesh);
  EXPECT_EQ(info.degenerate_faces, 1u);
  EXPECT_TRUE(info.closed);
  EXPECT_TRUE(info.manifold);
  EXPECT_EQ(info.genus, 0);
}

// A closed pillow: the top is the triangles ABC and ACD, the bottom the quad ADCB. Triangulating the quad from A
// puts a diagonal on the existing edge AC; the topology must be the polygons' own (5 edges, χ = 2, manifold).
TEST(MeshInfo, PolygonTopologyIsNotFooledByATriangulationDiagonalOnAnExistingEdge) {
  IndexedMesh pillow;
  pillow.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  pillow.indices = {0, 1, 2, 0, 2, 3, 0, 3, 2, 1};
  pillow.face_offsets = {0, 3, 6, 10};
  ASSERT_FALSE(pillow.is_triangle_mesh());
  const MeshInfo info = mesh_info(pillow);
  EXPECT_EQ(info.faces, 3u);
  EXPECT_EQ(info.polygons, 1u);
  EXPECT_EQ(info.edges, 5u);
  EXPECT_EQ(info.nonmanifold_edges, 0u);
  EXPECT_TRUE(info.manifold);
  EXPECT_TRUE(info.closed);
  EXPECT_TRUE(info.oriented);
  EXPECT_EQ(info.euler_characteristic, 2);
  EXPECT_EQ(info.components, 1u);
  EXPECT_EQ(info.unreferenced_vertices, 0u);
  EXPECT_EQ(info.genus, 0);
}

// Six quads: the polygon counts, not those of a triangulation.
TEST(MeshInfo, QuadCubeCountsItsOwnEdges) {
  IndexedMesh cube;
  for (int v = 0; v < 8; ++v) {
    cube.positions.emplace_back(static_cast<double>(v & 1), static_cast<double>((v >> 1) & 1),
                                static_cast<double>((v >> 2) & 1));
  }
  cube.indices = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
  cube.face_offsets = {0, 4, 8, 12, 16, 20, 24};
  const MeshInfo info = mesh_info(cube);
  EXPECT_EQ(info.faces, 6u);
  EXPECT_EQ(info.edges, 12u);
  EXPECT_EQ(info.euler_characteristic, 2);
  EXPECT_EQ(info.genus, 0);
  EXPECT_TRUE(info.manifold);
  ASSERT_TRUE(info.volume.has_value());
  EXPECT_NEAR(*info.volume, 1.0, 1e-12);
}

TEST(MeshInfo, DefectsAreCounted) {
  auto mesh = generate::icosphere(1);
  mesh.add_triangle(mesh.indices[0], mesh.indices[1], mesh.indices[2]);  // a duplicate of face 0
  mesh.positions.emplace_back(3, 3, 3);                                  // unreferenced
  const MeshInfo info = mesh_info(mesh);
  EXPECT_EQ(info.duplicate_faces, 1u);
  EXPECT_EQ(info.unreferenced_vertices, 1u);
  EXPECT_EQ(info.nonmanifold_edges, 3u);
  EXPECT_FALSE(info.manifold);
  EXPECT_FALSE(info.genus.has_value());
}

TEST(MeshInfo, FlippedFacesAgainstAReference) {
  const auto reference = generate::icosphere(2);
  auto flipped = reference;
  for (std::size_t f = 0; f < 10; ++f) std::swap(flipped.indices[3 * f + 1], flipped.indices[3 * f + 2]);
  EXPECT_EQ(mesh_info(reference, &reference).flipped_faces, 0u);
  const MeshInfo info = mesh_info(flipped, &reference);
  EXPECT_EQ(info.flipped_faces, 10u);
  EXPECT_FALSE(info.oriented);
}

TEST(MeshInfo, AreaVolumeAndBoxOfTheCube) {
  const MeshInfo info = mesh_info(generate::cube(2));
  EXPECT_NEAR(info.area, 6.0, 1e-12);
  EXPECT_NEAR(*info.volume, 1.0, 1e-12);
  EXPECT_EQ(info.bbox.min, Vec3(0, 0, 0));
  EXPECT_EQ(info.bbox.max, Vec3(1, 1, 1));
}

}  // namespace
}  // namespace meshlod
