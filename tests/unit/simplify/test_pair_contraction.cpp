// SimplifyMethod::pair: vertex-pair contraction (Garland–Heckbert 1997). Checked with the independent counts of
// simplify_checks.hpp; components are counted here through shared vertices, because a contraction of two separate
// parts first joins them at a vertex.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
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

// Faces joined through shared vertices.
long long vertex_components(const IndexedMesh& m) {
  std::vector<Index> parent(m.vertex_count());
  std::iota(parent.begin(), parent.end(), Index{0});
  std::vector<bool> used(m.vertex_count(), false);
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    const auto t = m.triangle(f);
    for (const Index v : t) used[v] = true;
    parent[test::find_root(parent, t[1])] = test::find_root(parent, t[0]);
    parent[test::find_root(parent, t[2])] = test::find_root(parent, t[0]);
  }
  long long n = 0;
  for (Index v = 0; v < m.vertex_count(); ++v) n += used[v] && test::find_root(parent, v) == v;
  return n;
}

void append(IndexedMesh& to, const IndexedMesh& part, const Vec3& offset) {
  const auto base = static_cast<Index>(to.positions.size());
  for (const Vec3& p : part.positions) to.positions.push_back(p + offset);
  for (const Index i : part.indices) to.indices.push_back(base + i);
}

// Two unit icospheres whose nearest vertices are `gap` apart (the icosahedron is centrally symmetric, so the
// second sphere's vertex −p lands at (1 + gap) p, opposite the first sphere's vertex p).
IndexedMesh two_spheres(double gap) {
  const IndexedMesh sphere = generate::icosphere(3);
  const Vec3 p = sphere.positions[0];
  IndexedMesh m;
  append(m, sphere, Vec3::Zero());
  append(m, sphere, (2 + gap) * p);
  return m;
}

// The voxel plate with one square hole (1 × 1, through a plate 3 × 3), stretched to `thickness`: genus 1.
IndexedMesh plate_with_hole(double thickness) {
  IndexedMesh m = generate::holed_plate(1);
  for (Vec3& p : m.positions) p.z() *= thickness;
  return m;
}

// No repeated corner, no face on the vertex set of another, every index in range.
void expect_clean(const IndexedMesh& m) {
  const test::Topology t = topology(m);
  EXPECT_EQ(t.duplicate_faces, 0);
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    const auto tri = m.triangle(f);
    EXPECT_TRUE(tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2]) << "face " << f << " repeats a vertex";
  }
  for (const Index i : m.indices) EXPECT_LT(i, m.vertex_count());
}

bool same_bytes(const IndexedMesh& a, const IndexedMesh& b) {
  return a.indices == b.indices && a.positions.size() == b.positions.size() &&
         std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Vec3)) == 0;
}

SimplifySettings pair_settings(double ratio, double distance) {
  return {.method = SimplifyMethod::pair, .target_ratio = ratio, .error_is_absolute = true, .pair_distance = distance};
}

TEST(PairContraction, SpheresCloserThanTheThresholdMerge) {
  const IndexedMesh input = two_spheres(0.01);
  ASSERT_EQ(vertex_components(input), 2);
  IndexedMesh merged = input, apart = input;
  const SimplifyResult rm = simplify(merged, pair_settings(0.2, 0.2));
  const SimplifyResult ra = simplify(apart, pair_settings(0.2, 0.0));
  const test::Topology m = topology(merged), a = topology(apart);
  EXPECT_EQ(a.components, 2);  // edges only: the gap is never crossed
  EXPECT_EQ(a.euler(), 4);
  // Fused into one closed surface of genus 0 (the faces pressed together went in reversed pairs), not just
  // touching at a vertex or an edge.
  EXPECT_EQ(m.components, 1);
  EXPECT_EQ(m.euler(), 2);
  EXPECT_EQ(m.nonmanifold_edges, 0);
  EXPECT_EQ(m.boundary_edges, 0);
  EXPECT_EQ(m.degenerate_faces, 0);
  expect_clean(merged);
  EXPECT_EQ(rm.stop_reason, StopReason::target_ratio);
  EXPECT_EQ(ra.stop_reason, StopReason::target_ratio);
}

TEST(PairContraction, SpheresFartherThanTheThresholdStayApart) {
  IndexedMesh mesh = two_spheres(0.5);
  simplify(mesh, pair_settings(0.3, 0.3));
  EXPECT_EQ(vertex_components(mesh), 2);
  EXPECT_EQ(topology(mesh).euler(), 4);
}

