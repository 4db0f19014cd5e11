#include "meshlod/metrics/triangle_bvh.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/point_triangle_distance.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

ClosestPoint brute_force(const IndexedMesh& mesh, const Vec3& p) {
  ClosestPoint best;
  double best2 = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < mesh.face_count(); ++t) {
    const auto [a, b, c] = mesh.triangle(t);
    const TrianglePoint tp = closest_point_on_triangle(p, mesh.positions[a], mesh.positions[b], mesh.positions[c]);
    if (tp.squared_distance < best2) {
      best2 = tp.squared_distance;
      best.face = static_cast<Index>(t);
      best.point = tp.point;
      best.barycentric = tp.barycentric;
    }
  }
  best.distance = std::sqrt(best2);
  return best;
}

/// A triangle soup of `n` random triangles of random sizes (some degenerate) in a box far from the origin.
IndexedMesh random_soup(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-10, 10), size(0, 1);
  IndexedMesh mesh;
  const Vec3 offset(1e5, -2e5, 3e4);  // boxes are stored in float relative to the centre: check precision holds
  for (int t = 0; t < n; ++t) {
    const Vec3 c = offset + Vec3(pos(rng), pos(rng), pos(rng));
    const double s = size(rng) * size(rng) * 3;
    const auto base = static_cast<Index>(mesh.positions.size());
    mesh.positions.push_back(c + s * Vec3(pos(rng), pos(rng), pos(rng)) / 10);
    mesh.positions.push_back(c + s * Vec3(pos(rng), pos(rng), pos(rng)) / 10);
    if (t % 17 == 0) mesh.positions.push_back(mesh.positions[base]);  // degenerate: a segment
    else mesh.positions.push_back(c + s * Vec3(pos(rng), pos(rng), pos(rng)) / 10);
    mesh.add_triangle(base, base + 1, base + 2);
  }
  return mesh;
}

void expect_matches_brute_force(const IndexedMesh& mesh, const TriangleBvh& bvh, const Vec3& p) {
  const ClosestPoint ref = brute_force(mesh, p);
  const ClosestPoint got = bvh.closest_point(p);
  ASSERT_TRUE(got.found());
  ASSERT_NEAR(got.distance, ref.distance, 1e-12 * (1 + ref.distance)) << p.transpose();
  // The face may differ only between equidistant faces; the point must be on the reported face.
  const auto [a, b, c] = mesh.triangle(got.face);
  const Vec3 on_face = got.barycentric[0] * mesh.positions[a] + got.barycentric[1] * mesh.positions[b] +
                       got.barycentric[2] * mesh.positions[c];
  EXPECT_NEAR((on_face - got.point).norm(), 0, 1e-9 * (1 + p.norm()));
  EXPECT_NEAR((p - got.point).norm(), got.distance, 1e-9);
}

TEST(TriangleBvh, RandomSoupMatchesBruteForce) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const IndexedMesh mesh = random_soup(3000, seed);
    const TriangleBvh bvh(mesh);
    EXPECT_EQ(bvh.triangle_count(), mesh.face_count());
    std::mt19937_64 rng(seed * 77);
    std::uniform_real_distribution<double> u(-15, 15);
    const Vec3 offset(1e5, -2e5, 3e4);
    for (int i = 0; i < 500; ++i) expect_matches_brute_force(mesh, bvh, offset + Vec3(u(rng), u(rng), u(rng)));
    // Far away points too.
    for (int i = 0; i < 20; ++i) expect_matches_brute_force(mesh, bvh, offset + 100 * Vec3(u(rng), u(rng), u(rng)));
  }
}

TEST(TriangleBvh, SuiteMeshesMatchBruteForceNearTheSurface) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0, 0.05);
  for (const test::KnownMesh& km : test::manifold_suite()) {
    SCOPED_TRACE(km.name);
    for (int leaf : {1, 4, 16}) {
      const TriangleBvh bvh(km.mesh, {.max_leaf_size = leaf});
      for (int i = 0; i < 300; ++i) {
        const Vec3& v = km.mesh.positions[rng() % km.mesh.vertex_count()];
        expect_matches_brute_force(km.mesh, bvh, v + Vec3(g(rng), g(rng), g(rng)));
      }
    }
  }
}

