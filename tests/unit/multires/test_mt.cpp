#include "meshlod/multires/multi_triangulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>
#include <utility>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/io/mesh_io.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/multires/mt_format.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "skip_under_sanitizers.hpp"
#include "multires/corrupt_bytes.hpp"
#include "multires/face_sets.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

using test::canonical;
using test::face_set;
using test::Tri;

// Small clusters and groups, so that the suite's small meshes get DAGs of several levels.
constexpr MultiTriangulationSettings kSmall{.cluster_triangles = 16, .group_clusters = 4};

// The cut's faces in input vertex ids.
std::multiset<Tri> input_faces(const MtCut& cut, const std::vector<Index>& origin) {
  std::multiset<Tri> out;
  for (std::size_t f = 0; f < cut.mesh.face_count(); ++f) {
    const Tri t = cut.mesh.triangle(f);
    out.insert(canonical({origin[cut.vertex_id[t[0]]], origin[cut.vertex_id[t[1]]], origin[cut.vertex_id[t[2]]]}));
  }
  return out;
}

struct Topology {
  long long euler = 0;
  std::size_t boundary_loops = 0, components = 0;
};

// Conforming: manifold, oriented, no degenerate or duplicate face, every vertex used, and the input's topology.
void expect_conforming(const MtCut& cut, const Topology& input, const std::string& what) {
  const MeshInfo info = mesh_info(cut.mesh);
  EXPECT_TRUE(info.manifold) << what;
  EXPECT_TRUE(info.oriented) << what;
  EXPECT_EQ(info.nonmanifold_edges, 0u) << what;
  EXPECT_EQ(info.duplicate_faces, 0u) << what;
  EXPECT_EQ(info.unreferenced_vertices, 0u) << what;
  EXPECT_EQ(info.euler_characteristic, input.euler) << what;
  EXPECT_EQ(info.boundary_loops, input.boundary_loops) << what;
  EXPECT_EQ(info.components, input.components) << what;
  EXPECT_EQ(info.closed, input.boundary_loops == 0) << what;
}

Topology topology_of(const test::KnownMesh& known) {
  return {known.euler_characteristic, static_cast<std::size_t>(known.boundary_loops),
          static_cast<std::size_t>(known.components)};
}

// The cut's bound is certified (a branch and bound per group, docs/PROGRESSIVE.md): compare()'s maximum, which
// climbs to the local peaks of the distance, can exceed it only by rounding.
void expect_within_bound(const MtCut& cut, const IndexedMesh& input, const std::string& what) {
  const CompareResult measured = compare(input, cut.mesh, {.samples = 40000});
  EXPECT_LE(measured.hausdorff, cut.error_bound_absolute * (1.0 + 1e-9) + 1e-12 * measured.diagonal) << what;
}

MtView random_view(const IndexedMesh& mesh, std::mt19937& rng) {
  const BoundingBox box = mesh.bounding_box();
  const Vec3 center = 0.5 * (box.min + box.max);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Vec3 offset = Vec3(unit(rng), unit(rng), unit(rng)).normalized() * box.diagonal() * (0.4 + 0.8 * (unit(rng) + 1));
  return {.eye = center + offset,
          .target = center + 0.3 * box.diagonal() * Vec3(unit(rng), unit(rng), unit(rng)),
          .fov_degrees = 20 + 30 * (unit(rng) + 1),
          .viewport_width = 640,
          .viewport_height = 480,
          .pixel_error = 0.2 + 3 * (unit(rng) + 1)};
}