TEST(PairContraction, AnIsolatedTriangleIsNotContractedAway) {
  IndexedMesh mesh = generate::icosphere(2);
  const auto base = static_cast<Index>(mesh.positions.size());
  for (const Vec3& p : {Vec3(3, 0, 0), Vec3(4, 0, 0), Vec3(3, 1, 0)}) mesh.positions.push_back(p);
  mesh.add_triangle(base, base + 1, base + 2);
  simplify(mesh, pair_settings(0.001, 0.0));  // a target below what any legal contraction reaches
  EXPECT_EQ(vertex_components(mesh), 2);
  EXPECT_EQ(topology(mesh).euler(), 3);  // the sphere's 2 and the lone triangle's 1
  expect_clean(mesh);
}

TEST(PairContraction, ThresholdClosesASmallHoleOnly) {
  // The hole's rims are 1 × 1 squares (diagonal 1.41), 3 apart: a threshold of 1.5 closes the hole without
  // joining the top and bottom.
  IndexedMesh closed = plate_with_hole(3.0), open = closed;
  ASSERT_EQ(topology(closed).euler(), 0);
  simplify(closed, pair_settings(0.2, 1.5));
  simplify(open, pair_settings(0.2, 0.0));
  const test::Topology c = topology(closed), o = topology(open);
  EXPECT_EQ(o.euler(), 0);  // genus 1 kept with edges only
  EXPECT_EQ(c.euler(), 2);  // genus 0: the hole closed
  EXPECT_EQ(c.boundary_edges, 0);
  EXPECT_EQ(c.nonmanifold_edges, 0);
  EXPECT_EQ(c.components, 1);
  expect_clean(closed);
}

TEST(PairContraction, NoThresholdKeepsTopologyLikeQem) {
  for (const KnownMesh& known : test::manifold_suite()) {
    for (const double ratio : {0.1, 0.02}) {
      SCOPED_TRACE(known.name + " at " + std::to_string(ratio));
      IndexedMesh mesh = known.mesh;
      const SimplifyResult r = simplify(mesh, {.method = SimplifyMethod::pair, .target_ratio = ratio});
      test::expect_valid_simplification(known, mesh, r.vertex_origin);
      EXPECT_GT(r.collapses, 0u);
      EXPECT_EQ(r.collapses, r.input_vertices - r.output_vertices);
    }
  }
}

TEST(PairContraction, ReachesAFaceTargetWithAndWithoutAThreshold) {
  for (const double distance : {0.0, 0.2}) {
    IndexedMesh mesh = generate::icosphere(4);  // 5120 faces
    const SimplifyResult r = simplify(mesh, {.method = SimplifyMethod::pair, .target_faces = 1000,
                                             .error_is_absolute = true, .pair_distance = distance});
    EXPECT_EQ(r.stop_reason, StopReason::target_faces);
    EXPECT_GE(mesh.face_count(), 1000u);
    EXPECT_LE(mesh.face_count(), 1002u);
    expect_clean(mesh);
  }
}

TEST(PairContraction, MaxErrorBoundsTheReportedError) {
  IndexedMesh tight = generate::trefoil(96, 16), loose = tight;
  const SimplifyResult rt = simplify(tight, {.method = SimplifyMethod::pair, .target_ratio = 0.01, .max_error = 2e-3});
  const SimplifyResult rl = simplify(loose, {.method = SimplifyMethod::pair, .target_ratio = 0.01, .max_error = 8e-3});
  EXPECT_EQ(rt.stop_reason, StopReason::max_error);
  EXPECT_GT(rt.error, 0.0);
  EXPECT_LE(rt.error, 2e-3);
  EXPECT_LE(rl.error, 8e-3);
  EXPECT_GT(tight.face_count(), loose.face_count());
}

TEST(PairContraction, LockedVerticesStayInPlace) {
  const IndexedMesh input = two_spheres(0.01);
  IndexedMesh mesh = input;
  std::vector<bool> locked(input.vertex_count(), false);
  for (std::size_t v = 0; v < locked.size(); v += 7) locked[v] = true;
  SimplifySettings s = pair_settings(0.1, 0.3);
  s.locked_vertices = locked;
  const SimplifyResult r = simplify(mesh, s);
  test::expect_locked_in_place(input, mesh, r.vertex_origin, locked);
  EXPECT_GT(r.rejected_by(RejectReason::locked), 0u);
  expect_clean(mesh);
}

