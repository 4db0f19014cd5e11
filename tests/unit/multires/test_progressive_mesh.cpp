#include "meshlod/multires/progressive_mesh.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "meshlod/core/error.hpp"

#include "meshlod/metrics/mesh_info.hpp"
#include "multires/face_sets.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

using test::canonical;
using test::face_set;
using test::Tri;

class ProgressiveMeshSuite : public ::testing::TestWithParam<test::KnownMesh> {};

TEST_P(ProgressiveMeshSuite, FullResolutionIsTheInputExactly) {
  const auto& known = GetParam();
  ProgressiveMesh pm = ProgressiveMesh::build(known.mesh);
  ASSERT_EQ(pm.level(), pm.split_count());
  const IndexedMesh full = pm.mesh();
  ASSERT_EQ(full.face_count(), known.mesh.face_count());
  // Corner by corner, through the birth indices (faces keep their rotation in memory).
  for (std::size_t f = 0; f < full.face_count(); ++f) {
    const Tri in = known.mesh.triangle(pm.face_origin()[f]);
    const Tri out = full.triangle(f);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(pm.vertex_origin()[out[c]], in[c]) << "face " << f;
  }
  for (std::size_t v = 0; v < full.vertex_count(); ++v) {
    ASSERT_EQ(full.positions[v], known.mesh.positions[pm.vertex_origin()[v]]);
  }
}

TEST_P(ProgressiveMeshSuite, BaseIsTheSimplifiedMesh) {
  const auto& known = GetParam();
  ProgressiveMesh pm = ProgressiveMesh::build(known.mesh);
  IndexedMesh direct = known.mesh;
  simplify(direct, ProgressiveMeshSettings{}.simplify);
  const IndexedMesh base = pm.extract(0);
  EXPECT_EQ(base.indices, direct.indices);
  EXPECT_EQ(base.positions, direct.positions);
}

TEST_P(ProgressiveMeshSuite, EveryLevelIsTheDirectSimplificationToItsSize) {
  // With the target-independent collapse order, simplifying straight to a level's face count is a prefix of the
  // run the progressive mesh recorded: the same triangulation of the same input vertices.
  const auto& known = GetParam();
  ProgressiveMeshSettings settings;
  settings.simplify.target_independent_order = true;
  ProgressiveMesh pm = ProgressiveMesh::build(known.mesh, settings);
  const std::size_t n = pm.split_count();
  for (std::size_t k : {n / 7, n / 3, n - n / 5}) {
    const IndexedMesh level = pm.extract(k);
    IndexedMesh direct = known.mesh;
    SimplifySettings to_level = settings.simplify;
    to_level.target_faces = level.face_count();
    const SimplifyResult r = simplify(direct, to_level);
    ASSERT_EQ(direct.face_count(), level.face_count()) << known.name << " level " << k;
    EXPECT_EQ(face_set(direct, &r.vertex_origin), face_set(level, &pm.vertex_origin())) << known.name << " level " << k;
  }
}

TEST_P(ProgressiveMeshSuite, EveryLevelIsValidWithTheInputTopology) {
  const auto& known = GetParam();
  ProgressiveMesh pm = ProgressiveMesh::build(known.mesh);
  const std::size_t n = pm.split_count();
  for (std::size_t k : {std::size_t{0}, n / 7, n / 3, n / 2, n - n / 5, n}) {
    const IndexedMesh m = pm.extract(k);
    ASSERT_EQ(m.face_count(), pm.face_count(k));
    const MeshInfo info = mesh_info(m);
    EXPECT_TRUE(info.manifold) << known.name << " level " << k;
    EXPECT_EQ(info.euler_characteristic, known.euler_characteristic) << known.name << " level " << k;
    EXPECT_EQ(info.degenerate_faces, 0u);
    EXPECT_EQ(info.unreferenced_vertices, 0u);
  }
}

TEST_P(ProgressiveMeshSuite, CoarsenIsTheInverseOfRefine) {
  ProgressiveMesh pm = ProgressiveMesh::build(GetParam().mesh);
  const std::size_t n = pm.split_count();
  for (std::size_t k : {std::size_t{0}, n / 3, n - 1}) {
    pm.set_level(k);
    const IndexedMesh before = pm.mesh();
    const std::size_t step = std::max<std::size_t>(1, n / 4);
    const std::size_t up = pm.refine(step);
    EXPECT_EQ(pm.level(), k + up);
    EXPECT_EQ(pm.coarsen(up), up);
    const IndexedMesh after = pm.mesh();
    EXPECT_EQ(after.indices, before.indices);
    EXPECT_EQ(after.positions, before.positions);
    // and refine ∘ coarsen
    const std::size_t down = pm.coarsen(step);
    pm.refine(down);
    EXPECT_EQ(pm.mesh().indices, before.indices);
  }
}