// DAG invariants: errors grow towards the roots, spheres nest and enclose what their group made, clusters keep
// within their budgets.
void expect_sound_dag(const MultiTriangulation& mt, const MultiTriangulationSettings& settings) {
  const MultiTriangulationData& d = mt.data();
  std::size_t full = 0;
  for (std::size_t c = 0; c < mt.node_count(); ++c) {
    EXPECT_LE(d.cluster_triangle_offset[c + 1] - d.cluster_triangle_offset[c], settings.cluster_triangles) << c;
    EXPECT_LE(d.cluster_vertex_offset[c + 1] - d.cluster_vertex_offset[c], 255u) << c;
    const Index m = d.cluster_maker[c], u = d.cluster_consumer[c];
    if (m == kInvalidIndex) full += d.cluster_triangle_offset[c + 1] - d.cluster_triangle_offset[c];
    if (m != kInvalidIndex) {
      for (Index i = d.cluster_vertex_offset[c]; i < d.cluster_vertex_offset[c + 1]; ++i) {
        EXPECT_LE((d.positions[d.cluster_vertices[i]] - d.group_center[m]).norm(), d.group_radius[m] * (1 + 1e-9));
      }
    }
    if (m != kInvalidIndex && u != kInvalidIndex) {
      EXPECT_LE(d.group_error[m], d.group_error[u]) << c;
      EXPECT_LE((d.group_center[m] - d.group_center[u]).norm() + d.group_radius[m], d.group_radius[u] * (1 + 1e-9)) << c;
    }
  }
  EXPECT_EQ(full, mt.full_faces());
}

class MultiTriangulationSuite : public ::testing::TestWithParam<test::KnownMesh> {};

TEST_P(MultiTriangulationSuite, FullCutIsTheInputAndCoarsestHasFewClusters) {
  const auto& known = GetParam();
  const MultiTriangulation mt = MultiTriangulation::build(known.mesh, kSmall);
  EXPECT_GT(mt.level_count(), 2u);
  expect_sound_dag(mt, kSmall);
  const MtCut full = mt.extract(-1.0);
  EXPECT_EQ(full.nodes_applied, mt.group_count());
  EXPECT_EQ(input_faces(full, mt.vertex_origin()), face_set(known.mesh));
  EXPECT_EQ(full.error_bound, 0.0);
  const MtCut coarsest = mt.extract(1e300);
  EXPECT_EQ(coarsest.nodes_applied, 0u);
  EXPECT_EQ(coarsest.clusters, mt.root_count());
  EXPECT_EQ(coarsest.mesh.face_count(), mt.base_faces());
  // Few clusters, and about as coarse as the simplifier gets the whole mesh without locked borders.
  EXPECT_LE(coarsest.clusters, 2 * kSmall.group_clusters);
  IndexedMesh direct = known.mesh;
  (void)simplify(direct, {.method = SimplifyMethod::halfedge, .target_faces = 1});
  EXPECT_LE(coarsest.mesh.face_count(), 2 * direct.face_count() + kSmall.cluster_triangles);
  EXPECT_EQ(coarsest.error_bound_absolute, mt.base_error());
  expect_conforming(coarsest, topology_of(known), "coarsest");
}

TEST_P(MultiTriangulationSuite, RandomUniformCutsAreConformingAndMonotone) {
  const auto& known = GetParam();
  const MultiTriangulation mt = MultiTriangulation::build(known.mesh, kSmall);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> exponent(-4.0, -0.5);
  std::vector<std::pair<double, std::size_t>> faces_at;
  for (int trial = 0; trial < 40; ++trial) {
    const double error = std::pow(10.0, exponent(rng));
    const MtCut cut = mt.extract(error);
    const std::string what = "error " + std::to_string(error);
    expect_conforming(cut, topology_of(known), what);
    EXPECT_LE(cut.error_bound, error) << what;
    if (trial < 3) expect_within_bound(cut, known.mesh, what);
    faces_at.emplace_back(error, cut.mesh.face_count());
  }
  std::sort(faces_at.begin(), faces_at.end());
  for (std::size_t k = 1; k < faces_at.size(); ++k) EXPECT_LE(faces_at[k].second, faces_at[k - 1].second);
}

