// The two 1-ring decimation methods of simplify(): vertex_removal (Schroeder et al. 1992) and triangle_collapse
// (Hamann 1994). Checked with the independent counts of simplify_checks.hpp.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "meshlod/core/error.hpp"
#include "meshlod/multires/progressive_mesh.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "simplify/expect_valid_simplification.hpp"
#include "simplify/simplify_checks.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

using test::KnownMesh;
using test::topology;

constexpr SimplifyMethod kMethods[] = {SimplifyMethod::vertex_removal, SimplifyMethod::triangle_collapse};

const char* name_of(SimplifyMethod m) { return m == SimplifyMethod::vertex_removal ? "vertex_removal" : "triangle_collapse"; }

// Faces a single operation removes at most: two for a vertex removal, four for a triangle collapse.
std::size_t step_of(SimplifyMethod m) { return m == SimplifyMethod::vertex_removal ? 2 : 4; }

bool same_bytes(const IndexedMesh& a, const IndexedMesh& b) {
  return a.indices == b.indices && a.positions.size() == b.positions.size() &&
         std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Vec3)) == 0;
}

// ---- Invariants over the suite: mesh × method × ratio ----------------------------------------------------------

using SuiteParam = std::tuple<std::size_t, SimplifyMethod, double>;

class DecimationSuite : public ::testing::TestWithParam<SuiteParam> {
 public:
  static const std::vector<KnownMesh>& suite() {
    static const std::vector<KnownMesh> s = test::manifold_suite();
    return s;
  }
};

TEST_P(DecimationSuite, KeepsTopologyValidityAndOrientation) {
  const auto& [index, method, ratio] = GetParam();
  const KnownMesh& known = suite()[index];
  IndexedMesh mesh = known.mesh;
  // The suite's coarse tori and knot bend 30° from edge to edge: the default feature angle would keep those edges
  // as features and stop early (checked in VertexRemoval.FeatureAngleStopsACoarseTorus).
  const SimplifyResult r = simplify(mesh, {.method = method, .target_ratio = ratio, .feature_angle = 90});
  const test::Topology after = topology(mesh);

  test::expect_valid_simplification(known, mesh, r.vertex_origin);

  EXPECT_EQ(r.output_faces, mesh.face_count());
  EXPECT_EQ(static_cast<long long>(r.output_vertices), after.vertices);
  EXPECT_EQ(r.collapses, r.input_vertices - r.output_vertices);
  ASSERT_EQ(r.vertex_origin.size(), mesh.vertex_count());
  if (method == SimplifyMethod::vertex_removal) {
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
      EXPECT_EQ(mesh.positions[v], known.mesh.positions[r.vertex_origin[v]]);  // vertices never move
    }
  }

  const auto target = static_cast<std::size_t>(std::llround(ratio * static_cast<double>(r.input_faces)));
  EXPECT_GE(r.output_faces, target);
  if (r.stop_reason == StopReason::target_ratio) {
    EXPECT_LT(r.output_faces, target + step_of(method));
  } else {
    EXPECT_EQ(r.stop_reason, StopReason::no_legal_collapse) << known.name;
  }
  // At 10 % every smooth closed mesh of the suite gets there.
  if (ratio >= 0.1 && (known.name == "icosphere3" || known.name == "torus" || known.name == "trefoil")) {
    EXPECT_EQ(r.stop_reason, StopReason::target_ratio) << known.name;
  }
  EXPECT_GE(r.error, 0.0);
  EXPECT_TRUE(std::isfinite(r.error));
}

INSTANTIATE_TEST_SUITE_P(Suite, DecimationSuite,
                         ::testing::Combine(::testing::Range<std::size_t>(0, 6), ::testing::ValuesIn(kMethods),
                                            ::testing::Values(0.1, 0.01)),
                         [](const ::testing::TestParamInfo<SuiteParam>& p) {
                           return DecimationSuite::suite()[std::get<0>(p.param)].name + "_" +
                                  name_of(std::get<1>(p.param)) + (std::get<2>(p.param) >= 0.1 ? "_10pct" : "_1pct");
                         });

TEST(DecimationMeshes, SuiteHasTheSphereTorusAndThreeHoledTorus) {
  std::vector<std::string> names;
  for (const KnownMesh& m : DecimationSuite::suite()) names.push_back(m.name);
  ASSERT_EQ(names.size(), 6u);  // the Range above
  EXPECT_EQ(names[0], "icosphere3");
  EXPECT_EQ(names[1], "torus");
  EXPECT_EQ(names[2], "three_holed_plate");
}

