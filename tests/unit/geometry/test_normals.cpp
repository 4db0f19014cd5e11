#include "meshlod/geometry/normals.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "test_meshes.hpp"

namespace meshlod::geometry {
namespace {

TEST(Normals, SphereVertexNormalsPointAlongThePositionForEveryWeight) {
  const IndexedMesh sphere = generate::icosphere(3, 2.0);
  for (NormalWeight weight : {NormalWeight::uniform, NormalWeight::area, NormalWeight::angle}) {
    const auto normals = vertex_normals(sphere, weight);
    ASSERT_EQ(normals.size(), sphere.vertex_count());
    for (std::size_t v = 0; v < normals.size(); ++v) {
      EXPECT_NEAR(normals[v].norm(), 1.0, 1e-12);
      EXPECT_GT(normals[v].dot(sphere.positions[v].normalized()), 0.9999);
    }
  }
}

TEST(Normals, CubeFacesPointOutwardAlongAnAxis) {
  const IndexedMesh cube = generate::cube(2);
  const auto normals = face_normals(cube);
  const Vec3 centre(0.5, 0.5, 0.5);
  for (std::size_t f = 0; f < cube.face_count(); ++f) {
    const auto t = cube.triangle(f);
    const Vec3 centroid = (cube.positions[t[0]] + cube.positions[t[1]] + cube.positions[t[2]]) / 3;
    EXPECT_NEAR(normals[f].cwiseAbs().maxCoeff(), 1.0, 1e-12);
    EXPECT_GT(normals[f].dot(centroid - centre), 0);
  }
}

TEST(Normals, AngleWeightsIgnoreTheTessellationOfACubeCorner) {
  // At a cube corner the three sides meet; the angle-weighted normal is the diagonal however the sides are split.
  const IndexedMesh cube = generate::cube(1);
  const auto normals = vertex_normals(cube, NormalWeight::angle);
  for (std::size_t v = 0; v < cube.vertex_count(); ++v) {
    const Vec3 expected = (cube.positions[v] - Vec3(0.5, 0.5, 0.5)).normalized();
    EXPECT_NEAR(normals[v].dot(expected), 1.0, 1e-12) << "vertex " << v;
  }
}

TEST(Normals, PolygonFacesUseNewellsMethod) {
  IndexedMesh quad;
  quad.positions = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
  quad.indices = {0, 1, 2, 3};
  quad.face_offsets = {0, 4};
  const auto areas = face_area_vectors(quad);
  EXPECT_TRUE(areas[0].isApprox(Vec3(0, 0, 2)));
  for (const Vec3& n : vertex_normals(quad, NormalWeight::angle)) EXPECT_TRUE(n.isApprox(Vec3::UnitZ()));
}

TEST(Normals, DegenerateFacesAndUnusedVerticesGetZero) {
  IndexedMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {5, 5, 5}};
  mesh.indices = {0, 1, 2};
  EXPECT_TRUE(face_normals(mesh)[0].isZero());
  for (const Vec3& n : vertex_normals(mesh)) EXPECT_TRUE(n.isZero());
}

TEST(Normals, EdgeNormalsAverageTheTwoFaces) {
  const IndexedMesh cube = generate::cube(1);
  const Connectivity topology(cube);
  const auto normals = edge_normals(cube, topology);
  ASSERT_EQ(normals.size(), topology.edge_count());
  int sharp = 0;
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const Index h = topology.edge_halfedge(e);
    const Vec3 mid = 0.5 * (cube.positions[topology.source(h)] + cube.positions[topology.target(h)]);
    EXPECT_GT(normals[e].dot(mid - Vec3(0.5, 0.5, 0.5)), 0);
    if (std::abs(normals[e].cwiseAbs().maxCoeff() - std::sqrt(0.5)) < 1e-12) ++sharp;
  }
  EXPECT_EQ(sharp, 12);  // the cube's edges; the diagonals inside the sides have axis normals
}

TEST(Normals, ComputeVertexNormalsFillsTheMesh) {
  for (auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    compute_vertex_normals(known.mesh, NormalWeight::area);
    ASSERT_EQ(known.mesh.normals.size(), known.mesh.vertex_count());
    check_consistent(known.mesh);
  }
}

}  // namespace
}  // namespace meshlod::geometry