TEST_P(ProgressiveMeshSuite, LevelQueries) {
  ProgressiveMesh pm = ProgressiveMesh::build(GetParam().mesh);
  const std::size_t n = pm.split_count();
  EXPECT_EQ(pm.level_for_faces(0), 0u);
  EXPECT_EQ(pm.level_for_faces(pm.face_count(n)), n);
  EXPECT_EQ(pm.level_for_faces(pm.face_count(n / 2)), n / 2);
  EXPECT_EQ(pm.level_for_vertices(pm.vertex_count(n / 3)), n / 3);
  EXPECT_EQ(pm.level_for_error(0.0), pm.level_for_error(0.0));
  EXPECT_DOUBLE_EQ(pm.level_error(n), 0.0);
  for (std::size_t k = 0; k < n; ++k) ASSERT_GE(pm.level_error(k), pm.level_error(k + 1));
  const double e = pm.level_error(n / 2);
  const std::size_t k = pm.level_for_error(e);
  EXPECT_LE(pm.level_error(k), e);
  if (k > 0) {
    EXPECT_GT(pm.level_error(k - 1), e);
  }
}

TEST_P(ProgressiveMeshSuite, GeomorphEndpointsAreTheLevels) {
  ProgressiveMesh pm = ProgressiveMesh::build(GetParam().mesh);
  const std::size_t n = pm.split_count();
  const std::size_t a = n / 4, b = (3 * n) / 4;
  const Geomorph g = pm.geomorph(a, b);
  const IndexedMesh fine = pm.extract(b);
  const IndexedMesh coarse = pm.extract(a);
  const IndexedMesh at1 = g.at(1.0);
  EXPECT_EQ(at1.indices, fine.indices);
  EXPECT_EQ(at1.positions, fine.positions);
  // At t = 0 the non-degenerate faces, mapped to their coarse ancestors, are exactly the coarse level's faces.
  const IndexedMesh at0 = g.at(0.0);
  std::vector<Index> ancestor(at0.vertex_count());
  for (std::size_t v = 0; v < ancestor.size(); ++v) {
    ancestor[v] = v < coarse.vertex_count() ? static_cast<Index>(v)
                                            : ancestor[pm.data().split_vertex[v - pm.base_vertices()]];
    ASSERT_EQ(at0.positions[v], coarse.positions[ancestor[v]]);
  }
  std::multiset<Tri> mapped;
  for (std::size_t f = 0; f < at0.face_count(); ++f) {
    Tri t = at0.triangle(f);
    t = {ancestor[t[0]], ancestor[t[1]], ancestor[t[2]]};
    if (t[0] != t[1] && t[1] != t[2] && t[0] != t[2]) mapped.insert(canonical(t));
  }
  EXPECT_EQ(mapped, face_set(coarse));
  const IndexedMesh mid = g.at(0.5);
  EXPECT_EQ(mid.indices, fine.indices);
}

INSTANTIATE_TEST_SUITE_P(Meshes, ProgressiveMeshSuite, ::testing::ValuesIn(test::manifold_suite()),
                         [](const auto& p) { return p.param.name; });

TEST(ProgressiveMesh, FromDataRejectsInconsistentArrays) {
  ProgressiveMesh pm = ProgressiveMesh::build(generate::icosphere(2));
  ProgressiveMesh::Data d = pm.data();
  d.split_vertex[3] = static_cast<Index>(d.base_vertices + 100);
  EXPECT_THROW({ const auto bad = ProgressiveMesh::from_data(d); (void)bad; }, InvalidInput);
  d = pm.data();
  d.repoint_corner[0] = 0;
  d.repoint_corner[1] = 0;
  EXPECT_THROW({ const auto bad = ProgressiveMesh::from_data(d); (void)bad; }, InvalidInput);
  const ProgressiveMesh ok = ProgressiveMesh::from_data(pm.data());
  EXPECT_EQ(ok.split_count(), pm.split_count());
}

TEST(ProgressiveMesh, QemKeepsTheFullResolutionExactly) {
  const IndexedMesh in = generate::torus(24, 12);
  ProgressiveMeshSettings settings;
  settings.simplify.method = SimplifyMethod::qem;
  ProgressiveMesh pm = ProgressiveMesh::build(in, settings);
  EXPECT_FALSE(pm.data().kept_fine.empty());
  const IndexedMesh full = pm.mesh();
  for (std::size_t v = 0; v < full.vertex_count(); ++v) {
    ASSERT_EQ(full.positions[v], in.positions[pm.vertex_origin()[v]]);
  }
  pm.set_level(0);
  IndexedMesh direct = in;
  simplify(direct, settings.simplify);
  EXPECT_EQ(pm.mesh().positions, direct.positions);
  EXPECT_EQ(pm.mesh().indices, direct.indices);
}

}  // namespace
}  // namespace meshlod