// ---- Per method ---------------------------------------------------------------------------------------------

class Decimation : public ::testing::TestWithParam<SimplifyMethod> {};

TEST_P(Decimation, ReachesAFaceTarget) {
  IndexedMesh mesh = generate::icosphere(4);  // 5120 faces
  const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_faces = 1000});
  EXPECT_EQ(r.stop_reason, StopReason::target_faces);
  EXPECT_GE(mesh.face_count(), 1000u);
  EXPECT_LT(mesh.face_count(), 1000u + step_of(GetParam()));
}

TEST_P(Decimation, MaxErrorStopsFirstAndBoundsTheReportedError) {
  const IndexedMesh input = generate::trefoil(96, 16);
  IndexedMesh loose = input, tight = input;
  const double bound = 2e-3;
  const SimplifyResult rt = simplify(tight, {.method = GetParam(), .target_ratio = 0.01, .max_error = bound});
  const SimplifyResult rl = simplify(loose, {.method = GetParam(), .target_ratio = 0.01, .max_error = 4 * bound});
  EXPECT_EQ(rt.stop_reason, StopReason::max_error);
  EXPECT_LE(rt.error, bound);
  EXPECT_GT(rt.error, 0.0);
  EXPECT_LE(rl.error, 4 * bound);
  EXPECT_GT(tight.face_count(), loose.face_count());
  EXPECT_GT(tight.face_count(), 16u);  // the ratio alone would go to 1 %
}

TEST_P(Decimation, FirstStopRuleWins) {
  IndexedMesh mesh = generate::icosphere(3);  // 1280 faces
  const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_faces = 900, .target_ratio = 0.1});
  EXPECT_EQ(r.stop_reason, StopReason::target_faces);
  EXPECT_GE(mesh.face_count(), 900u);
}

TEST_P(Decimation, DeterministicAcrossRunsAndThreadCounts) {
  IndexedMesh a = generate::trefoil(96, 16), b = a, c = a;
  const SimplifyResult ra = simplify(a, {.method = GetParam(), .target_ratio = 0.05});
  const SimplifyResult rb = simplify(b, {.method = GetParam(), .target_ratio = 0.05});
  const SimplifyResult rc = simplify(c, {.method = GetParam(), .target_ratio = 0.05, .threads = 2});
  EXPECT_TRUE(same_bytes(a, b));
  EXPECT_TRUE(same_bytes(a, c));
  EXPECT_EQ(ra.vertex_origin, rb.vertex_origin);
  EXPECT_EQ(ra.error, rc.error);
}

TEST_P(Decimation, PreserveBoundaryKeepsTheGridBoundaryExactly) {
  const IndexedMesh input = generate::grid(16, 12);
  IndexedMesh mesh = input;
  const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_ratio = 0.05, .preserve_boundary = true});
  const auto on_outline = [](const Vec3& p) { return p.x() == 0 || p.x() == 1 || p.y() == 0 || p.y() == 1; };
  const auto boundary_in = static_cast<std::size_t>(std::count_if(input.positions.begin(), input.positions.end(), on_outline));
  std::size_t boundary_out = 0;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vec3& p = input.positions[r.vertex_origin[v]];
    if (on_outline(p)) {
      ++boundary_out;
      EXPECT_EQ(mesh.positions[v], p);
    }
  }
  EXPECT_EQ(boundary_out, boundary_in);
  EXPECT_EQ(topology(mesh).boundary_edges, static_cast<long long>(boundary_in));
  EXPECT_LT(mesh.face_count(), input.face_count() / 2);  // the interior did simplify
}

TEST_P(Decimation, BoundaryStaysOnTheOutlineOfABumpyGrid) {
  IndexedMesh mesh = generate::grid(20, 20);
  for (Vec3& p : mesh.positions) p.z() = 0.05 * std::sin(6 * p.x()) * std::cos(5 * p.y());
  const IndexedMesh input = mesh;
  const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_ratio = 0.1});
  EXPECT_EQ(r.stop_reason, StopReason::target_ratio);
  const test::Topology t = topology(mesh);
  EXPECT_EQ(t.boundary_loops, 1);
  EXPECT_EQ(t.euler(), 1);
  EXPECT_EQ(test::flipped_faces(input, mesh, r.vertex_origin), 0);
  // Every vertex on the output's boundary lies on the unit square's outline.
  std::vector<int> uses(mesh.vertex_count() * mesh.vertex_count(), 0);
  const std::size_t n = mesh.vertex_count();
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto tri = mesh.triangle(f);
    for (int k = 0; k < 3; ++k) {
      const Index a = std::min(tri[k], tri[(k + 1) % 3]), b = std::max(tri[k], tri[(k + 1) % 3]);
      ++uses[a * n + b];
    }
  }
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      if (uses[a * n + b] != 1) continue;
      for (const std::size_t v : {a, b}) {
        const Vec3& p = mesh.positions[v];
        const double d = std::min({std::abs(p.x()), std::abs(p.x() - 1), std::abs(p.y()), std::abs(p.y() - 1)});
        EXPECT_LT(d, 1e-12) << "boundary vertex off the outline";
      }
    }
  }
}

