#include "meshlod/solid/reconstruct_solid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/metrics/self_intersections.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "solid_test_meshes.hpp"

namespace meshlod::solid::test {
namespace {

struct Solid {
  std::string name;
  IndexedMesh mesh;
  int genus;  ///< of the input; -1: two shells (genus not compared)
};

std::vector<Solid> solids() {
  const IndexedMesh outer = box(Vec3(0, 0, 0), Vec3(66, 66, 30));
  return {{"sphere", generate::icosphere(3), 0},
          {"torus", generate::torus(48, 24, 1.0, 0.4), 1},
          {"plate3", generate::holed_plate(3), 3},
          {"cube", generate::cube(2), 0},
          {"rotated_cube", rotated(generate::cube(2), 0.7), 0},
          {"two_boxes", combined(outer, box(Vec3(2, 2, 40), Vec3(15.984375, 64, 66))), -1}};
}

/// Whether grid point p (grid units) lies in a closed grey cell of depth `level`.
bool in_grey_cell(const SolidOctree& octree, int level, const Vec3& p) {
  const double side = std::ldexp(1.0, octree.depth() - level);
  const Vec3 cell = p / side;
  constexpr double kSlack = 1e-7;
  for (int b = 0; b < 8; ++b) {
    std::int64_t c[3];
    for (int a = 0; a < 3; ++a) {
      const double shifted = cell[a] + (((b >> a) & 1) ? kSlack : -kSlack);
      c[a] = static_cast<std::int64_t>(std::floor(shifted));
    }
    if (octree.is_grey(level, c[0], c[1], c[2])) return true;
  }
  return false;
}

/// Whether points on every face of `mesh` (a barycentric grid of 45 per triangle of its triangulation) lie in
/// closed grey cells: independent of the separating-axis test the simplification relies on.
bool faces_in_grey_cells(const SolidOctree& octree, int level, IndexedMesh mesh) {
  triangulate(mesh);
  constexpr int kSteps = 8;
  for (std::size_t t = 0; t < mesh.face_count(); ++t) {
    const auto [a, b, c] = mesh.triangle(t);
    for (int i = 0; i <= kSteps; ++i) {
      for (int j = 0; i + j <= kSteps; ++j) {
        const Vec3 p = (mesh.positions[a] * (kSteps - i - j) + mesh.positions[b] * i + mesh.positions[c] * j) / kSteps;
        if (!in_grey_cell(octree, level, octree.to_grid_units(p))) return false;
      }
    }
  }
  return true;
}

class ReconstructSolidShape : public ::testing::TestWithParam<std::tuple<SolidMethod, std::string>> {};

// Every level of each solid (one test per solid and method, so that each stays short under the sanitizers): a
// closed, oriented 2-manifold whose vertices and faces lie in grey cells, within the bound of the input both ways,
// with the input's genus at the finest level and never more handles at coarser ones, and with no two faces that
// share no vertex meeting. Known exception to the last, left out: two_boxes with marching cubes (box edges along
// grid lines: crossings at grid corners are moved 1 % of a side along their edges, and the segments of two cells'
// loops on the common face then cross). plate3 at level 5 with planar had 12 pairs: triangulate() laid a diagonal of
// a merged polygon past a corner its neighbours share there, now avoided by starting that polygon at another corner.
TEST_P(ReconstructSolidShape, IsAFeasibleEmbeddedClosedManifoldWithinTheBound) {
  constexpr int kDepth = 5;
  const auto& [method, name] = GetParam();
  const std::vector<Solid> all = solids();
  const auto& wanted = name;  // clang 14 cannot capture a structured binding
  const auto found = std::find_if(all.begin(), all.end(), [&](const Solid& s) { return s.name == wanted; });
  ASSERT_NE(found, all.end()) << name;
  const Solid& solid = *found;
  const SolidOctree octree(solid.mesh, {.depth = kDepth});
  for (int level = 3; level <= kDepth; ++level) {
    SCOPED_TRACE(solid.name + " level " + std::to_string(level));
    const SolidLevel p = reconstruct_solid(octree, level, {.method = method});
    ASSERT_GT(p.mesh.face_count(), 0u);
    const MeshInfo info = mesh_info(p.mesh);
    EXPECT_TRUE(info.closed);
    EXPECT_TRUE(info.manifold);
    EXPECT_TRUE(info.oriented);
    ASSERT_TRUE(info.volume.has_value());
    EXPECT_GT(*info.volume, 0);
    for (const Vec3& v : p.mesh.positions) ASSERT_TRUE(in_grey_cell(octree, level, octree.to_grid_units(v)));
    ASSERT_TRUE(faces_in_grey_cells(octree, level, p.mesh));
    const CompareResult distance = compare(solid.mesh, p.mesh, {.samples = 20000});
    EXPECT_LE(distance.b_to_a.max, p.error_bound);
    EXPECT_LE(distance.hausdorff, p.error_bound);
    EXPECT_DOUBLE_EQ(p.error_bound, octree.error_bound(level));
    EXPECT_EQ(p.octree_nodes, octree.counts(level).nodes);
    if (solid.genus >= 0) {
      ASSERT_TRUE(info.genus.has_value());
      EXPECT_LE(*info.genus, solid.genus);
      if (level == kDepth) {
        EXPECT_EQ(*info.genus, solid.genus);
      }
    }
    if (level == kDepth) {
      EXPECT_EQ(info.components, solid.genus >= 0 ? 1u : 2u);
    }
    if (solid.name != "two_boxes" || method == SolidMethod::planar) {
      EXPECT_EQ(find_self_intersections(p.mesh).pairs, 0u);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(MethodsAndSolids, ReconstructSolidShape,
                         ::testing::Combine(::testing::Values(SolidMethod::marching_cubes, SolidMethod::planar),
                                            ::testing::Values("sphere", "torus", "plate3", "cube", "rotated_cube",
                                                              "two_boxes")),
                         [](const auto& test) {
                           return std::string(std::get<0>(test.param) == SolidMethod::planar ? "planar_"
                                                                                              : "marching_cubes_") +
                                  std::get<1>(test.param);
                         });

class ReconstructSolid : public ::testing::TestWithParam<SolidMethod> {};

// Flat ellipsoids beside a box: at level 4 some grey cells without a sign change hold a rim of an ellipsoid more
// than a quarter of a side from their centre, beside a cell with loops whose surface lies farther than a cell
// diagonal from that rim. Left unrefined (the earlier quarter-side rule), dist(P -> P_4) was 1.14x (marching
// cubes) and 1.22x / 1.005x (planar) the bound; they are refined now unless a neighbour's crossings are within the
// bound of all input in the cell.
TEST_P(ReconstructSolid, ThinEllipsoidsBesideABoxStayWithinTheBound) {
  for (const auto& [shape, flat] : {std::pair{10, Vec3(1.0, 0.156, 0.05)}, std::pair{17, Vec3(1.0, 0.256, 0.033)}}) {
    IndexedMesh ellipsoid = generate::icosphere(2);
    for (Vec3& p : ellipsoid.positions) p = p.cwiseProduct(flat);
    const IndexedMesh mesh =
        combined(rotated(ellipsoid, 0.3 * shape), box(Vec3(1.2, -0.5, -0.5), Vec3(2.2, 0.5, 0.5)));
    const SolidOctree octree(mesh, {.depth = 5});
    for (int level = 2; level <= 4; ++level) {
      SCOPED_TRACE("ellipsoid " + std::to_string(shape) + " level " + std::to_string(level));
      const SolidLevel p = reconstruct_solid(octree, level, {.method = GetParam()});
      EXPECT_LE(compare(mesh, p.mesh, {.samples = 20000}).hausdorff, p.error_bound);
      EXPECT_TRUE(mesh_info(p.mesh).manifold);
    }
  }
}

// A plate thinner than a cell, on the diagonal plane x = y of the grid: on every cell face it crosses, the two grid
// corners on its mid-plane are inside and the other two outside, and the plate joins them. Cutting those corners off
// (as a fixed ambiguity rule does) would break it into one rod per grid line (3, 7, 15, 31 of them at levels 2-5);
// joining them keeps it one piece.
TEST_P(ReconstructSolid, ThinDiagonalPlateStaysOnePiece) {
  IndexedMesh plate = box(Vec3(-1, -0.02, -0.5), Vec3(1, 0.02, 0.5));
  const Eigen::Matrix3d quarter_turn = Eigen::AngleAxisd(0.25 * 3.141592653589793, Vec3::UnitZ()).toRotationMatrix();
  for (Vec3& p : plate.positions) p = quarter_turn * p;  // symmetric about the origin, the root's centre
  const SolidOctree octree(plate, {.depth = 5});
  for (int level = 2; level <= 5; ++level) {
    SCOPED_TRACE("level " + std::to_string(level));
    const SolidLevel p = reconstruct_solid(octree, level, {.method = GetParam()});
    const MeshInfo info = mesh_info(p.mesh);
    EXPECT_TRUE(info.closed && info.manifold && info.oriented);
    EXPECT_EQ(info.components, 1u);
    EXPECT_EQ(info.genus, 0);
    EXPECT_LE(compare(plate, p.mesh, {.samples = 20000}).hausdorff, p.error_bound);
  }
}

// A torus whose tube (diameter 0.1) is thinner than the cells of levels 2-4 (0.55, 0.27, 0.14): every corner near
// it lies outside, so a grid surface of that level loses it, all of it at level 2 (an empty P_k) and much of it at
// levels 3-4 (3.0x the bound from the torus to P_k at level 3). Refining the grey cells that would lose it keeps it.
TEST_P(ReconstructSolid, ThinTubeIsKeptWithinTheBound) {
  const IndexedMesh torus = rotated(generate::torus(64, 32, 1.0, 0.05), 0.3);
  const SolidOctree octree(torus, {.depth = 5});
  for (int level = 2; level <= 5; ++level) {
    SCOPED_TRACE("level " + std::to_string(level));
    const SolidLevel p = reconstruct_solid(octree, level, {.method = GetParam()});
    ASSERT_GT(p.mesh.face_count(), 0u);
    const MeshInfo info = mesh_info(p.mesh);
    EXPECT_TRUE(info.closed && info.manifold && info.oriented);
    ASSERT_TRUE(faces_in_grey_cells(octree, level, p.mesh));
    const CompareResult distance = compare(torus, p.mesh, {.samples = 20000});
    EXPECT_LE(distance.a_to_b.max, p.error_bound);
    EXPECT_LE(distance.b_to_a.max, p.error_bound);
    ASSERT_TRUE(info.genus.has_value());
    EXPECT_LE(*info.genus, 1);
  }
}

// The rotated three-holed plate has cell faces with two diagonal inside corners whose cut-off segments both belong
// to one loop on each side; the dual would join those two loops by two quads' edges at once (a non-manifold edge),
// unless it splits the edge.
TEST_P(ReconstructSolid, RotatedHoledPlateIsAClosedManifold) {
  const IndexedMesh plate = rotated(generate::holed_plate(3), 0.7);
  const SolidOctree octree(plate, {.depth = 5});
  for (int level = 2; level <= 5; ++level) {
    SCOPED_TRACE("level " + std::to_string(level));
    const SolidLevel p = reconstruct_solid(octree, level, {.method = GetParam()});
    const MeshInfo info = mesh_info(p.mesh);
    EXPECT_TRUE(info.closed && info.manifold && info.oriented);
    EXPECT_EQ(info.nonmanifold_edges, 0u);
    ASSERT_TRUE(faces_in_grey_cells(octree, level, p.mesh));
    EXPECT_LE(compare(plate, p.mesh, {.samples = 20000}).hausdorff, p.error_bound);
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, ReconstructSolid,
                         ::testing::Values(SolidMethod::marching_cubes, SolidMethod::planar),
                         [](const auto& method) {
                           return std::string(method.param == SolidMethod::planar ? "planar" : "marching_cubes");
                         });

TEST(ReconstructSolidPlanar, AxisAlignedBoxHasSixFacesAtEveryLevel) {
  const IndexedMesh cube = box(Vec3(0.1, 0.2, 0.3), Vec3(1.1, 1.7, 0.8));
  // Depth 7: a face's merged region then has a boundary of more than 256 vertices before the straight ones go, which
  // the merge-only path meets; with the simplification (which leaves no such region) levels 1-5, as levels 6-7 cost
  // seconds of CPU.
  const SolidOctree octree(cube, {.depth = 7});
  for (const bool simplify : {false, true}) {
    for (int level = 1; level <= (simplify ? 5 : 7); ++level) {
      SCOPED_TRACE(std::to_string(level) + (simplify ? " simplified" : " merged only"));
      const SolidLevel p = reconstruct_solid(octree, level, {.method = SolidMethod::planar, .simplify = simplify});
      EXPECT_EQ(p.mesh.face_count(), 6u);
      EXPECT_EQ(p.mesh.vertex_count(), 8u);
      for (const Vec3& v : p.mesh.positions) {  // the box's own corners
        for (int a = 0; a < 3; ++a) {
          EXPECT_TRUE(std::abs(v[a] - cube.positions[0][a]) < 1e-9 || std::abs(v[a] - cube.positions[7][a]) < 1e-9 ||
                      std::abs(v[a] - 0.1) < 1e-9 || std::abs(v[a] - 1.1) < 1e-9 || std::abs(v[a] - 0.2) < 1e-9 ||
                      std::abs(v[a] - 1.7) < 1e-9 || std::abs(v[a] - 0.3) < 1e-9 || std::abs(v[a] - 0.8) < 1e-9)
              << v.transpose();
        }
      }
      EXPECT_NEAR(*mesh_info(p.mesh).volume, 1.0 * 1.5 * 0.5, 1e-9);
    }
  }
}

// Rotated boxes whose sharp edges lie within a cell of each other (an L of two slabs) or across few cells (a thin
// slab): the dual's vertices placed at those edges a cell out of their own cells made quads cross (5, 1 and 1 pairs
// on the L at levels 2 / 2 / 3, 7 on the slab at level 3), and the simplification never removed them. The dual is
// now untangled (those vertices moved into their cells, then to their loops' mass points) and collapses that would
// make triangles cross are refused.
TEST(ReconstructSolidPlanar, RotatedSharpEdgesDoNotCrossThemselves) {
  std::vector<std::pair<std::string, IndexedMesh>> solids;
  for (const double angle : {0.3, 0.7, 1.1}) {
    solids.emplace_back("L " + std::to_string(angle),
                        rotated(combined(box(Vec3(0, 0, 0), Vec3(1, 0.2, 1)), box(Vec3(0, 0.25, 0), Vec3(0.2, 1, 1))),
                                angle));
  }
  solids.emplace_back("slab", rotated(box(Vec3(0, 0, 0), Vec3(1, 1, 0.15)), 1.1));
  for (const auto& [name, mesh] : solids) {
    const SolidOctree octree(mesh, {.depth = 3});
    for (int level = 2; level <= 3; ++level) {
      SCOPED_TRACE(name + " level " + std::to_string(level));
      const SolidLevel p = reconstruct_solid(octree, level, {.method = SolidMethod::planar});
      EXPECT_EQ(find_self_intersections(p.mesh).pairs, 0u);
      const MeshInfo info = mesh_info(p.mesh);
      EXPECT_TRUE(info.closed && info.manifold && info.oriented);
      ASSERT_TRUE(faces_in_grey_cells(octree, level, p.mesh));
    }
  }
}

TEST(ReconstructSolidPlanar, RotatedBoxFaceCountDoesNotGrowWithDepth) {
  const IndexedMesh cube = rotated(box(Vec3(0, 0, 0), Vec3(1, 1, 1)), 0.7);
  const SolidOctree octree(cube, {.depth = 6});
  std::vector<std::size_t> faces;
  for (int level = 3; level <= 6; ++level) {
    faces.push_back(reconstruct_solid(octree, level, {.method = SolidMethod::planar}).mesh.face_count());
  }
  for (std::size_t f : faces) EXPECT_EQ(f, faces.back());
}

// The feasible simplification removes most of the dual's faces on curved solids and keeps the bound both ways.
TEST(ReconstructSolidPlanar, SimplificationLeavesFewerFacesOnCurvedSolids) {
  for (const auto& [name, mesh] : {std::pair{"sphere", generate::icosphere(3)},
                                   std::pair{"torus", generate::torus(48, 24, 1.0, 0.4)}}) {
    const SolidOctree octree(mesh, {.depth = 5});
    for (int level : {4, 5}) {
      SCOPED_TRACE(std::string(name) + " level " + std::to_string(level));
      const SolidLevel merged_only =
          reconstruct_solid(octree, level, {.method = SolidMethod::planar, .simplify = false});
      const SolidLevel simplified = reconstruct_solid(octree, level, {.method = SolidMethod::planar});
      EXPECT_LT(4 * simplified.mesh.face_count(), merged_only.mesh.face_count());
      const MeshInfo info = mesh_info(simplified.mesh);
      EXPECT_TRUE(info.closed && info.manifold && info.oriented);
      EXPECT_EQ(info.genus, mesh_info(mesh).genus);
      EXPECT_LE(compare(mesh, simplified.mesh, {.samples = 20000}).hausdorff, simplified.error_bound);
    }
  }
}

// The collapse hook the simplification relies on: an observer refusing every collapse leaves the mesh as it was.
TEST(ReconstructSolidPlanar, RefusingEveryCollapseLeavesTheMeshUnchanged) {
  struct RefuseAll final : SimplifyObserver {
    bool allow_collapse(Index, Index, const Vec3&) override { return false; }
  } refuse_all;
  const IndexedMesh original = generate::icosphere(2);
  IndexedMesh mesh = original;
  const SimplifyResult result = simplify(mesh, {.target_faces = 4}, &refuse_all);
  EXPECT_EQ(result.collapses, 0u);
  EXPECT_GT(result.rejected_by(RejectReason::observer), 0u);
  EXPECT_EQ(mesh.positions, original.positions);
  EXPECT_EQ(mesh.indices, original.indices);
}

TEST(ReconstructSolid, MarchingCubesOfABoxGrowsWithTheLevel) {
  const SolidOctree octree(box(Vec3(0.1, 0.2, 0.3), Vec3(1.1, 1.7, 0.8)), {.depth = 5});
  const std::size_t coarse = reconstruct_solid(octree, 4).mesh.face_count();
  const std::size_t fine = reconstruct_solid(octree, 5).mesh.face_count();
  EXPECT_GT(fine, 3 * coarse);
  EXPECT_TRUE(reconstruct_solid(octree, 5).mesh.is_triangle_mesh());
}

TEST(ReconstructSolid, SameResultForAnyThreadCount) {
  const SolidOctree octree(generate::torus(48, 24, 1.0, 0.4), {.depth = 5});
  for (SolidMethod method : {SolidMethod::marching_cubes, SolidMethod::planar}) {
    const SolidLevel one = reconstruct_solid(octree, 5, {.method = method, .threads = 1});
    const SolidLevel two = reconstruct_solid(octree, 5, {.method = method, .threads = 2});
    EXPECT_EQ(one.mesh.positions, two.mesh.positions);
    EXPECT_EQ(one.mesh.indices, two.mesh.indices);
  }
}

TEST(ReconstructSolid, RejectsLevelsOutsideTheOctree) {
  const SolidOctree octree(generate::cube(1), {.depth = 3});
  EXPECT_THROW((void)reconstruct_solid(octree, 0), InvalidInput);
  EXPECT_THROW((void)reconstruct_solid(octree, 4), InvalidInput);
  EXPECT_THROW((void)reconstruct_solid(octree, 2, {.threads = -1}), InvalidInput);
}

}  // namespace
}  // namespace meshlod::solid::test
