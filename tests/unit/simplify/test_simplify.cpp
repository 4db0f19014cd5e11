#include "meshlod/simplify/simplify.hpp"

#include <cmath>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "meshlod/core/error.hpp"
#include "simplify/expect_valid_simplification.hpp"
#include "simplify/simplify_checks.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

using test::KnownMesh;
using test::topology;

const KnownMesh& suite_mesh(const std::string& name) {
  static const std::vector<KnownMesh> suite = test::manifold_suite();
  for (const KnownMesh& m : suite) {
    if (m.name == name) return m;
  }
  throw std::runtime_error("no mesh " + name);
}

std::vector<std::string> suite_names() {
  std::vector<std::string> names;
  for (const KnownMesh& m : test::manifold_suite()) names.push_back(m.name);
  return names;
}

const char* method_name(SimplifyMethod m) { return m == SimplifyMethod::qem ? "qem" : "halfedge"; }

// ---- Invariants over the suite: mesh × method × ratio ----------------------------------------------------------

using SuiteParam = std::tuple<std::string, SimplifyMethod, double>;

class SimplifySuite : public ::testing::TestWithParam<SuiteParam> {};

TEST_P(SimplifySuite, KeepsTopologyValidityAndOrientation) {
  const auto& [name, method, ratio] = GetParam();
  const KnownMesh& known = suite_mesh(name);
  IndexedMesh mesh = known.mesh;
  const test::Topology before = topology(mesh);
  ASSERT_EQ(before.euler(), known.euler_characteristic);

  const SimplifyResult r = simplify(mesh, {.method = method, .target_ratio = ratio});
  const test::Topology after = topology(mesh);

  test::expect_valid_simplification(known, mesh, r.vertex_origin);

  // Counts and bookkeeping.
  EXPECT_EQ(r.input_faces, known.mesh.face_count());
  EXPECT_EQ(r.output_faces, mesh.face_count());
  EXPECT_EQ(r.output_vertices, mesh.vertex_count());
  EXPECT_EQ(static_cast<long long>(r.output_vertices), after.vertices);  // no unreferenced vertex
  EXPECT_EQ(r.collapses, r.input_vertices - r.output_vertices);
  ASSERT_EQ(r.vertex_origin.size(), mesh.vertex_count());
  ASSERT_EQ(r.face_origin.size(), mesh.face_count());
  for (std::size_t i = 1; i < r.vertex_origin.size(); ++i) EXPECT_LT(r.vertex_origin[i - 1], r.vertex_origin[i]);

  // Stop rule: the target, or a documented reason for not reaching it.
  const auto target = static_cast<std::size_t>(std::llround(ratio * static_cast<double>(r.input_faces)));
  if (r.stop_reason == StopReason::target_ratio) {
    EXPECT_GE(r.output_faces, target);
    EXPECT_LE(r.output_faces, target + 1);
  } else {
    EXPECT_EQ(r.stop_reason, StopReason::no_legal_collapse) << name;
    EXPECT_GT(r.output_faces, target);
  }
  if (ratio >= 0.1 && name != "three_holed_plate") {
    EXPECT_EQ(r.stop_reason, StopReason::target_ratio) << name;
  }
  if (name == "three_holed_plate") {
    EXPECT_LE(r.output_faces, 60u);  // 136 faces in; a genus-3 surface needs at least 28
  }

  // The error is non-negative, finite and its two units agree.
  EXPECT_GE(r.error, 0.0);
  EXPECT_TRUE(std::isfinite(r.error));
  EXPECT_NEAR(r.error_absolute, r.error * known.mesh.bounding_box().diagonal(), 1e-12 + 1e-9 * r.error_absolute);

  // halfedge keeps input positions.
  if (method == SimplifyMethod::halfedge) {
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
      EXPECT_EQ(mesh.positions[v], known.mesh.positions[r.vertex_origin[v]]);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Suite, SimplifySuite,
                         ::testing::Combine(::testing::ValuesIn(suite_names()),
                                            ::testing::Values(SimplifyMethod::qem, SimplifyMethod::halfedge),
                                            ::testing::Values(0.1, 0.01)),
                         [](const ::testing::TestParamInfo<SuiteParam>& p) {
                           return std::get<0>(p.param) + "_" + method_name(std::get<1>(p.param)) + "_" +
                                  (std::get<2>(p.param) >= 0.1 ? "10pct" : "1pct");
                         });

// ---- Stop rules ----------------------------------------------------------------------------------------------

TEST(Simplify, ReachesExactEvenTargetOnClosedMesh) {
  IndexedMesh mesh = generate::icosphere(4);  // 5120 faces
  const SimplifyResult r = simplify(mesh, {.target_faces = 1000});
  EXPECT_EQ(r.stop_reason, StopReason::target_faces);
  EXPECT_EQ(mesh.face_count(), 1000u);
}

TEST(Simplify, OddTargetOnClosedMeshStopsOneAbove) {
  IndexedMesh mesh = generate::icosphere(4);
  const SimplifyResult r = simplify(mesh, {.target_faces = 1001});
  EXPECT_EQ(r.stop_reason, StopReason::target_faces);
  EXPECT_EQ(mesh.face_count(), 1002u);  // every collapse of a closed mesh removes two faces; never below target
}

TEST(Simplify, ReachesExactTargetOnOpenGrid) {
  for (const std::size_t target : {301u, 300u, 123u}) {
    IndexedMesh mesh = generate::grid(20, 20);  // 800 faces
    const SimplifyResult r = simplify(mesh, {.target_faces = target});
    EXPECT_EQ(r.stop_reason, StopReason::target_faces);
    EXPECT_GE(mesh.face_count(), target);
    EXPECT_LE(mesh.face_count(), target + 1);
  }
}

TEST(Simplify, FirstStopRuleWins) {
  IndexedMesh a = generate::icosphere(4);
  const SimplifyResult ra = simplify(a, {.target_faces = 2000, .target_ratio = 0.1});
  EXPECT_EQ(ra.stop_reason, StopReason::target_faces);
  EXPECT_EQ(a.face_count(), 2000u);
  IndexedMesh b = generate::icosphere(4);
  const SimplifyResult rb = simplify(b, {.target_faces = 100, .target_ratio = 0.25});
  EXPECT_EQ(rb.stop_reason, StopReason::target_ratio);
  EXPECT_EQ(b.face_count(), 1280u);
}

TEST(Simplify, DefaultHalvesTheMesh) {
  IndexedMesh mesh = generate::torus(40, 20);
  const SimplifyResult r = simplify(mesh);
  EXPECT_EQ(r.stop_reason, StopReason::target_ratio);
  EXPECT_EQ(mesh.face_count(), r.input_faces / 2);
}

TEST(Simplify, MaxErrorBoundIsHonoured) {
  for (const double bound : {1e-4, 1e-3, 1e-2}) {
    IndexedMesh mesh = generate::trefoil(200, 24);
    const SimplifyResult r = simplify(mesh, {.max_error = bound});
    EXPECT_EQ(r.stop_reason, StopReason::max_error) << bound;
    EXPECT_LE(r.error, bound);
    EXPECT_GT(r.collapses, 0u);
  }
  // A looser bound simplifies more.
  IndexedMesh tight = generate::trefoil(200, 24), loose = generate::trefoil(200, 24);
  const SimplifyResult rt = simplify(tight, {.max_error = 1e-4});
  const SimplifyResult rl = simplify(loose, {.max_error = 1e-2});
  EXPECT_LT(rl.output_faces, rt.output_faces);
  EXPECT_LE(rt.error, rl.error);
}

TEST(Simplify, AbsoluteErrorBound) {
  IndexedMesh mesh = generate::torus(60, 30, 10.0, 3.0);
  const SimplifyResult r = simplify(mesh, {.max_error = 0.05, .error_is_absolute = true});
  EXPECT_EQ(r.stop_reason, StopReason::max_error);
  EXPECT_LE(r.error_absolute, 0.05);
  EXPECT_GT(r.error_absolute, 0.0);
}

TEST(Simplify, FlatGridSimplifiesWithZeroError) {
  IndexedMesh mesh = generate::grid(30, 30);
  const SimplifyResult r = simplify(mesh, {.target_ratio = 0.01, .max_error = 1e-9});
  EXPECT_LT(mesh.face_count(), 100u);
  EXPECT_LE(r.error, 1e-9);
  const test::Topology t = topology(mesh);
  EXPECT_EQ(t.euler(), 1);
  EXPECT_EQ(t.boundary_loops, 1);
}

TEST(Simplify, CancelStopsWithValidMesh) {
  IndexedMesh mesh = generate::icosphere(4);
  int calls = 0;
  const SimplifyResult r = simplify(mesh, {.target_ratio = 0.1, .progress = [&](double f) {
                                             EXPECT_GE(f, 0.0);
                                             EXPECT_LE(f, 1.0);
                                             return ++calls < 10;
                                           }});
  EXPECT_EQ(r.stop_reason, StopReason::cancelled);
  EXPECT_EQ(calls, 10);
  EXPECT_GT(mesh.face_count(), 512u);
  EXPECT_LT(mesh.face_count(), 5120u);
  EXPECT_EQ(topology(mesh).euler(), 2);
}

TEST(Simplify, ProgressReachesTheEnd) {
  IndexedMesh mesh = generate::icosphere(4);
  double last = -1;
  int calls = 0;
  simplify(mesh, {.target_ratio = 0.1, .progress = [&](double f) {
                    EXPECT_GE(f, last);
                    last = f;
                    ++calls;
                    return true;
                  }});
  EXPECT_GE(calls, 90);
  EXPECT_NEAR(last, 1.0, 0.02);
}

// ---- Determinism ---------------------------------------------------------------------------------------------

bool same_bytes(const IndexedMesh& a, const IndexedMesh& b) {
  return a.positions.size() == b.positions.size() && a.indices == b.indices &&
         std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Vec3)) == 0;
}

