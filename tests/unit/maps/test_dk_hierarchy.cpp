#include "meshlod/maps/dk_hierarchy.hpp"
#include "meshlod/maps/surface_locator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include <gtest/gtest.h>

#include "maps_test_meshes.hpp"
#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/metrics/mesh_info.hpp"

namespace meshlod::maps {
namespace {

class HierarchyOnSuite : public ::testing::TestWithParam<int> {};

TEST_P(HierarchyOnSuite, BaseDomainKeepsTopologyAndPiIsABijection) {
  const test::MapsMesh subject = test::maps_suite()[static_cast<std::size_t>(GetParam())];
  SCOPED_TRACE(subject.name);
  const Hierarchy h = build_hierarchy(subject.mesh, {.feature_angle_degrees = subject.feature_angle});
  const MeshInfo fine = mesh_info(subject.mesh);
  const MeshInfo base = mesh_info(h.base);

  // Same topology: Euler characteristic, genus, boundary loops, components; still a clean manifold.
  EXPECT_EQ(base.euler_characteristic, fine.euler_characteristic);
  EXPECT_EQ(base.genus, fine.genus);
  EXPECT_EQ(base.boundary_loops, fine.boundary_loops);
  EXPECT_EQ(base.components, fine.components);
  EXPECT_TRUE(base.manifold);
  EXPECT_TRUE(base.oriented);
  EXPECT_EQ(base.degenerate_faces, 0u);
  EXPECT_EQ(base.duplicate_faces, 0u);
  EXPECT_EQ(base.unreferenced_vertices, 0u);

  // Coarsening happened in several levels, each one smaller than the one before.
  EXPECT_GE(h.levels, 3);
  EXPECT_LT(h.base.vertex_count() * 4, subject.mesh.vertex_count());
  for (std::size_t l = 1; l < h.level_vertices.size(); ++l) EXPECT_LT(h.level_vertices[l], h.level_vertices[l - 1]);
  EXPECT_EQ(h.level_vertices.back(), h.base.vertex_count());

  // Π: every original vertex on a base triangle with valid barycentrics; base vertices on themselves.
  ASSERT_EQ(h.parameter.size(), subject.mesh.vertex_count());
  for (Index v = 0; v < subject.mesh.vertex_count(); ++v) {
    const DomainPoint& p = h.parameter[v];
    ASSERT_LT(p.face, h.base.face_count()) << v;
    EXPECT_GE(p.barycentric.minCoeff(), 0.0) << v;
    EXPECT_LE(p.barycentric.maxCoeff(), 1.0) << v;
    EXPECT_NEAR(p.barycentric.sum(), 1.0, 1e-12) << v;
    const Index b = h.original_to_base[v];
    if (b != kInvalidIndex) {
      EXPECT_EQ(h.base_to_original[b], v);
      const auto t = h.base.triangle(p.face);
      for (int k = 0; k < 3; ++k) EXPECT_EQ(p.barycentric[k], t[k] == b ? 1.0 : 0.0);
      EXPECT_EQ(h.base.positions[b], subject.mesh.positions[v]);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Suite, HierarchyOnSuite, ::testing::Range(0, static_cast<int>(test::maps_suite().size())),
                         [](const auto& param_info) { return test::maps_suite()[static_cast<std::size_t>(param_info.param)].name; });

// Original triangles whose three vertices lie in the closed star of no base vertex.
std::size_t triangles_in_no_star(const IndexedMesh& mesh, const Hierarchy& h) {
  const Connectivity base(h.base);
  // The base vertices whose closed star holds original vertex v.
  auto stars_of = [&](Index v) {
    const DomainPoint& p = h.parameter[v];
    const auto t = h.base.triangle(p.face);
    std::set<Index> out;
    for (int k = 0; k < 3; ++k) {
      if (p.barycentric[k] == 1) {
        out.insert(t[k]);
        for (const Index w : base.one_ring(t[k])) out.insert(w);
        return out;
      }
    }
    out.insert(t.begin(), t.end());
    for (int k = 0; k < 3; ++k) {
      if (p.barycentric[k] != 0) continue;
      // On the edge opposite corner k: the apex across it too.
      const Index o = base.opposite(3 * p.face + static_cast<Index>((k + 1) % 3));
      if (o != kInvalidIndex) out.insert(base.source(Connectivity::prev(o)));
    }
    return out;
  };
  std::size_t outside = 0;
  for (Index f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    const std::set<Index> a = stars_of(t[0]), b = stars_of(t[1]), c = stars_of(t[2]);
    outside += std::none_of(a.begin(), a.end(), [&](Index x) { return b.count(x) != 0 && c.count(x) != 0; });
  }
  return outside;
}

TEST(Hierarchy, KeepTrianglesInStarsOnASliverTorus) {
  // 8 segments around: each triangle spans 45° of the ring, longer than the plain hierarchy's base triangles are
  // wide where the ring bends, so its vertices end up around no common base vertex (the failure mode of
  // libcgal-demo's joint.off and b9_mesh).
  const IndexedMesh mesh = generate::torus(8, 64);
  const Hierarchy plain = build_hierarchy(mesh);
  EXPECT_GT(triangles_in_no_star(mesh, plain), 0u);
  const Hierarchy kept = build_hierarchy(mesh, {.keep_triangles_in_stars = true});
  EXPECT_EQ(triangles_in_no_star(mesh, kept), 0u);
  EXPECT_EQ(mesh_info(kept.base).genus, 1);
  EXPECT_LT(kept.base.face_count(), mesh.face_count() / 2);
}

TEST(Hierarchy, NoOriginalTriangleIsFlippedInTheParameterDomain) {
  // Every original triangle keeps its orientation in each base-vertex chart that holds its three vertices
  // (triangles inside one base triangle, and those straddling base triangles around a common vertex).
  for (const test::MapsMesh& subject : test::maps_suite()) {
    SCOPED_TRACE(subject.name);
    const Hierarchy h = build_hierarchy(subject.mesh, {.feature_angle_degrees = subject.feature_angle});
    const SurfaceLocator locator(subject.mesh, h);
    EXPECT_EQ(h.folded_triangles, 0u);
    EXPECT_EQ(locator.folded_triangles(), 0u);
  }
}

TEST(Hierarchy, CubeCornersStayAndFeaturePathsRunOnBaseEdges) {
  const IndexedMesh cube = generate::cube(6);
  const Hierarchy h = build_hierarchy(cube, {.feature_angle_degrees = 45});
  EXPECT_EQ(h.feature_edges, 12u * 6u);
  EXPECT_EQ(h.fixed_vertices, 8u);
  // The 8 corners survive.
  std::size_t corners = 0;
  for (Index b = 0; b < h.base.vertex_count(); ++b) {
    const Vec3& p = h.base.positions[b];
    corners += ((p.array() == 0.0) || (p.array() == 1.0)).all();
  }
  EXPECT_EQ(corners, 8u);
  // Every vertex on a cube edge (two coordinates in {0, 1}) maps onto a base feature edge.
  const std::set<std::array<Index, 2>> features(h.base_feature_edges.begin(), h.base_feature_edges.end());
  EXPECT_EQ(features.size(), h.base_feature_edges.size());
  for (Index v = 0; v < cube.vertex_count(); ++v) {
    const Vec3& p = cube.positions[v];
    if (((p.array() == 0.0) || (p.array() == 1.0)).count() < 2) continue;
    const DomainPoint& d = h.parameter[v];
    const auto t = h.base.triangle(d.face);
    bool on_feature = false;
    for (int k = 0; k < 3; ++k) {
      if (d.barycentric[k] != 0.0) continue;
      const Index a = t[(k + 1) % 3], b = t[(k + 2) % 3];
      on_feature = on_feature || features.count({std::min(a, b), std::max(a, b)}) > 0;
    }
    EXPECT_TRUE(on_feature) << "vertex " << v;
  }
  // The base feature edges join corners in 12 paths: every base vertex on them has feature degree 2 or 3.
  std::vector<int> degree(h.base.vertex_count(), 0);
  for (const auto& [a, b] : h.base_feature_edges) ++degree[a], ++degree[b];
  for (Index b = 0; b < h.base.vertex_count(); ++b) EXPECT_TRUE(degree[b] == 0 || degree[b] == 2 || degree[b] == 3);
}

TEST(Hierarchy, NormalConeStopKeepsALargerBaseOnACurvedSurface) {
  // Without the stopping rule a featureless sphere coarsens to a tetrahedron; with it the removals stop where a
  // 1-ring spans more than the cone, so the base keeps enough triangles for the sphere's curvature, and Π stays
  // one-to-one.
  const IndexedMesh sphere = generate::icosphere(3);
  const Hierarchy loose = build_hierarchy(sphere, {.max_normal_cone_degrees = 180});
  const Hierarchy kept = build_hierarchy(sphere, {.max_normal_cone_degrees = 60});
  EXPECT_EQ(loose.base.face_count(), 4u);
  EXPECT_GT(kept.base.face_count(), loose.base.face_count());
  EXPECT_LT(kept.base.vertex_count() * 4, sphere.vertex_count());
  EXPECT_EQ(kept.folded_triangles, 0u);
  // Every base triangle's normal stays within twice the cone of the sphere's normal at its centroid: no base
  // triangle spans a region the rule would have refused.
  for (std::size_t f = 0; f < kept.base.face_count(); ++f) {
    const auto t = kept.base.triangle(f);
    const Vec3& a = kept.base.positions[t[0]];
    const Vec3 n = (kept.base.positions[t[1]] - a).cross(kept.base.positions[t[2]] - a).normalized();
    const Vec3 c = ((a + kept.base.positions[t[1]] + kept.base.positions[t[2]]) / 3).normalized();
    EXPECT_GT(n.dot(c), std::cos(2 * 60 * std::numbers::pi / 180)) << f;
  }
}

TEST(Hierarchy, UserFeatureVerticesAreKept) {
  const IndexedMesh sphere = generate::icosphere(3);
  const Hierarchy h = build_hierarchy(sphere, {.feature_vertices = {5, 77, 300}});
  for (const Index v : {5u, 77u, 300u}) EXPECT_NE(h.original_to_base[v], kInvalidIndex);
}

TEST(Hierarchy, RejectsNonManifoldAndBadSettings) {
  EXPECT_THROW((void)build_hierarchy(generate::edge_fan(3)), TopologyError);
  EXPECT_THROW((void)build_hierarchy(generate::bowtie()), TopologyError);
  const IndexedMesh sphere = generate::icosphere(1);
  EXPECT_THROW((void)build_hierarchy(sphere, {.area_weight = 1.5}), InvalidInput);
  EXPECT_THROW((void)build_hierarchy(sphere, {.max_outdegree = 2}), InvalidInput);
  EXPECT_THROW((void)build_hierarchy(sphere, {.feature_edges = {{0, 0}}}), InvalidInput);
  EXPECT_THROW((void)build_hierarchy(sphere, {.feature_vertices = {100000}}), InvalidInput);
  EXPECT_THROW((void)build_hierarchy(sphere, {.max_normal_cone_degrees = 0}), InvalidInput);
  IndexedMesh flipped = sphere;
  std::swap(flipped.indices[0], flipped.indices[1]);
  EXPECT_THROW((void)build_hierarchy(flipped), TopologyError);
}

}  // namespace
}  // namespace meshlod::maps