TEST_P(MultiTriangulationSuite, RandomViewCutsAreConformingAndWithinTheirBound) {
  const auto& known = GetParam();
  const MultiTriangulation mt = MultiTriangulation::build(known.mesh, kSmall);
  std::mt19937 rng(42);
  for (int trial = 0; trial < 40; ++trial) {
    const MtCut cut = mt.extract(random_view(known.mesh, rng));
    const std::string what = "view " + std::to_string(trial);
    expect_conforming(cut, topology_of(known), what);
    if (trial < 3) expect_within_bound(cut, known.mesh, what);
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, MultiTriangulationSuite, ::testing::ValuesIn(test::manifold_suite()),
                         [](const auto& p) { return p.param.name; });

TEST(MultiTriangulation, DefaultClustersOnALargerTorus) {
  const IndexedMesh torus = generate::torus(128, 64);  // 16 384 triangles
  const MultiTriangulation mt = MultiTriangulation::build(torus);
  expect_sound_dag(mt, {});
  EXPECT_GT(mt.level_count(), 3u);
  EXPECT_EQ(input_faces(mt.extract(-1.0), mt.vertex_origin()), face_set(torus));
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    expect_conforming(mt.extract(random_view(torus, rng)), {0, 0, 1}, "view " + std::to_string(trial));
  }
  // The clusterizer leaves few fragments: input clusters hold more than half the budget on average.
  std::size_t input_clusters = 0;
  for (std::size_t c = 0; c < mt.node_count(); ++c) input_clusters += mt.data().cluster_maker[c] == kInvalidIndex;
  EXPECT_GT(torus.face_count(), input_clusters * 64) << input_clusters << " input clusters";
}

TEST(MultiTriangulation, RealMeshCutsAreConforming) {
  MESHLOD_SKIP_UNDER_SANITIZERS();  // 19 s there; the suite's meshes take the same paths
  const char* cache = std::getenv("MESHLOD_DATA_CACHE");
  if (cache == nullptr) GTEST_SKIP() << "MESHLOD_DATA_CACHE is not set";
  const std::filesystem::path path = std::filesystem::path(cache) / "cgal" / "armadillo.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is missing";
  const IndexedMesh mesh = read_mesh(path);
  const MeshInfo info = mesh_info(mesh);
  const Topology topology{info.euler_characteristic, info.boundary_loops, info.components};
  const MultiTriangulation mt = MultiTriangulation::build(mesh);
  expect_sound_dag(mt, {});
  EXPECT_EQ(input_faces(mt.extract(-1.0), mt.vertex_origin()), face_set(mesh));
  std::mt19937 rng(5);
  for (int trial = 0; trial < 4; ++trial) {
    const MtCut cut = trial % 2 ? mt.extract(random_view(mesh, rng)) : mt.extract(0.0005 * (trial + 1));
    expect_conforming(cut, topology, "trial " + std::to_string(trial));
    if (trial == 0) expect_within_bound(cut, mesh, "trial 0");
  }
}

TEST(MultiTriangulation, ExtractingIntoAReusedCutGivesTheSameCut) {
  const IndexedMesh torus = generate::torus(48, 24);
  const MultiTriangulation mt = MultiTriangulation::build(torus, kSmall);
  MtCut reused;
  reused.mesh.normals.assign(3, Vec3::UnitZ());  // stale attributes of a reused cut are dropped
  for (const double error : {-1.0, 0.01, 0.001, 1e300, 0.003}) {  // larger, smaller and equal sizes in turn
    const MtCut fresh = mt.extract(error);
    mt.extract(error, reused);
    EXPECT_EQ(reused.mesh.indices, fresh.mesh.indices) << error;
    EXPECT_EQ(reused.mesh.positions, fresh.mesh.positions) << error;
    EXPECT_EQ(reused.vertex_id, fresh.vertex_id) << error;
    EXPECT_TRUE(reused.mesh.normals.empty()) << error;
    EXPECT_EQ(reused.clusters, fresh.clusters) << error;
    EXPECT_EQ(reused.nodes_applied, fresh.nodes_applied) << error;
    EXPECT_EQ(reused.error_bound, fresh.error_bound) << error;
  }
  const MtView view{.eye = Vec3(3, 0, 1), .target = Vec3::Zero()};
  mt.extract(view, reused);
  EXPECT_EQ(reused.mesh.indices, mt.extract(view).mesh.indices);
}