TEST(Simplify, DeterministicAcrossRunsAndThreadCounts) {
  for (const SimplifyMethod method : {SimplifyMethod::qem, SimplifyMethod::halfedge}) {
    IndexedMesh a = generate::trefoil(256, 40), b = a, c = a;  // > 16384 faces: parallel candidate passes
    const SimplifyResult ra = simplify(a, {.method = method, .target_ratio = 0.05});
    const SimplifyResult rb = simplify(b, {.method = method, .target_ratio = 0.05});
    const SimplifyResult rc = simplify(c, {.method = method, .target_ratio = 0.05, .threads = 2});
    EXPECT_TRUE(same_bytes(a, b));
    EXPECT_TRUE(same_bytes(a, c));
    EXPECT_EQ(ra.vertex_origin, rb.vertex_origin);
    EXPECT_EQ(ra.vertex_origin, rc.vertex_origin);
    EXPECT_EQ(ra.error, rc.error);
  }
}

// More than one block of 65 536 vertices: the collapse loop's block phase (several threads) is in the run.
IndexedMesh blocks_mesh() { return generate::trefoil(512, 160); }  // 81 920 vertices, 2 blocks

// One ratio per method (the test runs under the sanitizers too), and the volume placement, which reads a
// candidate's neighbours outside its block before the block checks its fans.
TEST(Simplify, BlockPhaseGivesTheSameBytesForEveryThreadCount) {
  const KnownMesh known{"trefoil", blocks_mesh(), 0, 1, 0, 1};
  struct Case {
    SimplifyMethod method;
    double ratio;
    bool preserve_volume;
  };
  for (const Case& c : {Case{SimplifyMethod::qem, 0.1, false}, Case{SimplifyMethod::halfedge, 0.01, false},
                        Case{SimplifyMethod::qem, 0.05, true}}) {
    SCOPED_TRACE(std::string(method_name(c.method)) + " " + std::to_string(c.ratio) +
                 (c.preserve_volume ? " preserve_volume" : ""));
    SimplifySettings settings{.method = c.method, .target_ratio = c.ratio, .threads = 1};
    settings.preserve_volume = c.preserve_volume;
    IndexedMesh one = known.mesh;
    const SimplifyResult r1 = simplify(one, settings);
    const auto target = static_cast<std::size_t>(std::llround(c.ratio * static_cast<double>(r1.input_faces)));
    EXPECT_EQ(r1.output_faces, target + target % 2);  // a closed mesh has an even face count: one above if odd
    EXPECT_EQ(r1.stop_reason, StopReason::target_ratio);
    test::expect_valid_simplification(known, one, r1.vertex_origin);
    for (const int threads : {2, 4}) {
      IndexedMesh many = known.mesh;
      settings.threads = threads;
      const SimplifyResult rn = simplify(many, settings);
      EXPECT_TRUE(same_bytes(one, many)) << threads;
      EXPECT_EQ(r1.vertex_origin, rn.vertex_origin) << threads;
      EXPECT_EQ(r1.error, rn.error) << threads;
      EXPECT_EQ(r1.collapses, rn.collapses) << threads;
      EXPECT_EQ(r1.rejected, rn.rejected) << threads;
    }
  }
}

