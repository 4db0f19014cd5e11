#include "meshlod/maps/chart_uvs.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <utility>

#include "maps_test_meshes.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/io/mesh_io.hpp"

namespace meshlod::maps {
namespace {

double signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

// The region of chart t: barycentrics in its atlas triangle all ≥ −reach.
bool in_region(const ChartAtlas& atlas, Index t, const Vec2& q, double slack) {
  return atlas.barycentric(t, q).minCoeff() >= -atlas.reach() - slack;
}

TEST(ChartAtlas, RegionsAreDisjointCounterClockwiseAndInTheUnitSquare) {
  for (const double reach : {0.0, 0.3, kMaxChartReach}) {
    for (const std::size_t charts : {1u, 2u, 7u, 50u}) {
      SCOPED_TRACE(std::to_string(charts) + " charts, reach " + std::to_string(reach));
      const ChartAtlas atlas(charts, reach);
      for (Index t = 0; t < charts; ++t) {
        const auto c = atlas.triangle(t);
        EXPECT_GT(signed_area(c[0], c[1], c[2]), 0);
        // The region's corners, edge midpoints and centroid: inside the unit square and no other region.
        std::vector<Vec3> probes = {{1 + 2 * reach, -reach, -reach}, {-reach, 1 + 2 * reach, -reach},
                                    {-reach, -reach, 1 + 2 * reach}, {0.5 + reach / 2, 0.5 + reach / 2, -reach},
                                    {-reach, 0.5 + reach / 2, 0.5 + reach / 2},
                                    {0.5 + reach / 2, -reach, 0.5 + reach / 2}, {1.0 / 3, 1.0 / 3, 1.0 / 3}};
        for (const Vec3& b : probes) {
          const Vec2 q = atlas.uv(t, b);
          EXPECT_TRUE(q.x() >= 0 && q.x() <= 1 && q.y() >= 0 && q.y() <= 1) << q.transpose();
          EXPECT_LT((atlas.barycentric(t, q) - b).norm(), 1e-12);
          for (Index u = 0; u < charts; ++u) {
            if (u != t) {
              EXPECT_FALSE(in_region(atlas, u, q, 1e-9)) << t << " in " << u;
            }
          }
        }
      }
    }
  }
  EXPECT_THROW(ChartAtlas(4, 1.5), InvalidInput);
}

TEST(ChartUvs, EveryCornerInItsChartAndNoFlipWherePiHasNone) {
  for (const test::MapsMesh& subject : test::maps_suite()) {
    SCOPED_TRACE(subject.name);
    const Hierarchy h = build_hierarchy(subject.mesh, {.feature_angle_degrees = subject.feature_angle});
    const ChartUvs r = chart_uvs(subject.mesh, h);
    ASSERT_EQ(r.mesh.corner_uvs.indices.size(), subject.mesh.indices.size());
    EXPECT_EQ(r.mesh.positions, subject.mesh.positions);
    EXPECT_EQ(r.mesh.indices, subject.mesh.indices);
    EXPECT_EQ(r.unplaced_faces, 0u);
    EXPECT_EQ(r.overreaching_faces, 0u);
    std::size_t flipped = 0, straddling = 0;
    std::map<std::pair<Index, Index>, Index> uv_of;  // (vertex, chart) -> UV index
    for (Index f = 0; f < subject.mesh.face_count(); ++f) {
      const Index chart = r.face_chart[f];
      ASSERT_LT(chart, h.base.face_count());
      std::array<Vec2, 3> uv;
      bool is_straddling = false;
      for (std::size_t k = 0; k < 3; ++k) {
        const Index v = subject.mesh.indices[3 * f + k];
        const Index index = r.mesh.corner_uvs.indices[3 * f + k];
        uv[k] = r.mesh.corner_uvs.values[index];
        const Vec3 b = r.atlas.barycentric(chart, uv[k]);
        EXPECT_GE(b.minCoeff(), -r.atlas.reach() - 1e-9) << "face " << f << " corner " << k;
        is_straddling = is_straddling || b.minCoeff() < -1e-12;
        // A vertex Π maps into the chart's base triangle: exactly Π's barycentrics, inside the atlas triangle.
        if (h.parameter[v].face == chart) {
          EXPECT_LT((b - h.parameter[v].barycentric).norm(), 1e-9);
          EXPECT_GE(b.minCoeff(), -1e-9);
        }
        // Corners of one vertex in one chart share their UV; different charts get their own.
        const auto [it, is_new] = uv_of.try_emplace({v, chart}, index);
        EXPECT_EQ(it->second, index);
      }
      flipped += !(signed_area(uv[0], uv[1], uv[2]) > 0);
      straddling += is_straddling;
    }
    EXPECT_EQ(flipped, r.flipped_faces);
    if (h.folded_triangles == 0) {
      EXPECT_EQ(flipped, 0u);
    }
    EXPECT_EQ(straddling, r.straddling_faces);
    std::map<Index, int> per_index;
    for (const auto& [key, index] : uv_of) ++per_index[index];
    for (const auto& [index, uses] : per_index) EXPECT_EQ(uses, 1) << "UV " << index << " shared by two charts";
  }
}

TEST(ChartUvs, StraddlingTrianglesReachIntoTheGutterOnly) {
  // The 3-holed torus's base triangles are crossed by original triangles along every base edge.
  const test::MapsMesh subject = test::maps_suite()[2];
  const Hierarchy h = build_hierarchy(subject.mesh);
  const ChartUvs r = chart_uvs(subject.mesh, h);
  ASSERT_GT(r.straddling_faces, 0u);
  EXPECT_GT(r.atlas.reach(), 0);
  EXPECT_LE(r.atlas.reach(), kMaxChartReach);
  std::size_t outside = 0;
  for (Index f = 0; f < subject.mesh.face_count(); ++f) {
    for (std::size_t k = 0; k < 3; ++k) {
      const Vec3 b = r.atlas.barycentric(r.face_chart[f], r.mesh.corner_uvs.at_corner(3 * f + k));
      outside += b.minCoeff() < -1e-9;
    }
  }
  EXPECT_GT(outside, 0u);
  EXPECT_LE(outside, 3 * r.straddling_faces);
}

// A hierarchy of another mesh would index its parameter array past the end.
TEST(ChartUvs, RefusesAHierarchyOfAnotherMesh) {
  const std::vector<test::MapsMesh> suite = test::maps_suite();
  const Hierarchy h = build_hierarchy(suite[0].mesh);
  const IndexedMesh* other = nullptr;
  for (const test::MapsMesh& m : suite) {
    if (m.mesh.vertex_count() != suite[0].mesh.vertex_count()) other = &m.mesh;
  }
  ASSERT_NE(other, nullptr);
  EXPECT_THROW((void)chart_uvs(*other, h), InvalidInput);
}

TEST(ChartUvs, RoundTripThroughTheObjAndGltfWriters) {
  const test::MapsMesh subject = test::maps_suite()[1];
  const Hierarchy h = build_hierarchy(subject.mesh);
  const ChartUvs r = chart_uvs(subject.mesh, h);
  WriteOptions exact;
  exact.precision = 17;
  const std::string bytes = write_mesh_to_memory(r.mesh, FileFormat::obj, exact);
  const IndexedMesh back = read_mesh_from_memory(std::as_bytes(std::span(bytes.data(), bytes.size())),
                                                 FileFormat::obj, "chart_uvs.obj");
  ASSERT_EQ(back.indices, r.mesh.indices);
  ASSERT_EQ(back.corner_uvs.indices.size(), r.mesh.corner_uvs.indices.size());
  for (std::size_t c = 0; c < back.corner_uvs.indices.size(); ++c) {
    EXPECT_EQ(back.corner_uvs.at_corner(c), r.mesh.corner_uvs.at_corner(c)) << "corner " << c;
  }
  // glTF splits the wedges into vertices of their own: each corner keeps its UV (as float).
  const std::string glb = write_mesh_to_memory(r.mesh, FileFormat::glb);
  const IndexedMesh from_glb = read_mesh_from_memory(std::as_bytes(std::span(glb.data(), glb.size())), FileFormat::glb,
                                                     "chart_uvs.glb");
  ASSERT_EQ(from_glb.face_count(), r.mesh.face_count());
  ASSERT_EQ(from_glb.uvs.size(), from_glb.vertex_count());
  for (std::size_t c = 0; c < from_glb.indices.size(); ++c) {
    EXPECT_LT((from_glb.uvs[from_glb.indices[c]] - r.mesh.corner_uvs.at_corner(c)).norm(), 1e-7) << "corner " << c;
    EXPECT_LT((from_glb.positions[from_glb.indices[c]] - r.mesh.positions[r.mesh.indices[c]]).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace meshlod::maps