TEST(TriangleBvh, DegenerateTrianglesAndExtremeQueriesMatchBruteForce) {
  // A soup with point triangles, repeated triangles, a pile of coincident centroids (median splits) and needles, queried
  // near, far (1e6) and beyond float range of the box distances (1e25, where they saturate), and on its vertices.
  IndexedMesh mesh = random_soup(1500, 11);
  const std::size_t soup = mesh.face_count();
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 40; ++i) {
    const auto v = static_cast<Index>(rng() % mesh.vertex_count());
    mesh.add_triangle(v, v, v);
    const auto [a, b, c] = mesh.triangle(rng() % soup);
    mesh.add_triangle(a, b, c);
  }
  for (int i = 0; i < 100; ++i) mesh.add_triangle(0, 1, 2);
  // Needles around the thinness below which the leaf test leaves the plane distance for the exact path.
  std::vector<Vec3> queries;
  for (double width : {1e-1, 1e-3, 1e-4, 1e-7, 1e-12}) {
    for (int i = 0; i < 6; ++i) {
      const Vec3 a = mesh.positions[rng() % mesh.vertex_count()];
      const Vec3 along(u(rng), u(rng), u(rng));
      const Vec3 across = along.unitOrthogonal() * along.norm() * width;
      const auto base = static_cast<Index>(mesh.positions.size());
      mesh.positions.insert(mesh.positions.end(), {a, a + 2 * along, a + along + across});
      mesh.add_triangle(base, base + 1, base + 2);
      for (double t : {0.3, 1.0, 1.9}) queries.push_back(a + t * along + 1e-3 * Vec3(u(rng), u(rng), u(rng)));
      // Over the face itself (its face region), where a wrong plane would show.
      const Vec3 up = along.cross(across).normalized() * along.norm();
      for (double h : {1e-3, -0.1}) queries.push_back(a + along + 0.5 * across + h * up);
    }
  }
  const Vec3 offset(1e5, -2e5, 3e4);
  for (int i = 0; i < 150; ++i) queries.push_back(offset + 15 * Vec3(u(rng), u(rng), u(rng)));
  for (double scale : {1e6, 1e25})
    for (int i = 0; i < 20; ++i) queries.push_back(offset + scale * Vec3(u(rng), u(rng), u(rng)));
  for (int i = 0; i < 30; ++i) queries.push_back(mesh.positions[rng() % mesh.vertex_count()]);
  for (int leaf : {1, 3, 64}) {
    SCOPED_TRACE(leaf);
    const TriangleBvh bvh(mesh, {.max_leaf_size = leaf});
    for (const Vec3& p : queries) expect_matches_brute_force(mesh, bvh, p);
  }
}

TEST(TriangleBvh, BoxesOnFloatValuesMatchBruteForce) {
  // Integer coordinates are exact in float, so the node boxes get no outward rounding: pruning must still be exact
  // for points on, just off and between the faces.
  const IndexedMesh mesh = generate::grid(16, 16, 16, 16);
  const TriangleBvh bvh(mesh);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1, 17);
  for (double z : {0.0, 1e-300, -1e-20, 1e-10, -0.5})
    for (int i = 0; i < 60; ++i) {
      const double x = i % 3 == 0 ? std::round(u(rng)) : u(rng);
      expect_matches_brute_force(mesh, bvh, Vec3(x, u(rng), z));
    }
}

TEST(TriangleBvh, HintDoesNotChangeTheDistance) {
  const IndexedMesh mesh = generate::icosphere(4);
  const TriangleBvh bvh(mesh);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 300; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const double plain = bvh.closest_point(p).distance;
    const auto hint = static_cast<Index>(rng() % mesh.face_count());
    EXPECT_NEAR(bvh.closest_point(p, std::numeric_limits<double>::infinity(), hint).distance, plain, 1e-15);
  }
}

TEST(TriangleBvh, MaxDistanceLimitsTheSearch) {
  const IndexedMesh mesh = generate::grid(4, 4);
  const TriangleBvh bvh(mesh);
  const Vec3 p(0.5, 0.5, 2.0);
  EXPECT_FALSE(bvh.closest_point(p, 1.5).found());
  const ClosestPoint cp = bvh.closest_point(p, 2.5);
  ASSERT_TRUE(cp.found());
  EXPECT_NEAR(cp.distance, 2.0, 1e-15);
  EXPECT_NEAR((cp.point - Vec3(0.5, 0.5, 0)).norm(), 0, 1e-15);
}

TEST(TriangleBvh, TinyAndEmptyMeshes) {
  IndexedMesh one;
  one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  one.add_triangle(0, 1, 2);
  const TriangleBvh bvh(one);
  EXPECT_NEAR(bvh.closest_point(Vec3(0.2, 0.2, -3)).distance, 3.0, 1e-15);
  EXPECT_EQ(bvh.closest_point(Vec3(0.2, 0.2, -3)).face, 0u);

  const TriangleBvh empty{IndexedMesh{}};
  EXPECT_FALSE(empty.closest_point(Vec3::Zero()).found());
  EXPECT_TRUE(empty.bounds().is_empty());
}

TEST(TriangleBvh, RejectsPolygonsAndBadIndices) {
  IndexedMesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.indices = {0, 1, 2, 3};
  quad.face_offsets = {0, 4};
  EXPECT_THROW(TriangleBvh{quad}, InvalidInput);
  IndexedMesh bad;
  bad.positions = {{0, 0, 0}};
  bad.add_triangle(0, 0, 5);
  EXPECT_THROW(TriangleBvh{bad}, InvalidInput);
}

}  // namespace
}  // namespace meshlod