TEST(Simplify, BlockPhaseHonoursTheErrorBoundForEveryThreadCount) {
  IndexedMesh one = blocks_mesh(), two = one;
  const double bound = 2e-3;
  const SimplifyResult r1 = simplify(one, {.max_error = bound, .threads = 1});
  const SimplifyResult r2 = simplify(two, {.max_error = bound, .threads = 2});
  EXPECT_EQ(r1.stop_reason, StopReason::max_error);
  EXPECT_LE(r1.error, bound);
  EXPECT_GT(r1.collapses, 0u);
  EXPECT_TRUE(same_bytes(one, two));
  EXPECT_EQ(r1.error, r2.error);
}

// The observer runs the blocks one after the other (it hears them in block order): the same collapses as blocks
// on two threads without it.
TEST(Simplify, BlockPhaseWithAnObserverGivesTheSameBytes) {
  IndexedMesh watched = blocks_mesh(), parallel = watched;
  struct Counter : SimplifyObserver {
    std::size_t collapses = 0;
    void on_collapse(const CollapseRecord&) override { ++collapses; }
  } counter;
  const SimplifyResult rw = simplify(watched, {.target_ratio = 0.05, .threads = 2}, &counter);
  const SimplifyResult rp = simplify(parallel, {.target_ratio = 0.05, .threads = 2});
  EXPECT_TRUE(same_bytes(watched, parallel));
  EXPECT_EQ(counter.collapses, rw.collapses);
  EXPECT_EQ(rw.collapses, rp.collapses);
}