TEST_P(Decimation, LockedVerticesStayInPlace) {
  const IndexedMesh input = generate::icosphere(3);
  IndexedMesh mesh = input;
  std::vector<bool> locked(input.vertex_count(), false);
  for (std::size_t v = 0; v < locked.size(); v += 7) locked[v] = true;
  const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_ratio = 0.05, .locked_vertices = locked});
  test::expect_locked_in_place(input, mesh, r.vertex_origin, locked);
  EXPECT_GT(r.rejected_by(RejectReason::locked), 0u);
}

struct Recorder : SimplifyObserver {
  std::vector<CollapseRecord> records;
  std::vector<std::vector<Index>> removed_faces;
  void on_collapse(const CollapseRecord& r) override {
    records.push_back(r);
    removed_faces.emplace_back(r.removed_faces.begin(), r.removed_faces.end());
  }
};

TEST_P(Decimation, ObserverSeesEveryOperation) {
  const IndexedMesh input = generate::holed_plate(3);
  IndexedMesh mesh = input;
  Recorder rec;
  const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_ratio = 0.3}, &rec);
  ASSERT_GT(r.collapses, 0u);
  EXPECT_EQ(rec.records.size(), r.collapses);
  std::vector<bool> removed(input.vertex_count(), false), face_removed(input.face_count(), false);
  std::size_t faces_removed = 0;
  for (std::size_t i = 0; i < rec.records.size(); ++i) {
    const CollapseRecord& c = rec.records[i];
    EXPECT_FALSE(removed[c.removed]) << "vertex removed twice";
    removed[c.removed] = true;
    if (GetParam() == SimplifyMethod::vertex_removal) {
      EXPECT_EQ(c.kept, kInvalidIndex);
      EXPECT_EQ(c.new_position, input.positions[c.removed]);
      if (i > 0) {
        EXPECT_GE(c.error, rec.records[i - 1].error);  // accumulated errors never decrease
      }
    } else {
      ASSERT_NE(c.kept, kInvalidIndex);
      EXPECT_FALSE(removed[c.kept]);
    }
    EXPECT_LE(c.error, r.error);
    EXPECT_LE(rec.removed_faces[i].size(), 2u);
    for (const Index f : rec.removed_faces[i]) {
      EXPECT_FALSE(face_removed[f]);
      face_removed[f] = true;
    }
    faces_removed += rec.removed_faces[i].size();
  }
  EXPECT_EQ(faces_removed, r.input_faces - r.output_faces);
  for (const Index v : r.vertex_origin) EXPECT_FALSE(removed[v]);
  for (const Index f : r.face_origin) EXPECT_FALSE(face_removed[f]);
}

TEST_P(Decimation, NonManifoldInputKeepsItsComplexVertices) {
  for (IndexedMesh mesh : {generate::edge_fan(4), generate::bowtie()}) {
    const std::size_t faces = mesh.face_count();
    const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_ratio = 0.1});
    EXPECT_EQ(r.collapses, 0u);
    EXPECT_EQ(mesh.face_count(), faces);
  }
  // A fin on one edge of a sphere: its two ends are complex and must stay where they are.
  IndexedMesh mesh = generate::icosphere(3);
  const std::array<Index, 3> t = mesh.triangle(0);
  mesh.positions.push_back(1.5 * mesh.positions[t[0]]);
  mesh.indices.insert(mesh.indices.end(), {t[0], t[1], static_cast<Index>(mesh.positions.size() - 1)});
  const IndexedMesh input = mesh;
  const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_ratio = 0.1});
  EXPECT_EQ(topology(mesh).nonmanifold_edges, 1);
  for (const Index c : {t[0], t[1]}) {
    const auto it = std::find(r.vertex_origin.begin(), r.vertex_origin.end(), c);
    ASSERT_NE(it, r.vertex_origin.end());
    EXPECT_EQ(mesh.positions[static_cast<std::size_t>(it - r.vertex_origin.begin())], input.positions[c]);
  }
  EXPECT_LT(mesh.face_count(), input.face_count() / 4);
}