TEST(MultiTriangulation, FromDataRejectsErrorsGrowingTowardsTheLeaves) {
  const MultiTriangulation mt = MultiTriangulation::build(generate::torus(32, 16), kSmall);
  ASSERT_GT(mt.group_count(), 1u);
  EXPECT_NO_THROW((void)MultiTriangulation::from_data(mt.data()));
  auto grown = mt.data();
  grown.group_error.front() = 1e9;  // the first group's clusters are consumed by later groups
  EXPECT_THROW((void)MultiTriangulation::from_data(grown), InvalidInput);
  auto bad_corner = mt.data();
  bad_corner.cluster_corners.back() = 255;
  EXPECT_THROW((void)MultiTriangulation::from_data(bad_corner), InvalidInput);
}

TEST(MultiTriangulation, ViewCutIsFinerNearTheEye) {
  IndexedMesh bumpy = generate::grid(48, 48);
  const BoundingBox box = bumpy.bounding_box();
  const Vec3 center = 0.5 * (box.min + box.max);
  const double size = box.diagonal();
  // A flat grid has no error anywhere: bend it so that refinement has something to do.
  for (Vec3& p : bumpy.positions) p.z() = 0.05 * size * std::sin(9 * p.x() / size) * std::cos(7 * p.y() / size);
  const MultiTriangulation mt = MultiTriangulation::build(bumpy, kSmall);
  const Vec3 near_corner(box.min.x(), box.min.y(), 0.0);
  // Faces nearer the eye's corner than the opposite one.
  const auto split = [&](const MtCut& cut) {
    std::pair<std::size_t, std::size_t> near_far{0, 0};
    for (std::size_t f = 0; f < cut.mesh.face_count(); ++f) {
      const Tri t = cut.mesh.triangle(f);
      const Vec3 c = (cut.mesh.positions[t[0]] + cut.mesh.positions[t[1]] + cut.mesh.positions[t[2]]) / 3;
      ((c - near_corner).head<2>().norm() < (c - (2 * center - near_corner)).head<2>().norm() ? near_far.first
                                                                                               : near_far.second)++;
    }
    return near_far;
  };
  std::size_t previous = 0;
  for (const double pixels : {20.0, 8.0, 3.0, 1.0}) {
    const MtView view{.eye = near_corner + Vec3(0, 0, 0.1 * size), .target = center, .fov_degrees = 90,
                      .viewport_width = 800, .viewport_height = 600, .pixel_error = pixels};
    const MtCut cut = mt.extract(view);
    const auto [near, far] = split(cut);
    // The grid is symmetric about the diagonal between the corners: at full resolution near == far.
    EXPECT_GT(near, far + far / 4) << pixels << " px: " << near << " near, " << far << " far";
    EXPECT_GT(cut.mesh.face_count(), previous) << pixels << " px";  // a smaller tolerance gives more faces
    EXPECT_LT(cut.mesh.face_count(), bumpy.face_count()) << pixels << " px";
    previous = cut.mesh.face_count();
  }
}

TEST(MultiTriangulation, RejectsBadSettingsAndCameras) {
  EXPECT_THROW((void)MultiTriangulation::build(generate::icosphere(1), {.cluster_triangles = 3}), InvalidInput);
  EXPECT_THROW((void)MultiTriangulation::build(generate::icosphere(1), {.cluster_triangles = 257}), InvalidInput);
  EXPECT_THROW((void)MultiTriangulation::build(generate::icosphere(1), {.group_clusters = 0}), InvalidInput);
  const MultiTriangulation mt = MultiTriangulation::build(generate::icosphere(2));
  EXPECT_THROW((void)mt.extract(MtView{.eye = Vec3::Zero(), .target = Vec3::Zero()}), InvalidInput);
  EXPECT_THROW((void)mt.extract(MtView{.eye = Vec3(3, 0, 0), .target = Vec3::Zero(), .fov_degrees = 180}), InvalidInput);
  EXPECT_THROW((void)mt.extract(MtView{.eye = Vec3(3, 0, 0), .target = Vec3::Zero(), .pixel_error = 0}), InvalidInput);
}