// A golden record of the first collapses on a tiny mesh: catches accidental changes of order or placement.
struct Recorder : SimplifyObserver {
  std::vector<CollapseRecord> records;
  std::vector<std::vector<Index>> removed_faces;
  int starts = 0, finishes = 0;
  std::size_t final_collapses = 0;
  void on_start(const IndexedMesh&) override { ++starts; }
  void on_collapse(const CollapseRecord& r) override {
    records.push_back(r);
    removed_faces.emplace_back(r.removed_faces.begin(), r.removed_faces.end());
  }
  void on_finish(const SimplifyResult& r) override {
    ++finishes;
    final_collapses = r.collapses;
  }
};

TEST(Simplify, ObserverSeesEveryCollapseOnce) {
  const IndexedMesh input = generate::holed_plate(3);
  IndexedMesh mesh = input;
  Recorder rec;
  const SimplifyResult r = simplify(mesh, {.target_ratio = 0.2}, &rec);
  EXPECT_EQ(rec.starts, 1);
  EXPECT_EQ(rec.finishes, 1);
  EXPECT_EQ(rec.records.size(), r.collapses);
  EXPECT_EQ(rec.final_collapses, r.collapses);
  std::size_t faces_removed = 0;
  std::vector<bool> removed(input.vertex_count(), false), face_removed(input.face_count(), false);
  for (std::size_t i = 0; i < rec.records.size(); ++i) {
    const CollapseRecord& c = rec.records[i];
    EXPECT_FALSE(removed[c.removed]) << "vertex removed twice";
    EXPECT_FALSE(removed[c.kept]) << "kept vertex was already removed";
    removed[c.removed] = true;
    EXPECT_GE(c.error, 0.0);
    EXPECT_LE(c.error, r.error);
    EXPECT_GE(rec.removed_faces[i].size(), 1u);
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

struct Refuser : SimplifyObserver {
  Index protected_vertex;
  explicit Refuser(Index v) : protected_vertex(v) {}
  bool allow_collapse(Index kept, Index removed, const Vec3&) override {
    return kept != protected_vertex && removed != protected_vertex;
  }
};

TEST(Simplify, ObserverCanRefuseCollapses) {
  IndexedMesh mesh = generate::icosphere(3);
  const Vec3 p = mesh.positions[7];
  Refuser refuser(7);
  const SimplifyResult r = simplify(mesh, {.target_ratio = 0.1}, &refuser);
  EXPECT_GT(r.rejected_by(RejectReason::observer), 0u);
  const auto it = std::find(r.vertex_origin.begin(), r.vertex_origin.end(), 7u);
  ASSERT_NE(it, r.vertex_origin.end());
  EXPECT_EQ(mesh.positions[static_cast<std::size_t>(it - r.vertex_origin.begin())], p);
}

TEST(Simplify, GoldenCollapseSequenceOnIcosphere) {
  IndexedMesh mesh = generate::icosphere(1);  // 80 faces, 42 vertices
  Recorder rec;
  simplify(mesh, {.target_faces = 60}, &rec);
  // (kept, removed) of the 10 collapses, recorded from this implementation: a change means the order, the
  // placement or the tie rules changed. Update deliberately, never to silence a failure.
  const std::vector<std::pair<Index, Index>> golden = {{29, 6},  {37, 2},  {19, 10}, {31, 7}, {34, 3},
                                                       {12, 11}, {40, 8}, {41, 9},  {16, 0}, {17, 1}};
  ASSERT_EQ(rec.records.size(), golden.size());
  for (std::size_t i = 0; i < golden.size(); ++i) {
    EXPECT_EQ(rec.records[i].kept, golden[i].first) << i;
    EXPECT_EQ(rec.records[i].removed, golden[i].second) << i;
  }
}

// With target_independent_order a run to N faces applies exactly the first collapses of a run to fewer (so a
// progressive mesh's prefix is what simplify() gives for that face count).
TEST(Simplify, RunToNFacesIsThePrefixOfALongerRun) {
  for (const std::string name : {"trefoil", "torus", "blocks"}) {
    for (const SimplifyMethod method : {SimplifyMethod::qem, SimplifyMethod::halfedge}) {
      SCOPED_TRACE(name + " " + method_name(method));
      IndexedMesh longer = name == "blocks" ? blocks_mesh() : suite_mesh(name).mesh, shorter = longer;
      Recorder full, part;
      simplify(longer, {.method = method, .target_ratio = 0.02, .target_independent_order = true}, &full);
      simplify(shorter, {.method = method, .target_ratio = 0.3, .target_independent_order = true}, &part);
      ASSERT_GT(part.records.size(), 10u);
      ASSERT_GT(full.records.size(), part.records.size());
      for (std::size_t i = 0; i < part.records.size(); ++i) {
        ASSERT_EQ(part.records[i].kept, full.records[i].kept) << i;
        ASSERT_EQ(part.records[i].removed, full.records[i].removed) << i;
        ASSERT_EQ(part.records[i].new_position, full.records[i].new_position) << i;
      }
    }
  }
}

// ---- Locks and boundaries ------------------------------------------------------------------------------------

TEST(Simplify, LockedVerticesStayInPlace) {
  for (const SimplifyMethod method : {SimplifyMethod::qem, SimplifyMethod::halfedge}) {
    const IndexedMesh input = generate::torus(48, 24);
    IndexedMesh mesh = input;
    std::vector<bool> locked(input.vertex_count(), false);
    for (std::size_t v = 0; v < locked.size(); v += 7) locked[v] = true;
    const SimplifyResult r = simplify(mesh, {.method = method, .target_ratio = 0.05, .locked_vertices = locked});
    std::vector<bool> seen(input.vertex_count(), false);
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
      const Index o = r.vertex_origin[v];
      seen[o] = true;
      if (locked[o]) {
        EXPECT_EQ(mesh.positions[v], input.positions[o]);
      }
    }
    for (std::size_t v = 0; v < locked.size(); ++v) {
      if (locked[v]) {
        EXPECT_TRUE(seen[v]) << "locked vertex " << v << " was removed";
      }
    }
    EXPECT_EQ(topology(mesh).euler(), 0);
    EXPECT_EQ(test::flipped_faces(input, mesh, r.vertex_origin), 0);
  }
}

TEST(Simplify, AllLockedMeansNoCollapse) {
  IndexedMesh mesh = generate::icosphere(2);
  const SimplifyResult r =
      simplify(mesh, {.target_ratio = 0.1, .locked_vertices = std::vector<bool>(mesh.vertex_count(), true)});
  EXPECT_EQ(r.collapses, 0u);
  EXPECT_EQ(r.stop_reason, StopReason::no_legal_collapse);
  EXPECT_EQ(r.output_faces, r.input_faces);
  EXPECT_EQ(r.rejected_by(RejectReason::locked), r.input_faces * 3 / 2);  // every edge, once
}

TEST(Simplify, PreserveBoundaryKeepsBoundaryExactly) {
  const IndexedMesh input = generate::grid(16, 12);
  IndexedMesh mesh = input;
  const SimplifyResult r = simplify(mesh, {.target_ratio = 0.05, .preserve_boundary = true});
  std::size_t boundary_in = 0;
  for (const Vec3& p : input.positions) {
    if (p.x() == 0 || p.x() == 1 || p.y() == 0 || p.y() == 1) ++boundary_in;
  }
  std::size_t boundary_out = 0;
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vec3& p = input.positions[r.vertex_origin[v]];
    if (p.x() == 0 || p.x() == 1 || p.y() == 0 || p.y() == 1) {
      ++boundary_out;
      EXPECT_EQ(mesh.positions[v], p);
    }
  }
  EXPECT_EQ(boundary_out, boundary_in);
  EXPECT_GE(r.rejected_by(RejectReason::boundary), boundary_in);  // each edge between boundary vertices, once
  EXPECT_EQ(topology(mesh).boundary_edges, static_cast<long long>(boundary_in));
}