TEST(PairContraction, DeterministicAcrossRuns) {
  IndexedMesh a = two_spheres(0.01), b = a;
  const SimplifyResult ra = simplify(a, pair_settings(0.05, 0.3));
  const SimplifyResult rb = simplify(b, pair_settings(0.05, 0.3));
  EXPECT_TRUE(same_bytes(a, b));
  EXPECT_EQ(ra.vertex_origin, rb.vertex_origin);
  EXPECT_EQ(ra.face_origin, rb.face_origin);
  EXPECT_EQ(ra.error, rb.error);
}

struct Recorder : SimplifyObserver {
  std::vector<CollapseRecord> records;
  std::size_t faces_removed = 0;
  void on_collapse(const CollapseRecord& r) override {
    records.push_back(r);
    faces_removed += r.removed_faces.size();
  }
};

TEST(PairContraction, ObserverSeesEveryContraction) {
  const IndexedMesh input = two_spheres(0.01);
  IndexedMesh mesh = input;
  Recorder rec;
  const SimplifyResult r = simplify(mesh, pair_settings(0.2, 0.3), &rec);
  ASSERT_GT(r.collapses, 0u);
  EXPECT_EQ(rec.records.size(), r.collapses);
  EXPECT_EQ(rec.faces_removed, r.input_faces - r.output_faces);
  std::vector<bool> removed(input.vertex_count(), false);
  for (const CollapseRecord& c : rec.records) {
    EXPECT_FALSE(removed[c.removed]);
    EXPECT_FALSE(removed[c.kept]);
    removed[c.removed] = true;
    EXPECT_LE(c.error, r.error);
  }
  for (const Index v : r.vertex_origin) EXPECT_FALSE(removed[v]);
}

TEST(PairContraction, FlatGridSimplifiesWithZeroErrorAndNoFlip) {
  IndexedMesh mesh = generate::grid(12, 12);
  const IndexedMesh input = mesh;
  const SimplifyResult r = simplify(mesh, pair_settings(0.2, 0.15));
  EXPECT_EQ(r.stop_reason, StopReason::target_ratio);
  EXPECT_LE(r.error, 1e-12);
  for (const Vec3& p : mesh.positions) EXPECT_EQ(p.z(), 0.0);
  EXPECT_EQ(test::flipped_faces(input, mesh, r.vertex_origin), 0);
  expect_clean(mesh);
}

TEST(PairContraction, DegenerateAndNonManifoldInputIsHandled) {
  std::vector<IndexedMesh> inputs{generate::edge_fan(4), generate::bowtie()};
  // A sphere with a repeated-corner face, a zero-area face, a duplicate and a reversed duplicate, an unused vertex
  // and a fin on one edge (a non-manifold edge).
  IndexedMesh m = generate::icosphere(2);
  const std::array<Index, 3> t = m.triangle(0);
  m.positions.push_back(0.5 * (m.positions[t[0]] + m.positions[t[1]]));
  const auto mid = static_cast<Index>(m.positions.size() - 1);
  m.positions.push_back(Vec3(5, 5, 5));
  m.positions.push_back(1.5 * m.positions[t[0]]);
  const auto fin = static_cast<Index>(m.positions.size() - 1);
  m.indices.insert(m.indices.end(), {t[0], t[0], t[1], t[0], mid, t[1], t[0], t[1], t[2], t[0], t[2], t[1],
                                     t[0], t[1], fin});
  inputs.push_back(m);
  for (IndexedMesh& mesh : inputs) {
    for (const double distance : {0.0, 0.5}) {
      IndexedMesh out = mesh;
      const SimplifyResult r = simplify(out, pair_settings(0.1, distance));
      expect_clean(out);
      EXPECT_LE(r.output_faces, mesh.face_count());
    }
  }
}

TEST(PairContraction, ProgressiveMeshesRefuseIt) {
  ProgressiveMeshSettings settings;
  settings.simplify.method = SimplifyMethod::pair;
  EXPECT_THROW((void)ProgressiveMesh::build(generate::icosphere(1), settings), InvalidInput);
}

TEST(PairContraction, NegativeOrInfiniteDistanceIsRefused) {
  for (const double d : {-1.0, std::numeric_limits<double>::infinity()}) {
    IndexedMesh mesh = generate::icosphere(1);
    EXPECT_THROW(simplify(mesh, {.method = SimplifyMethod::pair, .pair_distance = d}), InvalidInput);
  }
}

}  // namespace
}  // namespace meshlod