TEST(MultiTriangulation, CutsDoNotDependOnTheOrderOfAClustersVertices) {
  // build() lists a cluster's interior vertices first and extraction appends those without the shared-vertex
  // lookup; a file listing them in another order must give the same cuts.
  const IndexedMesh torus = generate::torus(48, 24);
  const MultiTriangulation mt = MultiTriangulation::build(torus, kSmall);
  MultiTriangulationData reversed = mt.data();
  for (std::size_t c = 0; c < mt.node_count(); ++c) {
    const Index vb = reversed.cluster_vertex_offset[c], ve = reversed.cluster_vertex_offset[c + 1];
    std::reverse(reversed.cluster_vertices.begin() + vb, reversed.cluster_vertices.begin() + ve);
    for (Index k = 3 * reversed.cluster_triangle_offset[c]; k < 3 * reversed.cluster_triangle_offset[c + 1]; ++k) {
      reversed.cluster_corners[k] = static_cast<std::uint8_t>(ve - vb - 1 - reversed.cluster_corners[k]);
    }
  }
  const MultiTriangulation back = MultiTriangulation::from_data(reversed);
  for (const double error : {-1.0, 0.003, 0.01, 0.05}) {
    const MtCut a = mt.extract(error), b = back.extract(error);
    EXPECT_EQ(input_faces(b, mt.vertex_origin()), input_faces(a, mt.vertex_origin())) << error;
    EXPECT_EQ(b.mesh.vertex_count(), a.mesh.vertex_count()) << error;
    expect_conforming(b, {0, 0, 1}, "reversed, error " + std::to_string(error));
  }
}

// Two copies of `part` sharing one vertex: the second is translated so that its vertex opposite the first's
// vertex 0 lands on it, and that vertex is welded (a non-manifold vertex with two closed fans).
IndexedMesh welded_at_a_vertex(const IndexedMesh& part) {
  Vec3 center = Vec3::Zero();
  for (const Vec3& p : part.positions) center += p / static_cast<double>(part.vertex_count());
  const Vec3 at = part.positions[0], direction = at - center;
  std::size_t opposite = 0;
  for (std::size_t v = 1; v < part.vertex_count(); ++v) {
    if (part.positions[v].dot(direction) < part.positions[opposite].dot(direction)) opposite = v;
  }
  IndexedMesh mesh = part;
  std::vector<Index> second(part.vertex_count());
  for (std::size_t v = 0; v < part.vertex_count(); ++v) {
    if (v == opposite) {
      second[v] = 0;
    } else {
      second[v] = static_cast<Index>(mesh.positions.size());
      mesh.positions.push_back(part.positions[v] + (at - part.positions[opposite]));
    }
  }
  for (const Index v : part.indices) mesh.indices.push_back(second[v]);
  return mesh;
}

TEST(MultiTriangulation, NonManifoldVertexIsEmittedOncePerCut) {
  // Each sphere's (torus's) closed fan at the welded vertex can lie in a cluster of its own, where the vertex looks
  // interior; extraction must still give it one cut vertex.
  const std::pair<IndexedMesh, MultiTriangulationSettings> cases[] = {
      {welded_at_a_vertex(generate::icosphere(3)), MultiTriangulationSettings{}},
      {welded_at_a_vertex(generate::icosphere(3)), kSmall},
      {welded_at_a_vertex(generate::torus(48, 24)), kSmall}};
  for (const auto& [mesh, settings] : cases) {
    ASSERT_EQ(mesh_info(mesh).nonmanifold_vertices, 1u);
    const MultiTriangulation mt = MultiTriangulation::build(mesh, settings);
    const MultiTriangulation loaded = decode_multi_triangulation(encode_multi_triangulation(mt), "welded.mt");
    for (const MultiTriangulation* m : {&mt, &loaded}) {
      for (const double error : {-1.0, 0.003, 0.01, 0.05}) {
        const std::string what = std::to_string(mesh.face_count()) + " faces, cluster " +
                                 std::to_string(settings.cluster_triangles) + ", error " + std::to_string(error);
        const MtCut cut = m->extract(error);
        const std::set<Index> ids(cut.vertex_id.begin(), cut.vertex_id.end());
        EXPECT_EQ(ids.size(), cut.vertex_id.size()) << what;
        std::set<Index> referenced;  // the ids of the vertices the faces use
        for (const Index v : cut.mesh.indices) referenced.insert(cut.vertex_id[v]);
        EXPECT_EQ(referenced.size(), cut.mesh.vertex_count()) << what;
        if (error < 0.0) {
          EXPECT_EQ(cut.mesh.vertex_count(), mesh.vertex_count()) << what;
        }
      }
    }
  }
}