TEST_P(Decimation, CancelStopsWithAValidMesh) {
  IndexedMesh mesh = generate::icosphere(4);
  int calls = 0;
  const SimplifyResult r = simplify(
      mesh, {.method = GetParam(), .target_ratio = 0.1, .progress = [&](double done) {
               EXPECT_GE(done, 0.0);
               EXPECT_LE(done, 1.0);
               return ++calls < 5;
             }});
  EXPECT_EQ(r.stop_reason, StopReason::cancelled);
  EXPECT_EQ(calls, 5);
  EXPECT_GT(mesh.face_count(), 4000u);  // about 5 % of the work done
  EXPECT_EQ(topology(mesh).euler(), 2);
  EXPECT_EQ(topology(mesh).nonmanifold_edges, 0);
}

TEST_P(Decimation, FlatGridSimplifiesWithZeroError) {
  // 20 %: triangle collapse stops near 14 % here (a triangle with three boundary corners cannot collapse).
  IndexedMesh mesh = generate::grid(12, 12);
  const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_ratio = 0.2});
  EXPECT_EQ(r.stop_reason, StopReason::target_ratio);
  EXPECT_LE(r.error, 1e-12);
  for (const Vec3& p : mesh.positions) EXPECT_EQ(p.z(), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Methods, Decimation, ::testing::ValuesIn(kMethods),
                         [](const ::testing::TestParamInfo<SimplifyMethod>& p) { return name_of(p.param); });

// ---- vertex_removal ------------------------------------------------------------------------------------------

TEST(VertexRemoval, FeatureAngleKeepsTheCubesCornersAndEdges) {
  IndexedMesh mesh = generate::cube(6);
  const SimplifyResult r = simplify(mesh, {.method = SimplifyMethod::vertex_removal, .target_faces = 12});
  EXPECT_LE(r.error, 1e-12);  // every removed vertex lay on a face or on a straight feature edge
  const BoundingBox box = mesh.bounding_box();
  EXPECT_EQ(box.min, Vec3(0, 0, 0));
  EXPECT_EQ(box.max, Vec3(1, 1, 1));
  // The 8 corners are corner vertices (three feature edges): still there.
  int corners = 0;
  for (const Vec3& p : mesh.positions) {
    if ((p.array() == 0 || p.array() == 1).all()) ++corners;
  }
  EXPECT_EQ(corners, 8);
  EXPECT_LE(mesh.face_count(), 24u);
}

TEST(VertexRemoval, FeatureAngleStopsACoarseTorus) {
  // torus(24, 12): 30° between neighbouring faces around the tube. At 30° they are no features; once the mesh
  // coarsens they become features and their vertices corners, so removal stops well above 10 %.
  IndexedMesh sharp = generate::torus(24, 12), smooth = sharp;
  const SimplifyResult rs = simplify(sharp, {.method = SimplifyMethod::vertex_removal, .target_ratio = 0.1});
  const SimplifyResult rm =
      simplify(smooth, {.method = SimplifyMethod::vertex_removal, .target_ratio = 0.1, .feature_angle = 90});
  EXPECT_EQ(rs.stop_reason, StopReason::no_legal_collapse);
  EXPECT_GT(sharp.face_count(), 2 * smooth.face_count());
  EXPECT_EQ(rm.stop_reason, StopReason::target_ratio);
  EXPECT_EQ(topology(sharp).euler(), 0);
}

TEST(VertexRemoval, NoFeatureAngleLetsCornersGo) {
  IndexedMesh with = generate::cube(6), without = with;
  simplify(with, {.method = SimplifyMethod::vertex_removal, .target_faces = 12});
  const SimplifyResult r =
      simplify(without, {.method = SimplifyMethod::vertex_removal, .target_faces = 8, .feature_angle = 180});
  EXPECT_LT(without.face_count(), with.face_count());
  EXPECT_GT(r.error, 0.0);
}

TEST(VertexRemoval, GoldenRemovalsOnABumpedGrid) {
  // 3 × 3 quads, vertex 10 (interior) lifted. Vertices of error 0 go first, lowest index first: vertex 1, on the
  // straight bottom side; the corners (off their neighbours' line) and the bump come last.
  IndexedMesh mesh = generate::grid(3, 3);
  mesh.positions[10].z() = 0.2;
  ASSERT_EQ(mesh.positions[1], Vec3(1.0 / 3.0, 0, 0));
  Recorder rec;
  simplify(mesh, {.method = SimplifyMethod::vertex_removal, .target_faces = 12}, &rec);
  ASSERT_GE(rec.records.size(), 3u);
  EXPECT_EQ(rec.records[0].removed, 1u);
  for (const CollapseRecord& c : rec.records) {
    EXPECT_EQ(c.error, 0.0);
    EXPECT_NE(c.removed, 10u) << "the bump went before flat vertices";
  }
}

