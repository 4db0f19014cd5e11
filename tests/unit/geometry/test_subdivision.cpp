#include "meshlod/geometry/subdivision.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "test_meshes.hpp"

namespace meshlod::geometry {
namespace {

/// A closed polygon mesh of quads, triangles and pentagons: a pentagonal prism whose sides are quads, one of them
/// split into two triangles.
IndexedMesh pentagonal_prism() {
  IndexedMesh mesh;
  for (int z = 0; z < 2; ++z) {
    for (int i = 0; i < 5; ++i) {
      const double a = 2 * M_PI * i / 5;
      mesh.positions.emplace_back(std::cos(a), std::sin(a), 1.5 * z);
    }
  }
  auto add = [&](std::initializer_list<Index> face) {
    if (mesh.face_offsets.empty()) mesh.face_offsets.push_back(0);
    mesh.indices.insert(mesh.indices.end(), face);
    mesh.face_offsets.push_back(static_cast<Index>(mesh.indices.size()));
  };
  add({4, 3, 2, 1, 0});
  add({5, 6, 7, 8, 9});
  for (Index i = 0; i < 5; ++i) {
    const Index j = (i + 1) % 5;
    if (i == 2) {
      add({i, j, j + 5});
      add({i, j + 5, i + 5});
    } else {
      add({i, j, j + 5, i + 5});
    }
  }
  return mesh;
}

/// Validates a subdivided mesh against the input's topology: Euler characteristic, boundary loops, manifoldness.
void expect_same_topology(const IndexedMesh& input, const IndexedMesh& output) {
  IndexedMesh a = input, b = output;
  triangulate(a);
  triangulate(b);
  check_consistent(b);
  const Connectivity ta(a), tb(b);
  EXPECT_EQ(tb.euler_characteristic(), ta.euler_characteristic());
  EXPECT_EQ(tb.boundary_loops().size(), ta.boundary_loops().size());
  EXPECT_TRUE(tb.nonmanifold_edges().empty());
  EXPECT_TRUE(tb.nonmanifold_vertices().empty());
  EXPECT_EQ(tb.face_components().count, ta.face_components().count);
}

TEST(Loop, CountsAndTopologyOverTheSuite) {
  for (const auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    const Connectivity topology(known.mesh);
    IndexedMesh mesh = known.mesh;
    const auto result = subdivide(mesh, {.scheme = SubdivisionScheme::loop, .iterations = 2});
    const std::size_t v1 = known.mesh.vertex_count() + topology.edge_count(), f1 = 4 * known.mesh.face_count();
    const std::size_t e1 = 2 * topology.edge_count() + 3 * known.mesh.face_count();
    EXPECT_EQ(result.vertices_after, v1 + e1);
    EXPECT_EQ(result.faces_after, 4 * f1);
    EXPECT_EQ(mesh.face_count(), 4 * f1);
    expect_same_topology(known.mesh, mesh);
  }
}

TEST(Loop, PlanarMeshesStayPlanarAndBoundariesStayOnTheirLines) {
  IndexedMesh grid = generate::grid(6, 4, 3.0, 2.0);
  subdivide(grid, {.iterations = 3});
  for (const Vec3& p : grid.positions) {
    EXPECT_EQ(p.z(), 0.0);
    EXPECT_GE(p.x(), -1e-12);
    EXPECT_LE(p.x(), 3 + 1e-12);
  }
  // The rim is a cubic B-spline: the grid's corners (two boundary edges, the 1-6-1 rule) are rounded off, but the
  // rim stays exactly straight away from them: on x in [1, 2] the bottom rim keeps all its 2·8 + 1 points at y = 0.
  int rim = 0;
  for (const Vec3& p : grid.positions) rim += p.y() == 0.0 && p.x() >= 1 - 1e-12 && p.x() <= 2 + 1e-12;
  EXPECT_EQ(rim, 17);
}

TEST(Loop, LimitPositionsAreInvariantUnderSubdivision) {
  // The limit point of an old vertex does not change when the mesh is subdivided first: an exact check of both the
  // vertex rules and the limit masks, on closed meshes and with boundaries.
  for (IndexedMesh input : {generate::icosphere(1), generate::grid(4, 3), generate::torus(8, 5)}) {
    IndexedMesh limit = input;
    project_to_loop_limit(limit);
    IndexedMesh refined = input;
    subdivide(refined, {.iterations = 2, .limit_positions = true});
    for (std::size_t v = 0; v < input.vertex_count(); ++v) {
      EXPECT_LT((refined.positions[v] - limit.positions[v]).norm(), 1e-12) << "vertex " << v;
    }
  }
}

TEST(Loop, ConvergesToTheSphere) {
  IndexedMesh mesh = generate::icosphere(2);
  subdivide(mesh, {.iterations = 2, .limit_positions = true});
  for (const Vec3& p : mesh.positions) EXPECT_NEAR(p.norm(), 1.0, 0.03);  // Loop shrinks icosphere(2) by 2.4 %
}

TEST(Loop, CreasesKeepTheCubesEdgesAndCorners) {
  const IndexedMesh cube = generate::cube(2);
  IndexedMesh mesh = cube;
  const auto result = subdivide(mesh, {.iterations = 2, .crease_angle_degrees = 60});
  EXPECT_EQ(result.crease_edges, 12u * 2);
  int on_edges = 0;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vec3& p = mesh.positions[v];
    int extreme = 0;
    for (int k = 0; k < 3; ++k) extreme += std::abs(p[k]) < 1e-12 || std::abs(p[k] - 1) < 1e-12;
    on_edges += extreme >= 2;
    EXPECT_GE(p.minCoeff(), -1e-12);
    EXPECT_LE(p.maxCoeff(), 1 + 1e-12);
  }
  // Every vertex on the cube's 12 edges (2 × 4 segments each after two levels) stays on them: 8 + 12 × 7.
  EXPECT_EQ(on_edges, 8 + 12 * 7);
  for (std::size_t v = 0; v < cube.vertex_count(); ++v) {
    if ((cube.positions[v].array() * (1 - cube.positions[v].array())).abs().maxCoeff() < 1e-12) {
      EXPECT_EQ(mesh.positions[v], cube.positions[v]);  // corners: three creases, fixed
    }
  }
}

TEST(Loop, ExplicitCreaseEdgesAndIgnoredPairs) {
  IndexedMesh mesh = generate::icosphere(0);
  const Index a = mesh.indices[0], b = mesh.indices[1];
  const auto result = subdivide(mesh, {.crease_edges = {{a, b}, {b, a}, {0, 0}}});
  EXPECT_EQ(result.crease_edges, 1u);
  EXPECT_EQ(result.ignored_creases, 1u);  // (0, 0) is no edge; (a, b) and (b, a) are one
  EXPECT_THROW(subdivide(mesh, {.crease_edges = {{0, 1u << 30}}}), InvalidInput);
}

TEST(Loop, IsDeterministicAndCarriesMaterials) {
  IndexedMesh a = generate::torus(10, 6);
  a.face_materials.assign(a.face_count(), 0);
  a.face_materials[3] = 1;
  a.material_names = {"a", "b"};
  IndexedMesh b = a;
  subdivide(a, {.iterations = 2});
  subdivide(b, {.iterations = 2});
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.indices, b.indices);
  ASSERT_EQ(a.face_materials.size(), a.face_count());
  for (std::size_t f = 0; f < a.face_count(); ++f) EXPECT_EQ(a.face_materials[f], f / 16 == 3 ? 1 : 0);
  check_consistent(a);
}