TEST(MultiTriangulation, BuildDoesNotDependOnTheThreadCount) {
  const IndexedMesh torus = generate::torus(64, 32);
  const auto build = [&](int threads) {
    MultiTriangulationSettings settings = kSmall;
    settings.threads = threads;
    return encode_multi_triangulation(MultiTriangulation::build(torus, settings));
  };
  const auto one = build(1);
  EXPECT_EQ(build(2), one);
  EXPECT_EQ(build(3), one);
  EXPECT_EQ(build(0), one);
  MultiTriangulationSettings negative;
  negative.threads = -1;
  EXPECT_THROW((void)MultiTriangulation::build(torus, negative), InvalidInput);
}

TEST(MtFormat, RoundTripIsIdentical) {
  const MultiTriangulation mt = MultiTriangulation::build(generate::torus(48, 24), kSmall);
  const auto bytes = encode_multi_triangulation(mt);
  const MultiTriangulation back = decode_multi_triangulation(bytes, "t.mt");
  const MultiTriangulationData &a = mt.data(), &b = back.data();
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.cluster_vertex_offset, b.cluster_vertex_offset);
  EXPECT_EQ(a.cluster_vertices, b.cluster_vertices);
  EXPECT_EQ(a.cluster_triangle_offset, b.cluster_triangle_offset);
  EXPECT_EQ(a.cluster_corners, b.cluster_corners);
  EXPECT_EQ(a.cluster_maker, b.cluster_maker);
  EXPECT_EQ(a.cluster_consumer, b.cluster_consumer);
  EXPECT_EQ(a.group_error, b.group_error);
  EXPECT_EQ(a.group_center, b.group_center);
  EXPECT_EQ(a.group_radius, b.group_radius);
  EXPECT_EQ(a.diagonal, b.diagonal);
  EXPECT_EQ(encode_multi_triangulation(back), bytes);
  for (const double error : {-1.0, 0.01, 0.001}) {
    const MtCut x = mt.extract(error), y = back.extract(error);
    EXPECT_EQ(x.mesh.indices, y.mesh.indices);
    EXPECT_EQ(x.mesh.positions, y.mesh.positions);
    EXPECT_EQ(x.error_bound, y.error_bound);
  }
}

TEST(MtFormat, MalformedFilesGiveIoErrorNeverACrash) {
  const MultiTriangulation mt = MultiTriangulation::build(generate::torus(16, 8), kSmall);
  const auto good = encode_multi_triangulation(mt);
  const auto message = [&](std::span<const std::byte> bytes) -> std::string {
    try {
      (void)decode_multi_triangulation(bytes, "bad.mt");
    } catch (const IoError& e) {
      EXPECT_EQ(e.path(), "bad.mt");
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message(std::span(good).first(30)).find("truncated header"), std::string::npos);
  EXPECT_NE(message(std::span(good).first(good.size() - 1)).find("bytes, the file has"), std::string::npos);
  auto bad = good;
  bad[0] = std::byte{'X'};
  EXPECT_NE(message(bad).find("bad magic"), std::string::npos);
  bad = good;
  bad[12] = std::byte{1};  // a version-1 (per-collapse) file
  EXPECT_NE(message(bad).find("unsupported .mt version 1"), std::string::npos);
  bad = good;
  bad.back() = std::byte{250};  // the last triangle's corner beyond its cluster's vertices
  EXPECT_NE(message(bad).find("corner out of its vertex range"), std::string::npos);
  std::uint32_t state = 777;
  for (int trial = 0; trial < 300; ++trial) {
    bad = good;
    test::corrupt_bytes(bad, 1 + trial % 4, state);
    try {
      const MultiTriangulation m = decode_multi_triangulation(bad, "bad.mt");
      (void)m.extract(0.01);
      (void)m.extract(MtView{.eye = Vec3(3, 0, 1), .target = Vec3::Zero()});
    } catch (const IoError& e) {
      EXPECT_EQ(e.path(), "bad.mt");
    }
  }
}

}  // namespace
}  // namespace meshlod
