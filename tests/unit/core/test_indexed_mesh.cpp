#include "meshlod/core/indexed_mesh.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "meshlod/core/error.hpp"
#include "meshlod/core/mesh_measures.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

IndexedMesh square_with_polygon(std::vector<Vec3> ring) {
  IndexedMesh mesh;
  mesh.positions = std::move(ring);
  for (Index i = 0; i < mesh.positions.size(); ++i) mesh.indices.push_back(i);
  mesh.face_offsets = {0, static_cast<Index>(mesh.indices.size())};
  return mesh;
}

TEST(IndexedMesh, TriangulateConvexPolygonKeepsAreaAndOrientation) {
  auto hexagon = square_with_polygon({{2, 0, 0}, {1, 1.7, 0}, {-1, 1.7, 0}, {-2, 0, 0}, {-1, -1.7, 0}, {1, -1.7, 0}});
  hexagon.corner_uvs.values = {{0, 0}, {1, 1}};
  hexagon.corner_uvs.indices = {0, 1, 0, 1, 0, 1};
  triangulate(hexagon);
  ASSERT_TRUE(hexagon.is_triangle_mesh());
  EXPECT_EQ(hexagon.face_count(), 4u);
  EXPECT_NEAR(surface_area(hexagon), 2 * 1.7 * 2 + 2 * 1.7, 1e-12);
  for (std::size_t f = 0; f < hexagon.face_count(); ++f) {
    const auto [a, b, c] = hexagon.triangle(f);
    EXPECT_GT(triangle_area_vector(hexagon.positions[a], hexagon.positions[b], hexagon.positions[c]).z(), 0);
  }
  // Each corner keeps the UV of the polygon corner it came from.
  for (std::size_t c = 0; c < hexagon.indices.size(); ++c) {
    EXPECT_EQ(hexagon.corner_uvs.indices[c], hexagon.indices[c] % 2);
  }
  check_consistent(hexagon);
}

TEST(IndexedMesh, TriangulateNonConvexPolygonStaysInside) {
  // An L shape: a fan from corner 0 would cover area outside it.
  auto ell = square_with_polygon({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}});
  triangulate(ell);
  EXPECT_EQ(ell.face_count(), 4u);
  EXPECT_NEAR(surface_area(ell), 3.0, 1e-12);
}

TEST(IndexedMesh, CheckConsistentNamesTheProblem) {
  auto mesh = generate::grid(1, 1);
  check_consistent(mesh);
  mesh.indices[4] = 99;
  try {
    check_consistent(mesh);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("corner 4 refers to vertex 99"), std::string::npos);
  }
  mesh = generate::grid(1, 1);
  mesh.positions[2].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(check_consistent(mesh), InvalidInput);
  mesh = generate::grid(1, 1);
  mesh.normals.resize(3);
  EXPECT_THROW(check_consistent(mesh), InvalidInput);
}

TEST(IndexedMesh, MeasuresOfKnownShapes) {
  const auto cube = generate::cube(4);
  EXPECT_NEAR(surface_area(cube), 6.0, 1e-12);
  EXPECT_NEAR(signed_volume(cube), 1.0, 1e-12);
  const auto sphere = generate::icosphere(5);
  EXPECT_NEAR(signed_volume(sphere), 4.0 / 3.0 * 3.14159265358979, 0.01);
  EXPECT_NEAR(sphere.bounding_box().diagonal(), 2 * std::sqrt(3.0), 1e-9);
}

}  // namespace
}  // namespace meshlod
