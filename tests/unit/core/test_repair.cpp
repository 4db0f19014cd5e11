#include "meshlod/core/repair.hpp"

#include <gtest/gtest.h>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/mesh_editing.hpp"
#include "meshlod/core/mesh_measures.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

/// Splits every triangle off with its own three vertices (a "soup"), as STL files store meshes.
IndexedMesh to_soup(const IndexedMesh& mesh) {
  IndexedMesh soup;
  for (Index c : mesh.indices) {
    soup.positions.push_back(mesh.positions[c]);
    soup.indices.push_back(static_cast<Index>(soup.positions.size() - 1));
  }
  return soup;
}

TEST(Repair, WeldingASoupRestoresTheTopology) {
  for (const auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    auto soup = to_soup(known.mesh);
    const std::size_t removed = weld_vertices(soup, 0.0);
    EXPECT_EQ(soup.vertex_count(), known.mesh.vertex_count());
    EXPECT_EQ(removed, known.mesh.indices.size() - known.mesh.vertex_count());
    EXPECT_EQ(Connectivity(soup).euler_characteristic(), known.euler_characteristic);
  }
}

TEST(Repair, WeldWithToleranceMergesNearbyButNotFarVertices) {
  auto soup = to_soup(generate::grid(3, 3));
  for (std::size_t v = 0; v < soup.vertex_count(); ++v) soup.positions[v].z() += 1e-9 * double(v);
  auto loose = soup;
  EXPECT_EQ(weld_vertices(loose, 0.0), 0u);
  weld_vertices(soup, 1e-5);
  EXPECT_EQ(soup.vertex_count(), 16u);
}

TEST(Repair, RemovesDegenerateAndDuplicateFaces) {
  auto mesh = generate::icosphere(1);
  const std::size_t faces = mesh.face_count();
  mesh.add_triangle(0, 0, 1);
  mesh.add_triangle(mesh.indices[0], mesh.indices[2], mesh.indices[1]);  // the first face, reversed
  mesh.face_materials.assign(mesh.face_count(), 0);
  mesh.material_names = {"m"};
  EXPECT_EQ(remove_degenerate_faces(mesh), 1u);
  EXPECT_EQ(remove_duplicate_faces(mesh), 1u);
  EXPECT_EQ(mesh.face_count(), faces);
  EXPECT_EQ(mesh.face_materials.size(), faces);
  check_consistent(mesh);
}

TEST(Repair, OrientFixesFlippedFacesAndTurnsClosedMeshesOutward) {
  auto mesh = generate::icosphere(2);
  const double volume = signed_volume(mesh);
  ASSERT_GT(volume, 0);
  for (std::size_t f = 0; f < mesh.face_count(); f += 3) std::swap(mesh.indices[3 * f + 1], mesh.indices[3 * f + 2]);
  orient_consistently(mesh);
  const Connectivity topology(mesh);
  for (Index e = 0; e < topology.edge_count(); ++e) EXPECT_FALSE(topology.is_inconsistent_edge(e));
  EXPECT_NEAR(signed_volume(mesh), volume, 1e-12);

  // A sphere that is inside out everywhere is turned outward too.
  auto inverted = generate::icosphere(2);
  for (std::size_t f = 0; f < inverted.face_count(); ++f) std::swap(inverted.indices[3 * f + 1], inverted.indices[3 * f + 2]);
  EXPECT_EQ(orient_consistently(inverted), inverted.face_count());
  EXPECT_NEAR(signed_volume(inverted), volume, 1e-12);
}

TEST(Repair, SplitMakesBowtieAndEdgeFanManifold) {
  auto bowtie = generate::bowtie();
  EXPECT_EQ(split_nonmanifold(bowtie), 1u);
  EXPECT_TRUE(Connectivity(bowtie).nonmanifold_vertices().empty());

  RepairSettings settings;
  settings.make_manifold = true;
  auto fan = generate::edge_fan(5);
  const auto report = repair(fan, settings);
  EXPECT_GT(report.split_vertices, 0u);
  const Connectivity topology(fan);
  EXPECT_TRUE(topology.nonmanifold_edges().empty());
  EXPECT_TRUE(topology.nonmanifold_vertices().empty());
  EXPECT_EQ(fan.face_count(), 5u);
}

TEST(Repair, UnreferencedVerticesAreDroppedWithTheirAttributes) {
  auto mesh = generate::grid(2, 2);
  mesh.normals.assign(mesh.vertex_count(), Vec3::UnitZ());
  mesh.positions.emplace_back(9, 9, 9);
  mesh.normals.push_back(Vec3::UnitX());
  const auto map = compact_vertices(mesh);
  EXPECT_EQ(map.back(), kInvalidIndex);
  EXPECT_EQ(mesh.vertex_count(), 9u);
  EXPECT_EQ(mesh.normals.size(), 9u);
  check_consistent(mesh);
}

}  // namespace
}  // namespace meshlod
