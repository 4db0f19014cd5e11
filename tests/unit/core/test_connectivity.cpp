#include "meshlod/core/connectivity.hpp"

#include <gtest/gtest.h>

#include <set>

#include "meshlod/core/error.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {


TEST(Connectivity, KnownTopologyOfGeneratedMeshes) {
  for (const auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    const Connectivity topology(known.mesh);
    EXPECT_EQ(topology.euler_characteristic(), known.euler_characteristic);
    EXPECT_EQ(topology.boundary_loops().size(), static_cast<std::size_t>(known.boundary_loops));
    EXPECT_EQ(topology.face_components().count, static_cast<Index>(known.components));
    EXPECT_TRUE(topology.nonmanifold_edges().empty());
    EXPECT_TRUE(topology.nonmanifold_vertices().empty());
    if (known.genus >= 0) {
      EXPECT_EQ(1 - topology.euler_characteristic() / 2, known.genus);
    }
  }
}

TEST(Connectivity, OppositeIsAnInvolutionAcrossTheSameEdge) {
  for (const auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    const Connectivity topology(known.mesh);
    for (Index h = 0; h < topology.halfedge_count(); ++h) {
      const Index o = topology.opposite(h);
      if (o == kInvalidIndex) {
        EXPECT_TRUE(topology.is_boundary_edge(topology.edge(h)));
        continue;
      }
      EXPECT_EQ(topology.opposite(o), h);
      EXPECT_EQ(topology.source(o), topology.target(h));
      EXPECT_EQ(topology.target(o), topology.source(h));
      EXPECT_EQ(topology.edge(o), topology.edge(h));
    }
  }
}

TEST(Connectivity, RotationVisitsEveryFaceOfTheVertexOnce) {
  for (const auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    const Connectivity topology(known.mesh);
    std::vector<int> corner_count(known.mesh.vertex_count(), 0);
    for (Index v : known.mesh.indices) ++corner_count[v];
    for (Index v = 0; v < topology.vertex_count(); ++v) {
      const auto faces = topology.vertex_faces(v);
      const std::set<Index> unique(faces.begin(), faces.end());
      EXPECT_EQ(unique.size(), faces.size());
      EXPECT_EQ(static_cast<int>(faces.size()), corner_count[v]);
      const auto ring = topology.one_ring(v);
      // Interior vertex: as many neighbours as faces; boundary vertex: one more.
      EXPECT_EQ(ring.size(), faces.size() + (topology.is_boundary_vertex(v) ? 1 : 0));
    }
  }
}

TEST(Connectivity, GridBoundaryLoopWalksTheRim) {
  const auto mesh = generate::grid(4, 3);
  const Connectivity topology(mesh);
  const auto loops = topology.boundary_loops();
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0].size(), 2u * (4 + 3));
  for (std::size_t i = 0; i < loops[0].size(); ++i) {
    const Vec3 a = mesh.positions[loops[0][i]], b = mesh.positions[loops[0][(i + 1) % loops[0].size()]];
    EXPECT_NEAR((a - b).norm(), (std::abs(a.x() - b.x()) > 0 ? 0.25 : 1.0 / 3), 1e-12);
  }
}

TEST(Connectivity, BowtieHasOneNonManifoldVertex) {
  const Connectivity topology(generate::bowtie());
  ASSERT_EQ(topology.nonmanifold_vertices().size(), 1u);
  EXPECT_EQ(topology.nonmanifold_vertices()[0], 0u);
  EXPECT_EQ(topology.fan_count(0), 2u);
  EXPECT_TRUE(topology.nonmanifold_edges().empty());
  EXPECT_EQ(topology.face_components().count, 2u);
  EXPECT_EQ(topology.boundary_loops().size(), 2u);
}

TEST(Connectivity, EdgeFanHasOneNonManifoldEdge) {
  const Connectivity topology(generate::edge_fan(3));
  const auto edges = topology.nonmanifold_edges();
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(topology.edge_face_count(edges[0]), 3u);
  // Its vertices are counted through the edge, not as non-manifold vertices.
  EXPECT_TRUE(topology.nonmanifold_vertices().empty());
  EXPECT_FALSE(topology.is_manifold_vertex(0));
}

TEST(Connectivity, FlippedFaceMakesInconsistentEdgesButNoNonManifold) {
  auto mesh = generate::icosphere(1);
  std::swap(mesh.indices[1], mesh.indices[2]);
  const Connectivity topology(mesh);
  int inconsistent = 0;
  for (Index e = 0; e < topology.edge_count(); ++e) inconsistent += topology.is_inconsistent_edge(e) ? 1 : 0;
  EXPECT_EQ(inconsistent, 3);
  EXPECT_TRUE(topology.nonmanifold_edges().empty());
  EXPECT_TRUE(topology.nonmanifold_vertices().empty());
  EXPECT_EQ(topology.euler_characteristic(), 2);
}

TEST(Connectivity, FaceRepeatingAVertexIsNeverPairedWithItself) {
  IndexedMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}};
  mesh.indices = {0, 0, 1};
  const Connectivity topology(mesh);
  for (Index h = 0; h < 3; ++h) EXPECT_EQ(topology.opposite(h), kInvalidIndex);
}

TEST(Connectivity, IsolatedVerticesAreNotCountedInEuler) {
  auto mesh = generate::icosphere(0);
  mesh.positions.emplace_back(5, 5, 5);
  const Connectivity topology(mesh);
  EXPECT_TRUE(topology.is_isolated(12));
  EXPECT_EQ(topology.referenced_vertex_count(), 12u);
  EXPECT_EQ(topology.euler_characteristic(), 2);
}

TEST(Connectivity, RejectsPolygonsAndBadIndices) {
  IndexedMesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.indices = {0, 1, 2, 3};
  quad.face_offsets = {0, 4};
  EXPECT_THROW(Connectivity{quad}, InvalidInput);
  IndexedMesh bad;
  bad.positions = {{0, 0, 0}};
  bad.indices = {0, 0, 7};
  EXPECT_THROW(Connectivity{bad}, InvalidInput);
}

}  // namespace
}  // namespace meshlod