TEST(VertexRemoval, GoldenSequenceOnIcosphere) {
  IndexedMesh mesh = generate::icosphere(1);  // 80 faces, 42 vertices
  Recorder rec;
  simplify(mesh, {.method = SimplifyMethod::vertex_removal, .target_faces = 60}, &rec);
  // Removed vertices, recorded from this implementation: a change means the order, the criterion or the tie
  // rule changed. Update deliberately, never to silence a failure.
  const std::vector<Index> golden = {9, 10, 0, 2, 3, 5, 7, 8, 11, 1};
  ASSERT_EQ(rec.records.size(), golden.size());
  for (std::size_t i = 0; i < golden.size(); ++i) EXPECT_EQ(rec.records[i].removed, golden[i]) << i;
}

TEST(VertexRemoval, ProgressiveMeshesRefuseIt) {
  // Its records are not edge collapses (kept = kInvalidIndex): a progressive mesh cannot replay them.
  ProgressiveMeshSettings settings;
  settings.simplify.method = SimplifyMethod::vertex_removal;
  EXPECT_THROW((void)ProgressiveMesh::build(generate::icosphere(1), settings), InvalidInput);
}

// ---- triangle_collapse ---------------------------------------------------------------------------------------

TEST(TriangleCollapse, GoldenSequenceOnIcosphere) {
  IndexedMesh mesh = generate::icosphere(1);
  Recorder rec;
  simplify(mesh, {.method = SimplifyMethod::triangle_collapse, .target_faces = 60}, &rec);
  // (kept, removed) of the edge-collapse pairs, recorded from this implementation (see above).
  const std::vector<std::pair<Index, Index>> golden = {{4, 24}, {4, 35}, {11, 13}, {11, 12}, {2, 37},
                                                       {2, 36}, {6, 29}, {6, 28}, {7, 17}, {7, 31}};
  ASSERT_EQ(rec.records.size(), golden.size());
  for (std::size_t i = 0; i < golden.size(); ++i) {
    EXPECT_EQ(rec.records[i].kept, golden[i].first) << i;
    EXPECT_EQ(rec.records[i].removed, golden[i].second) << i;
  }
}

TEST(TriangleCollapse, TwoRecordsPerTriangleShareTheKeptVertexAndPoint) {
  IndexedMesh mesh = generate::icosphere(2);
  Recorder rec;
  const SimplifyResult r = simplify(mesh, {.method = SimplifyMethod::triangle_collapse, .target_ratio = 0.5}, &rec);
  ASSERT_EQ(rec.records.size() % 2, 0u);
  for (std::size_t i = 0; i < rec.records.size(); i += 2) {
    const CollapseRecord &first = rec.records[i], &second = rec.records[i + 1];
    EXPECT_EQ(first.kept, second.kept);
    EXPECT_EQ(first.new_position, second.new_position);
    EXPECT_EQ(second.kept_position_before, first.new_position);
    // Interior triangle: its own face and three neighbours die.
    EXPECT_EQ(rec.removed_faces[i].size() + rec.removed_faces[i + 1].size(), 4u);
  }
  EXPECT_EQ(r.input_faces - r.output_faces, 2 * rec.records.size());
}

TEST(TriangleCollapse, PlacesThePointAsWellAsQem) {
  // The quadric optimum of the three corners keeps a sphere's vertices about as close to it as qem's edge optimum.
  IndexedMesh tc = generate::icosphere(4), qem = tc;
  simplify(tc, {.method = SimplifyMethod::triangle_collapse, .target_ratio = 0.25});
  simplify(qem, {.method = SimplifyMethod::qem, .target_ratio = 0.25});
  const auto mean_deviation = [](const IndexedMesh& m) {
    double s = 0;
    for (const Vec3& p : m.positions) s += std::abs(p.norm() - 1.0);
    return s / static_cast<double>(m.vertex_count());
  };
  EXPECT_LT(mean_deviation(tc), 1.25 * mean_deviation(qem));
  EXPECT_LT(mean_deviation(tc), 2e-3);  // the centroid of a triangle of this size lies ~4e-3 inside
}

}  // namespace
}  // namespace meshlod
