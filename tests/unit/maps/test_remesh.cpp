#include "meshlod/maps/remesh.hpp"

#include <gtest/gtest.h>

#include "maps_test_meshes.hpp"
#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"

namespace meshlod::maps {
namespace {

// Crack-free: a closed input gives a closed manifold remesh, a bounded one the same number of boundary loops;
// no edge with more than two faces, nothing degenerate, orientation consistent.
void expect_watertight_like(const IndexedMesh& remesh, const IndexedMesh& original) {
  const MeshInfo a = mesh_info(remesh);
  const MeshInfo b = mesh_info(original);
  EXPECT_TRUE(a.manifold);
  EXPECT_TRUE(a.oriented);
  EXPECT_EQ(a.nonmanifold_edges, 0u);
  EXPECT_EQ(a.boundary_loops, b.boundary_loops);
  EXPECT_EQ(a.closed, b.closed);
  EXPECT_EQ(a.genus, b.genus);
  EXPECT_EQ(a.euler_characteristic, b.euler_characteristic);
  EXPECT_EQ(a.unreferenced_vertices, 0u);
  EXPECT_EQ(a.duplicate_faces, 0u);
}

TEST(UniformRemesh, SubdivisionConnectivityOnTheOriginalSurface) {
  for (const test::MapsMesh& subject : test::maps_suite()) {
    SCOPED_TRACE(subject.name);
    const Hierarchy h = build_hierarchy(subject.mesh, {.feature_angle_degrees = subject.feature_angle});
    const RemeshResult r = uniform_remesh(subject.mesh, h, 3);
    EXPECT_EQ(r.mesh.face_count(), 64 * h.base.face_count());
    expect_watertight_like(r.mesh, subject.mesh);
    // Π⁻¹ finds a containing original triangle for (almost) every domain point; the rest go to the nearest one.
    EXPECT_LE(r.approximate_points * 1000, r.mesh.vertex_count());
    // Every remesh vertex lies on the original surface.
    const CompareResult c = compare(r.mesh, subject.mesh, {.samples = 1000, .per_vertex_error = true});
    double worst = 0;
    for (const float d : c.a_vertex_distance) worst = std::max(worst, static_cast<double>(d));
    EXPECT_LT(worst, 1e-6 * c.diagonal);
  }
}

TEST(UniformRemesh, EveryDomainPointFoundOnAFineBase) {
  // A tight normal cone stops the hierarchy early, so base triangles are hardly larger than the original ones and
  // original triangles reach beyond the stars of the base vertices: the extended charts must still hold them.
  for (const std::size_t i : {1u, 2u}) {
    const test::MapsMesh subject = test::maps_suite()[i];
    SCOPED_TRACE(subject.name);
    const Hierarchy h = build_hierarchy(subject.mesh, {.max_normal_cone_degrees = 75});
    const RemeshResult r = uniform_remesh(subject.mesh, h, 3);
    EXPECT_EQ(r.approximate_points, 0u);
  }
}

TEST(UniformRemesh, ThreeHoledTorusOfThePaper) {
  // Lee et al. 1998, Table 1: 11,776 triangles, 120 base triangles, uniform level 4 = 30,720 triangles.
  const IndexedMesh torus = test::smooth_three_holed_torus(4);
  ASSERT_EQ(torus.face_count(), 11016u);
  const Hierarchy h = build_hierarchy(torus);
  EXPECT_EQ(mesh_info(h.base).genus, 3);
  EXPECT_LE(h.base.face_count(), 120u);
  const RemeshResult r = uniform_remesh(torus, h, 4);
  EXPECT_EQ(r.mesh.face_count(), 256 * h.base.face_count());
  expect_watertight_like(r.mesh, torus);
}

TEST(AdaptiveRemesh, MeetsTheBoundCrackFree) {
  for (const test::MapsMesh& subject : test::maps_suite()) {
    SCOPED_TRACE(subject.name);
    const Hierarchy h = build_hierarchy(subject.mesh, {.feature_angle_degrees = subject.feature_angle});
    const RemeshResult r = adaptive_remesh(subject.mesh, h, {.tolerance = 0.005});
    EXPECT_TRUE(r.is_bound_met);
    EXPECT_LE(r.estimated_error, r.bound);
    EXPECT_DOUBLE_EQ(r.bound, 0.005 * largest_box_side(subject.mesh));
    expect_watertight_like(r.mesh, subject.mesh);
    // The guarantee, measured independently: every original vertex within ε·B of the remesh.
    const CompareResult c = compare(subject.mesh, r.mesh, {.samples = 1000, .per_vertex_error = true});
    for (Index v = 0; v < subject.mesh.vertex_count(); ++v) {
      EXPECT_LE(c.a_vertex_distance[v], r.bound * (1 + 1e-6) + 1e-12) << "vertex " << v;
    }
  }
}

TEST(AdaptiveRemesh, SliverTorusMeetsTheBoundBothWays) {
  // Triangles spanning 45° of the ring (see Hierarchy.KeepTrianglesInStarsOnASliverTorus): with every original
  // triangle in a base star, Π⁻¹ is continuous enough for E(t) to fall below the bound, and E(t) measures the
  // flat triangles' distance to the surface as well as the surface's to them.
  const IndexedMesh mesh = generate::torus(8, 64);
  const Hierarchy h = build_hierarchy(mesh, {.keep_triangles_in_stars = true});
  const RemeshResult r = adaptive_remesh(mesh, h, {.tolerance = 0.01});
  EXPECT_TRUE(r.is_bound_met);
  EXPECT_EQ(r.approximate_points, 0u);
  EXPECT_LT(r.mesh.face_count(), mesh.face_count());
  expect_watertight_like(r.mesh, mesh);
  const CompareResult c = compare(mesh, r.mesh, {.samples = 20000, .per_vertex_error = true});
  for (Index v = 0; v < mesh.vertex_count(); ++v) EXPECT_LE(c.a_vertex_distance[v], r.bound * (1 + 1e-6)) << v;
  EXPECT_LE(c.b_to_a.max, r.bound * 1.1);
}

TEST(AdaptiveRemesh, TighterToleranceRefinesMore) {
  const test::MapsMesh subject = test::maps_suite()[2];
  const Hierarchy h = build_hierarchy(subject.mesh);
  const RemeshResult coarse = adaptive_remesh(subject.mesh, h, {.tolerance = 0.02});
  const RemeshResult fine = adaptive_remesh(subject.mesh, h, {.tolerance = 0.002});
  EXPECT_GT(fine.mesh.face_count(), coarse.mesh.face_count());
  EXPECT_GT(fine.max_level, coarse.max_level);
  EXPECT_LE(fine.estimated_error, fine.bound);
}

TEST(AdaptiveRemesh, MaxLevelStopsAndSaysSo) {
  const test::MapsMesh subject = test::maps_suite()[0];
  const Hierarchy h = build_hierarchy(subject.mesh);
  const RemeshResult r = adaptive_remesh(subject.mesh, h, {.tolerance = 1e-6, .max_level = 1});
  EXPECT_EQ(r.max_level, 1);
  EXPECT_FALSE(r.is_bound_met);
  EXPECT_GT(r.estimated_error, r.bound);
  expect_watertight_like(r.mesh, subject.mesh);
}

TEST(Remesh, RejectsBadSettings) {
  const test::MapsMesh subject = test::maps_suite()[0];
  const Hierarchy h = build_hierarchy(subject.mesh);
  EXPECT_THROW((void)uniform_remesh(subject.mesh, h, -1), InvalidInput);
  EXPECT_THROW((void)uniform_remesh(subject.mesh, h, 11), InvalidInput);
  EXPECT_THROW((void)adaptive_remesh(subject.mesh, h, {.tolerance = 0}), InvalidInput);
  EXPECT_THROW((void)adaptive_remesh(subject.mesh, h, {.tolerance = 0.01, .max_level = 17}), InvalidInput);
}

}  // namespace
}  // namespace meshlod::maps