TEST(Simplify, BoundaryQuadricsKeepTheOutline) {
  // Without preserve_boundary the boundary quadrics still keep the square's outline: every output vertex that
  // lies on the boundary stays on the square.
  IndexedMesh mesh = generate::grid(20, 20);
  simplify(mesh, {.target_ratio = 0.02});
  const test::Topology t = topology(mesh);
  EXPECT_EQ(t.boundary_loops, 1);
  const BoundingBox box = mesh.bounding_box();
  EXPECT_NEAR(box.min.x(), 0.0, 1e-9);
  EXPECT_NEAR(box.max.x(), 1.0, 1e-9);
  EXPECT_NEAR(box.min.y(), 0.0, 1e-9);
  EXPECT_NEAR(box.max.y(), 1.0, 1e-9);
}

// ---- Geometry ------------------------------------------------------------------------------------------------

TEST(Simplify, CubeKeepsItsCornersAndVolume) {
  IndexedMesh mesh = generate::cube(8);
  const SimplifyResult r = simplify(mesh, {.target_faces = 12});
  EXPECT_LE(r.error, 1e-9);  // a box is exactly representable with 12 triangles
  EXPECT_EQ(mesh.face_count(), 12u);
  EXPECT_EQ(r.stop_reason, StopReason::target_faces);
  const BoundingBox box = mesh.bounding_box();
  EXPECT_NEAR(box.min.minCoeff(), 0.0, 1e-9);
  EXPECT_NEAR(box.max.maxCoeff(), 1.0, 1e-9);
}

