// SimplifyMethod::cluster: target accuracy, validity, the per-cell error bound measured with compare(),
// determinism, attribute averaging, representatives, locks and the stop rules.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "meshlod/core/generators.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "skip_under_sanitizers.hpp"

namespace meshlod {
namespace {

IndexedMesh test_mesh(const std::string& name) {
  if (name == "icosphere6") return generate::icosphere(6);
  if (name == "torus") return generate::torus(256, 96);
  return generate::trefoil();
}

SimplifySettings cluster_settings() {
  SimplifySettings s;
  s.method = SimplifyMethod::cluster;
  return s;
}

CompareResult measure(const IndexedMesh& input, const IndexedMesh& output) {
  return compare(input, output, {.samples = 200000, .seed = 1, .threads = 1});
}

void expect_valid(const IndexedMesh& input, const IndexedMesh& output, const SimplifyResult& r) {
  const MeshInfo info = mesh_info(output);
  EXPECT_EQ(info.duplicate_faces, 0u);
  EXPECT_EQ(info.degenerate_faces, 0u);
  EXPECT_EQ(info.unreferenced_vertices, 0u);
  EXPECT_EQ(r.output_faces, output.face_count());
  EXPECT_EQ(r.output_vertices, output.vertex_count());
  EXPECT_EQ(r.collapses, r.input_vertices - r.output_vertices);
  ASSERT_EQ(r.vertex_origin.size(), output.vertex_count());
  ASSERT_EQ(r.face_origin.size(), output.face_count());
  std::vector<bool> seen(input.vertex_count(), false);
  for (const Index v : r.vertex_origin) {
    ASSERT_LT(v, input.vertex_count());
    EXPECT_FALSE(seen[v]) << "two output vertices born from input vertex " << v;
    seen[v] = true;
  }
  for (std::size_t i = 1; i < r.face_origin.size(); ++i) EXPECT_LT(r.face_origin[i - 1], r.face_origin[i]);
  if (!r.face_origin.empty()) {
    EXPECT_LT(r.face_origin.back(), input.face_count());
  }
}

// ---- Face target: within 1 %, valid, Hausdorff within the per-cell bound ------------------------------------

using TargetParam = std::tuple<std::string, double, ClusterRepresentative>;
class ClusterTarget : public ::testing::TestWithParam<TargetParam> {};

TEST_P(ClusterTarget, WithinOnePercentValidAndWithinTheCellBound) {
  const auto& [name, ratio, representative] = GetParam();
  const IndexedMesh input = test_mesh(name);
  IndexedMesh mesh = input;
  SimplifySettings s = cluster_settings();
  s.target_ratio = ratio;
  s.cluster_representative = representative;
  const SimplifyResult r = simplify(mesh, s);

  const double target = std::round(ratio * static_cast<double>(input.face_count()));
  EXPECT_EQ(r.stop_reason, StopReason::target_ratio);
  EXPECT_LE(std::abs(static_cast<double>(r.output_faces) - target), 0.01 * target)
      << name << ": " << r.output_faces << " faces for a target of " << target;
  expect_valid(input, mesh, r);

  EXPECT_GT(r.error_absolute, 0.0);
  EXPECT_NEAR(r.error, r.error_absolute / input.bounding_box().diagonal(), 1e-12);
  const CompareResult d = measure(input, mesh);
  EXPECT_LE(d.b_to_a.max, r.error_absolute) << "output farther from the input than a cell diagonal";
  EXPECT_LE(d.hausdorff, r.error_absolute) << name << ": Hausdorff " << d.hausdorff << " > bound " << r.error_absolute;
}

INSTANTIATE_TEST_SUITE_P(Meshes, ClusterTarget,
                         ::testing::Combine(::testing::Values("icosphere6", "torus", "trefoil"),
                                            ::testing::Values(0.1, 0.01),
                                            ::testing::Values(ClusterRepresentative::quadric,
                                                              ClusterRepresentative::graded)));

TEST(Cluster, TargetFacesWithinOnePercent) {
  const IndexedMesh input = generate::icosphere(6);
  for (const std::size_t target : {40000u, 5000u, 2000u, 500u}) {
    IndexedMesh mesh = input;
    SimplifySettings s = cluster_settings();
    s.target_faces = target;
    const SimplifyResult r = simplify(mesh, s);
    EXPECT_EQ(r.stop_reason, StopReason::target_faces);
    EXPECT_LE(std::abs(static_cast<double>(r.output_faces) - static_cast<double>(target)),
              0.01 * static_cast<double>(target))
        << target;
    expect_valid(input, mesh, r);
  }
}

// An axis-aligned cube's counts are quantised (whole rows of cells cross its flat faces at once): no grid, shifted
// or not, gives 246 faces. The search ends within its budget (32 + 14 × 4 passes, one progress call each, plus the
// final call) and says that it stopped short instead of claiming the target.
TEST(Cluster, UnreachableTargetEndsWithinThePassBudgetAndSaysSo) {
  const IndexedMesh input = generate::cube(64);
  IndexedMesh mesh = input;
  SimplifySettings s = cluster_settings();
  s.target_faces = 246;
  int calls = 0;
  s.progress = [&calls](double) {
    ++calls;
    return true;
  };
  const SimplifyResult r = simplify(mesh, s);
  EXPECT_EQ(r.stop_reason, StopReason::no_legal_collapse);
  EXPECT_GT(std::abs(static_cast<double>(r.output_faces) - 246.0), 0.01 * 246.0);
  EXPECT_LE(calls, 32 + 14 * 4 + 1);
  expect_valid(input, mesh, r);
}

// ---- Error bound: the cell size comes from max_error ----------------------------------------------------------

TEST(Cluster, MaxErrorSetsTheCellDiagonal) {
  MESHLOD_SKIP_UNDER_SANITIZERS();
  for (const std::string name : {"icosphere6", "torus", "trefoil"}) {
    const IndexedMesh input = test_mesh(name);
    IndexedMesh mesh = input;
    SimplifySettings s = cluster_settings();
    s.max_error = 0.02;
    const SimplifyResult r = simplify(mesh, s);
    EXPECT_EQ(r.stop_reason, StopReason::max_error) << name;
    EXPECT_NEAR(r.error, 0.02, 1e-12);
    EXPECT_LT(r.output_faces, input.face_count());
    expect_valid(input, mesh, r);
    EXPECT_LE(measure(input, mesh).hausdorff, r.error_absolute) << name;
  }
}

TEST(Cluster, TheFirstStopRuleWins) {
  const IndexedMesh input = generate::icosphere(6);
  {  // A loose error bound: the target is reached first.
    IndexedMesh mesh = input;
    SimplifySettings s = cluster_settings();
    s.target_ratio = 0.05;
    s.max_error = 0.5;
    const SimplifyResult r = simplify(mesh, s);
    EXPECT_EQ(r.stop_reason, StopReason::target_ratio);
    EXPECT_LE(r.error, 0.5);
  }
  {  // A tight error bound: it stops first, above the target.
    IndexedMesh mesh = input;
    SimplifySettings s = cluster_settings();
    s.target_ratio = 0.01;
    s.max_error = 0.01;
    const SimplifyResult r = simplify(mesh, s);
    EXPECT_EQ(r.stop_reason, StopReason::max_error);
    EXPECT_NEAR(r.error, 0.01, 1e-12);
    EXPECT_GT(r.output_faces, input.face_count() / 100);
  }
}

TEST(Cluster, TargetAboveTheInputKeepsTheMesh) {
  const IndexedMesh input = generate::torus(32, 16);
  IndexedMesh mesh = input;
  SimplifySettings s = cluster_settings();
  s.target_faces = input.face_count();
  const SimplifyResult r = simplify(mesh, s);
  EXPECT_EQ(r.stop_reason, StopReason::target_faces);
  EXPECT_EQ(mesh.face_count(), input.face_count());
  EXPECT_EQ(mesh.positions, input.positions);
  EXPECT_EQ(r.error, 0.0);
}

TEST(Cluster, CancelLeavesTheInput) {
  const IndexedMesh input = generate::icosphere(4);
  IndexedMesh mesh = input;
  SimplifySettings s = cluster_settings();
  s.target_ratio = 0.1;
  s.progress = [](double) { return false; };
  const SimplifyResult r = simplify(mesh, s);
  EXPECT_EQ(r.stop_reason, StopReason::cancelled);
  EXPECT_EQ(mesh.face_count(), input.face_count());
  EXPECT_EQ(mesh.positions, input.positions);
}

// ---- Determinism ----------------------------------------------------------------------------------------------

template <typename T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

TEST(Cluster, DeterministicForAnyThreadCount) {
  const IndexedMesh input = generate::trefoil();
  for (const ClusterRepresentative rep : {ClusterRepresentative::quadric, ClusterRepresentative::graded}) {
    std::vector<IndexedMesh> outputs;
    std::vector<SimplifyResult> results;
    for (const int threads : {1, 1, 2}) {
      IndexedMesh mesh = input;
      SimplifySettings s = cluster_settings();
      s.target_ratio = 0.05;
      s.cluster_representative = rep;
      s.threads = threads;
      results.push_back(simplify(mesh, s));
      outputs.push_back(std::move(mesh));
    }
    for (std::size_t i = 1; i < outputs.size(); ++i) {
      EXPECT_TRUE(same_bytes(outputs[0].positions, outputs[i].positions));
      EXPECT_TRUE(same_bytes(outputs[0].indices, outputs[i].indices));
      EXPECT_TRUE(same_bytes(results[0].vertex_origin, results[i].vertex_origin));
      EXPECT_TRUE(same_bytes(results[0].face_origin, results[i].face_origin));
      EXPECT_EQ(results[0].error, results[i].error);
    }
  }
}

// ---- Attributes and representatives --------------------------------------------------------------------------

// With an absolute max_error and no target the grid is documented: cells of edge E / √3 from the bounding box's
// minimum corner. The test recomputes each input vertex's cell the same way.
std::uint64_t cell_of(const Vec3& p, const Vec3& origin, double inv) {
  const auto axis = [&](double x, double o) {
    const double t = std::min((x - o) * inv, static_cast<double>((1u << 21) - 1));
    return t > 0 ? static_cast<std::uint64_t>(t) : std::uint64_t{0};
  };
  return axis(p.x(), origin.x()) | axis(p.y(), origin.y()) << 21 | axis(p.z(), origin.z()) << 42;
}

TEST(Cluster, AttributesAreAveragedPerCell) {
  IndexedMesh input = generate::icosphere(4);
  const std::size_t nv = input.vertex_count();
  input.colors.resize(nv);
  input.uvs.resize(nv);
  input.normals.resize(nv);
  input.channels.push_back({"quality", std::vector<float>(nv)});
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3& p = input.positions[v];
    input.colors[v] = Color(static_cast<float>(v % 2), static_cast<float>(v % 3) / 2.f, 0.25f, 1.f);
    input.uvs[v] = Vec2(static_cast<double>(v % 5), p.z());
    input.normals[v] = p.normalized();
    input.channels[0].values[v] = static_cast<float>(v % 7);
  }
  for (const ClusterRepresentative rep : {ClusterRepresentative::quadric, ClusterRepresentative::graded}) {
    IndexedMesh mesh = input;
    SimplifySettings s = cluster_settings();
    s.max_error = 0.3;
    s.error_is_absolute = true;
    s.cluster_representative = rep;
    const SimplifyResult r = simplify(mesh, s);
    ASSERT_EQ(r.stop_reason, StopReason::max_error);
    ASSERT_GT(mesh.vertex_count(), 20u);
    ASSERT_EQ(mesh.colors.size(), mesh.vertex_count());
    ASSERT_EQ(mesh.uvs.size(), mesh.vertex_count());
    ASSERT_EQ(mesh.normals.size(), mesh.vertex_count());
    ASSERT_EQ(mesh.channels[0].values.size(), mesh.vertex_count());

    const double h = 0.3 / std::sqrt(3.0);
    const Vec3 origin = input.bounding_box().min;
    struct Sum {
      Eigen::Vector4d color = Eigen::Vector4d::Zero();
      Vec2 uv = Vec2::Zero();
      Vec3 normal = Vec3::Zero();
      double channel = 0;
      int n = 0;
    };
    std::map<std::uint64_t, Sum> cells;
    for (std::size_t v = 0; v < nv; ++v) {
      Sum& c = cells[cell_of(input.positions[v], origin, 1.0 / h)];
      c.color += input.colors[v].cast<double>();
      c.uv += input.uvs[v];
      c.normal += input.normals[v];
      c.channel += input.channels[0].values[v];
      ++c.n;
    }
    bool some_cell_merges_several = false;
    for (std::size_t i = 0; i < mesh.vertex_count(); ++i) {
      const Vec3& born = input.positions[r.vertex_origin[i]];
      const std::uint64_t key = cell_of(born, origin, 1.0 / h);
      const Sum& c = cells.at(key);
      some_cell_merges_several |= c.n > 2;
      const double n = c.n;
      EXPECT_LT((mesh.colors[i].cast<double>() - c.color / n).norm(), 1e-6) << i;
      EXPECT_LT((mesh.uvs[i] - c.uv / n).norm(), 1e-12) << i;
      EXPECT_LT((mesh.normals[i] - c.normal.normalized()).norm(), 1e-12) << i;
      EXPECT_NEAR(mesh.channels[0].values[i], c.channel / n, 1e-5) << i;
      // The representative lies in the cell of its birth vertex.
      const Vec3 lo = origin + h * Vec3(static_cast<double>(key & 0x1FFFFF), static_cast<double>(key >> 21 & 0x1FFFFF),
                                        static_cast<double>(key >> 42 & 0x1FFFFF));
      EXPECT_TRUE((mesh.positions[i].array() >= lo.array() - 1e-12).all() &&
                  (mesh.positions[i].array() <= lo.array() + h + 1e-12).all())
          << i;
      if (rep == ClusterRepresentative::graded) {
        EXPECT_EQ(mesh.positions[i], born) << i;
      }
    }
    EXPECT_TRUE(some_cell_merges_several);
  }
}

TEST(Cluster, QuadricRepresentativesBeatGradedOnASphere) {
  MESHLOD_SKIP_UNDER_SANITIZERS();
  const IndexedMesh input = generate::icosphere(6);
  for (const double ratio : {0.1, 0.01}) {
    double mean[2] = {0, 0};
    for (const ClusterRepresentative rep : {ClusterRepresentative::quadric, ClusterRepresentative::graded}) {
      IndexedMesh mesh = input;
      SimplifySettings s = cluster_settings();
      s.target_ratio = ratio;
      s.cluster_representative = rep;
      simplify(mesh, s);
      const CompareResult d = measure(input, mesh);
      mean[rep == ClusterRepresentative::quadric ? 0 : 1] = 0.5 * (d.a_to_b.mean + d.b_to_a.mean);
    }
    EXPECT_LT(mean[0], mean[1]) << "ratio " << ratio << ": quadric " << mean[0] << ", graded " << mean[1];
  }
}

TEST(Cluster, LockedVerticesStay) {
  const IndexedMesh input = generate::icosphere(5);
  IndexedMesh mesh = input;
  SimplifySettings s = cluster_settings();
  s.target_ratio = 0.1;
  s.locked_vertices.assign(input.vertex_count(), false);
  const std::vector<Index> locked = {0, 5, 11, 100, 2000};
  for (const Index v : locked) s.locked_vertices[v] = true;
  const SimplifyResult r = simplify(mesh, s);
  expect_valid(input, mesh, r);
  for (const Index v : locked) {
    const auto it = std::find(r.vertex_origin.begin(), r.vertex_origin.end(), v);
    ASSERT_NE(it, r.vertex_origin.end()) << "locked vertex " << v << " removed";
    EXPECT_EQ(mesh.positions[static_cast<std::size_t>(it - r.vertex_origin.begin())], input.positions[v]);
  }
}

}  // namespace
}  // namespace meshlod