TEST(Loop, AnOutputBeyond32BitIndicesIsRefusedWithTheMeshUntouched) {
  for (const SubdivisionScheme scheme : {SubdivisionScheme::loop, SubdivisionScheme::butterfly}) {
    IndexedMesh mesh = generate::icosphere(1);
    mesh.normals = mesh.positions;
    mesh.face_materials.assign(mesh.face_count(), 0);
    mesh.material_names = {"stone"};
    const IndexedMesh before = mesh;
    EXPECT_THROW(subdivide(mesh, {.scheme = scheme, .iterations = 20}), InvalidInput);  // 80·4^20 faces
    EXPECT_EQ(mesh.positions, before.positions);
    EXPECT_EQ(mesh.indices, before.indices);
    EXPECT_EQ(mesh.normals, before.normals);
    EXPECT_EQ(mesh.face_materials, before.face_materials);
    IndexedMesh output = generate::torus(8, 4);
    EXPECT_THROW(subdivide(before, output, {.scheme = scheme, .iterations = 20}), InvalidInput);
    check_consistent(output);
  }
}

TEST(Loop, AMeshWithoutFacesIsLeftAsItIsHoweverManyIterations) {
  IndexedMesh points;
  points.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (const SubdivisionScheme scheme : {SubdivisionScheme::loop, SubdivisionScheme::butterfly}) {
    IndexedMesh mesh = points;
    subdivide(mesh, {.scheme = scheme, .iterations = 1'000'000'000});  // would allocate per level, or loop for long
    EXPECT_EQ(mesh.positions, points.positions);
    EXPECT_EQ(mesh.face_count(), 0u);
  }
}

TEST(Loop, WritingIntoAReusedOutputEqualsInPlace) {
  // One output mesh for every call, so later calls reuse the capacity left by larger and smaller earlier ones.
  IndexedMesh output;
  auto check = [&](const IndexedMesh& input, const SubdivisionSettings& settings) {
    IndexedMesh in_place = input;
    const SubdivisionResult expected = subdivide(in_place, settings);
    const SubdivisionResult result = subdivide(input, output, settings);
    EXPECT_EQ(output.positions, in_place.positions);  // bit for bit
    EXPECT_EQ(output.indices, in_place.indices);
    EXPECT_EQ(output.face_offsets, in_place.face_offsets);
    EXPECT_EQ(output.face_materials, in_place.face_materials);
    EXPECT_EQ(result.faces_after, expected.faces_after);
    EXPECT_EQ(result.crease_edges, expected.crease_edges);
  };
  IndexedMesh torus = generate::torus(10, 6);
  torus.material_names = {"a", "b"};
  torus.face_materials.assign(torus.face_count(), 0);
  torus.face_materials[5] = 1;
  for (int iterations : {3, 1, 0, 2}) {
    SCOPED_TRACE(iterations);
    check(torus, {.iterations = iterations});
    check(generate::cube(2), {.iterations = iterations, .crease_angle_degrees = 45, .limit_positions = true});
    check(generate::holed_plate(1), {.iterations = iterations, .crease_edges = {{0, 1}, {1, 2}}});
    check(generate::bowtie(), {.iterations = iterations});
  }
  check(pentagonal_prism(), {.scheme = SubdivisionScheme::catmull_clark, .iterations = 2});
  check(torus, {.scheme = SubdivisionScheme::butterfly, .iterations = 1});
}

TEST(Loop, TriangleSoupAndIsolatedVerticesSubdivideLikeSeparateTriangles) {
  // Every edge of a soup is a boundary, so each triangle subdivides on its own; isolated vertices stay where they
  // are. With 2 000 of them no level fits in the output's buffers (LoopBuffers gives each its own), while the
  // triangles alone fit: the two placements are compared.
  IndexedMesh soup;
  std::vector<IndexedMesh> alone(3);
  for (Index t = 0; t < 3; ++t) {
    for (Index k = 0; k < 3; ++k) {
      const Vec3 p(t + 0.3 * k, 0.5 * k * k, 0.1 * t * k);
      soup.positions.push_back(p);
      soup.indices.push_back(3 * t + k);
      alone[t].positions.push_back(p);
      alone[t].indices.push_back(k);
    }
  }
  for (int i = 0; i < 2000; ++i) soup.positions.emplace_back(i, -1, 2);
  const IndexedMesh input = soup;
  subdivide(soup, {.iterations = 4});
  auto corners = [](const IndexedMesh& mesh) {
    std::vector<std::array<double, 9>> out;
    for (std::size_t f = 0; f < mesh.face_count(); ++f) {
      std::array<double, 9> c{};
      for (int k = 0; k < 3; ++k) {
        for (int d = 0; d < 3; ++d) c[3 * k + d] = mesh.positions[mesh.indices[3 * f + k]][d];
      }
      out.push_back(c);
    }
    return out;
  };
  std::vector<std::array<double, 9>> expected;
  for (IndexedMesh& mesh : alone) {
    subdivide(mesh, {.iterations = 4});
    const auto c = corners(mesh);
    expected.insert(expected.end(), c.begin(), c.end());
  }
  std::vector<std::array<double, 9>> got = corners(soup);
  ASSERT_EQ(got.size(), expected.size());
  std::sort(got.begin(), got.end());
  std::sort(expected.begin(), expected.end());
  for (std::size_t i = 0; i < got.size(); ++i) {
    for (int d = 0; d < 9; ++d) ASSERT_NEAR(got[i][d], expected[i][d], 1e-12) << i;
  }
  for (std::size_t v = 9; v < input.vertex_count(); ++v) EXPECT_EQ(soup.positions[v], input.positions[v]);
}

TEST(Butterfly, InterpolatesAndKeepsTopology) {
  for (const auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    IndexedMesh mesh = known.mesh;
    subdivide(mesh, {.scheme = SubdivisionScheme::butterfly, .iterations = 2});
    for (std::size_t v = 0; v < known.mesh.vertex_count(); ++v) EXPECT_EQ(mesh.positions[v], known.mesh.positions[v]);
    expect_same_topology(known.mesh, mesh);
  }
}

TEST(Butterfly, ApproachesTheSphereBetterThanMidpoints) {
  IndexedMesh mesh = generate::icosphere(1);
  subdivide(mesh, {.scheme = SubdivisionScheme::butterfly, .iterations = 1});
  double worst = 0;
  for (const Vec3& p : mesh.positions) worst = std::max(worst, std::abs(p.norm() - 1));
  // Edge midpoints of icosphere(1) sit ~2.5 % inside the sphere.
  EXPECT_LT(worst, 0.01);
  IndexedMesh grid = generate::grid(5, 5);
  subdivide(grid, {.scheme = SubdivisionScheme::butterfly, .iterations = 2});
  for (const Vec3& p : grid.positions) EXPECT_NEAR(p.z(), 0.0, 1e-12);
}

TEST(CatmullClark, QuadsTrianglesAndPentagons) {
  const IndexedMesh prism = pentagonal_prism();
  IndexedMesh mesh = prism;
  const auto result = subdivide(mesh, {.scheme = SubdivisionScheme::catmull_clark, .iterations = 2});
  // Level 1: one quad per corner (5 + 5 + 4·4 + 3 + 3 = 32); level 2: four per quad.
  EXPECT_EQ(result.faces_after, 4u * 32);
  for (std::size_t f = 0; f < mesh.face_count(); ++f) EXPECT_EQ(mesh.face_size(f), 4u);
  expect_same_topology(prism, mesh);
  IndexedMesh sphere = generate::icosphere(1);
  subdivide(sphere, {.scheme = SubdivisionScheme::catmull_clark, .iterations = 2});
  expect_same_topology(generate::icosphere(1), sphere);
  for (const Vec3& p : sphere.positions) EXPECT_NEAR(p.norm(), 0.95, 0.05);
}

TEST(CatmullClark, OpenGridStaysPlanarWithItsRimOnTheRim) {
  IndexedMesh grid = generate::grid(4, 4);
  subdivide(grid, {.scheme = SubdivisionScheme::catmull_clark, .iterations = 2});
  expect_same_topology(generate::grid(4, 4), grid);
  for (const Vec3& p : grid.positions) {
    EXPECT_NEAR(p.z(), 0.0, 1e-12);
    EXPECT_GE(p.x(), -1e-12);
    EXPECT_LE(p.x(), 1 + 1e-12);
  }
}

TEST(CatmullClark, CreasesSurviveSeveralLevels) {
  IndexedMesh cube = generate::cube(1);
  subdivide(cube, {.scheme = SubdivisionScheme::catmull_clark, .iterations = 3, .crease_angle_degrees = 60});
  // The corners are fixed and the cube's edges stay straight, so the bounding box is unchanged.
  const BoundingBox box = cube.bounding_box();
  EXPECT_LT((box.min - Vec3::Zero()).norm(), 1e-12);
  EXPECT_LT((box.max - Vec3::Ones()).norm(), 1e-12);
}

TEST(DooSabin, CountsAndTopologyOnClosedPolygonMeshes) {
  for (IndexedMesh input : {pentagonal_prism(), generate::icosphere(1), generate::torus(8, 6)}) {
    IndexedMesh mesh = input;
    subdivide(mesh, {.scheme = SubdivisionScheme::doo_sabin, .iterations = 1});
    const std::size_t edges = input.indices.size() / 2;  // every edge of a closed mesh has two corners
    EXPECT_EQ(mesh.vertex_count(), input.indices.size());
    EXPECT_EQ(mesh.face_count(), input.face_count() + edges + input.vertex_count());
    expect_same_topology(input, mesh);
  }
}

TEST(Sqrt3, CountsTopologyAndBoundaries) {
  for (const auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    IndexedMesh mesh = known.mesh;
    subdivide(mesh, {.scheme = SubdivisionScheme::sqrt3, .iterations = 2});
    EXPECT_EQ(mesh.face_count(), 9 * known.mesh.face_count());
    expect_same_topology(known.mesh, mesh);
  }
}

TEST(Subdivision, RejectsPolygonsForTriangleSchemesAndNegativeIterations) {
  IndexedMesh prism = pentagonal_prism();
  for (SubdivisionScheme scheme : {SubdivisionScheme::loop, SubdivisionScheme::butterfly, SubdivisionScheme::sqrt3}) {
    IndexedMesh mesh = prism;
    EXPECT_THROW(subdivide(mesh, {.scheme = scheme}), InvalidInput);
  }
  IndexedMesh mesh = generate::icosphere(0);
  EXPECT_THROW(subdivide(mesh, {.iterations = -1}), InvalidInput);
  const auto result = subdivide(mesh, {.iterations = 0});
  EXPECT_EQ(result.faces_after, 20u);
}

}  // namespace
}  // namespace meshlod::geometry