TEST(Simplify, QemIsMoreAccurateThanHalfedgeOnASphere) {
  IndexedMesh a = generate::icosphere(4), b = a;
  const SimplifyResult ra = simplify(a, {.method = SimplifyMethod::qem, .target_ratio = 0.05});
  const SimplifyResult rb = simplify(b, {.method = SimplifyMethod::halfedge, .target_ratio = 0.05});
  // Mean distance of the vertices to the unit sphere.
  const auto mean_dev = [](const IndexedMesh& m) {
    double s = 0;
    for (const Vec3& p : m.positions) s += std::abs(p.norm() - 1.0);
    return s / static_cast<double>(m.vertex_count());
  };
  EXPECT_LT(ra.error, rb.error);
  EXPECT_LT(mean_dev(a), 0.01);
  EXPECT_EQ(mean_dev(b), mean_dev(b));
}

// ---- Inputs --------------------------------------------------------------------------------------------------

TEST(Simplify, NonManifoldInputKeepsItsComplexVertices) {
  for (IndexedMesh mesh : {generate::edge_fan(4), generate::bowtie()}) {
    const IndexedMesh input = mesh;
    const SimplifyResult r = simplify(mesh, {.target_ratio = 0.1});
    EXPECT_EQ(r.collapses, 0u);  // every vertex of these tiny fans is complex or next to one
    EXPECT_EQ(mesh.face_count(), input.face_count());
  }
}

