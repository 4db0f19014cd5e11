#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "meshlod/io/mesh_io.hpp"
#include "meshlod/maps/remesh.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"

namespace meshlod::maps {
namespace {

// Lee et al. 1998, Table 1, on libcgal-demo's fandisk.off (MESHLOD_DATA_CACHE/cgal/fandisk.off): 168 base
// triangles, 3,430 triangles at ε = 1 % and 1,130 at 5 %. Ours must be no larger, within the bound.
TEST(MapsRealData, FandiskAgainstThePaper) {
  const char* cache = std::getenv("MESHLOD_DATA_CACHE");
  if (cache == nullptr) GTEST_SKIP() << "MESHLOD_DATA_CACHE not set";
  const std::filesystem::path file = std::filesystem::path(cache) / "cgal" / "fandisk.off";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " missing";
  const IndexedMesh fandisk = read_mesh(file);
  const Hierarchy h = build_hierarchy(fandisk, {.feature_angle_degrees = 75});
  EXPECT_LE(h.base.face_count(), 168u);
  EXPECT_EQ(mesh_info(h.base).genus, mesh_info(fandisk).genus);
  // Feature paths are straightened by arc length on both of their sides (10 folds were left when z^a placed them).
  EXPECT_EQ(h.folded_triangles, 0u);
  for (const auto& [tolerance, paper_faces] : {std::pair{0.01, 3430u}, std::pair{0.05, 1130u}}) {
    SCOPED_TRACE(tolerance);
    const RemeshResult r = adaptive_remesh(fandisk, h, {.tolerance = tolerance});
    EXPECT_TRUE(r.is_bound_met);
    EXPECT_LE(r.mesh.face_count(), paper_faces);
    const MeshInfo info = mesh_info(r.mesh);
    EXPECT_TRUE(info.closed && info.manifold && info.oriented);
    const CompareResult c = compare(fandisk, r.mesh, {.samples = 20000, .per_vertex_error = true});
    for (const float d : c.a_vertex_distance) EXPECT_LE(d, r.bound * (1 + 1e-6));
  }
}

// libcgal-demo's joint.off at a 45° cone: a base of nearly the input's size, with slivers whose vertices map up to
// three base triangles past a star's rim. Π⁻¹ left gaps there (points placed on a nearest triangle, where E(t)
// does not shrink with t) until the extended charts reached three rings; refinement used to fill those regions
// down to level 12 for minutes; it stops at its budget of max(16 · input faces, 2^16) domain triangles, crack-free.
TEST(MapsRealData, JointRefinementStopsAtItsBudgetAndStaysCrackFree) {
  const char* cache = std::getenv("MESHLOD_DATA_CACHE");
  if (cache == nullptr) GTEST_SKIP() << "MESHLOD_DATA_CACHE not set";
  const std::filesystem::path file = std::filesystem::path(cache) / "cgal" / "joint.off";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " missing";
  const IndexedMesh joint = read_mesh(file);
  const Hierarchy h = build_hierarchy(joint, {.max_normal_cone_degrees = 45});
  const RemeshResult r = adaptive_remesh(joint, h, {.tolerance = 0.01, .max_level = 12});
  const std::size_t budget = std::max<std::size_t>(16 * joint.face_count(), std::size_t{1} << 16);
  // Leaves are at most the nodes; closure after the budget adds a bounded layer.
  EXPECT_LT(r.mesh.face_count(), 2 * budget);
  EXPECT_EQ(r.approximate_points, 0u);
  const MeshInfo info = mesh_info(r.mesh);
  EXPECT_TRUE(info.closed && info.manifold && info.oriented);
  EXPECT_EQ(info.genus, mesh_info(joint).genus);
}

}  // namespace
}  // namespace meshlod::maps