TEST(Simplify, PolygonInputIsTriangulated) {
  IndexedMesh quads;
  const int n = 10;
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) quads.positions.emplace_back(x, y, 0.1 * std::sin(x) * std::cos(y));
  }
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const auto v = static_cast<Index>(y * (n + 1) + x);
      quads.face_offsets.push_back(static_cast<Index>(quads.indices.size()));
      quads.indices.insert(quads.indices.end(), {v, v + 1, v + n + 2, v + n + 1});
    }
  }
  quads.face_offsets.push_back(static_cast<Index>(quads.indices.size()));
  const SimplifyResult r = simplify(quads, {.target_faces = 50});
  EXPECT_TRUE(quads.is_triangle_mesh());
  EXPECT_EQ(r.input_faces, 200u);
  EXPECT_EQ(quads.face_count(), 50u);
}

TEST(Simplify, CarriesPerVertexAttributes) {
  IndexedMesh mesh = generate::icosphere(3);
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    mesh.uvs.emplace_back(static_cast<double>(v), 0.0);
  }
  mesh.face_materials.assign(mesh.face_count(), 0);
  mesh.material_names.assign(mesh.face_count(), "m");
  for (std::size_t f = 0; f < mesh.face_count(); ++f) mesh.face_materials[f] = static_cast<std::int32_t>(f);
  const SimplifyResult r = simplify(mesh, {.target_ratio = 0.2});
  ASSERT_EQ(mesh.uvs.size(), mesh.vertex_count());
  ASSERT_EQ(mesh.face_materials.size(), mesh.face_count());
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) EXPECT_EQ(mesh.uvs[v].x(), r.vertex_origin[v]);
  for (std::size_t f = 0; f < mesh.face_count(); ++f) EXPECT_EQ(mesh.face_materials[f], r.face_origin[f]);
  EXPECT_NO_THROW(check_consistent(mesh));
}

TEST(Simplify, RejectsBadSettings) {
  IndexedMesh mesh = generate::icosphere(1);
  EXPECT_THROW(simplify(mesh, {.target_ratio = 1.5}), InvalidInput);
  EXPECT_THROW(simplify(mesh, {.max_error = -1.0}), InvalidInput);
  EXPECT_THROW(simplify(mesh, {.locked_vertices = std::vector<bool>(3, true)}), InvalidInput);
  IndexedMesh broken = mesh;
  broken.indices[0] = 100000;
  EXPECT_THROW(simplify(broken), InvalidInput);
}

TEST(Simplify, EmptyMesh) {
  IndexedMesh mesh;
  const SimplifyResult r = simplify(mesh, {.target_ratio = 0.5});
  EXPECT_EQ(r.output_faces, 0u);
  EXPECT_EQ(r.collapses, 0u);
}

}  // namespace
}  // namespace meshlod
