#include "meshlod/metrics/self_intersections.hpp"

#include <gtest/gtest.h>

#include "meshlod/core/generators.hpp"

namespace meshlod {
namespace {

IndexedMesh shifted(IndexedMesh mesh, const Vec3& by) {
  for (Vec3& p : mesh.positions) p += by;
  return mesh;
}

IndexedMesh combined(IndexedMesh a, const IndexedMesh& b) {
  const auto offset = static_cast<Index>(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (Index v : b.indices) a.indices.push_back(v + offset);
  return a;
}

/// Two separate triangles (no shared vertex index).
IndexedMesh two_triangles(const std::array<Vec3, 3>& s, const std::array<Vec3, 3>& t) {
  IndexedMesh mesh;
  for (const auto& triangle : {s, t}) {
    const auto first = static_cast<Index>(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), triangle.begin(), triangle.end());
    mesh.add_triangle(first, first + 1, first + 2);
  }
  return mesh;
}

TEST(SelfIntersections, EmbeddedClosedSurfacesHaveNone) {
  EXPECT_EQ(find_self_intersections(generate::icosphere(4)).pairs, 0u);
  EXPECT_EQ(find_self_intersections(generate::torus(64, 32, 1.0, 0.25)).pairs, 0u);
  EXPECT_EQ(find_self_intersections(generate::cube(8)).pairs, 0u);
  EXPECT_EQ(find_self_intersections(generate::holed_plate(3)).pairs, 0u);
  // Two shells apart: their boxes never meet.
  EXPECT_EQ(find_self_intersections(combined(generate::icosphere(3), shifted(generate::icosphere(3), {2.5, 0, 0})))
                .pairs,
            0u);
}

TEST(SelfIntersections, OverlappingShellsMeetAlongTheirCommonCircle) {
  // Unit spheres at distance 1 meet on the circle x = 0.5, radius sqrt(3)/2: every reported pair holds a triangle
  // of each sphere, both near that circle.
  const IndexedMesh a = generate::icosphere(3);
  const IndexedMesh mesh = combined(a, shifted(a, {1, 0, 0}));
  const SelfIntersections found = find_self_intersections(mesh, 1000);
  ASSERT_GT(found.pairs, 0u);
  EXPECT_EQ(found.examples.size(), std::min<std::size_t>(found.pairs, 1000));
  const std::size_t first_of_b = a.face_count();
  const double edge = (a.positions[a.indices[0]] - a.positions[a.indices[1]]).norm();
  for (const auto& [s, t] : found.examples) {
    EXPECT_LT(s, t);
    EXPECT_LT(s, first_of_b);
    EXPECT_GE(t, first_of_b);
    for (Index f : {s, t}) {
      const Vec3& p = mesh.positions[mesh.triangle(f)[0]];
      EXPECT_LT(std::abs(p[0] - 0.5), 2 * edge);
    }
  }
}

TEST(SelfIntersections, PiercingTouchingAndCoplanarPairs) {
  const std::array<Vec3, 3> base{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  // A triangle piercing the base's interior.
  EXPECT_EQ(find_self_intersections(two_triangles(base, {Vec3(0.5, 0.5, -1), Vec3(0.6, 0.5, 1), Vec3(0.5, 0.6, 1)}))
                .pairs,
            1u);
  // Above it, parallel: apart.
  EXPECT_EQ(find_self_intersections(two_triangles(base, {Vec3(0, 0, 1e-9), Vec3(2, 0, 1e-9), Vec3(0, 2, 1e-9)}))
                .pairs,
            0u);
  // Touching at one point with a vertex (no shared index): meeting.
  EXPECT_EQ(find_self_intersections(two_triangles(base, {Vec3(0.5, 0.5, 0), Vec3(1, 1, 1), Vec3(0, 1, 1)})).pairs,
            1u);
  // Coplanar, one inside the other (no edge crosses): meeting; coplanar and apart: not.
  EXPECT_EQ(find_self_intersections(
                two_triangles(base, {Vec3(0.2, 0.2, 0), Vec3(0.6, 0.2, 0), Vec3(0.2, 0.6, 0)}))
                .pairs,
            1u);
  EXPECT_EQ(find_self_intersections(two_triangles(base, {Vec3(1.1, 1.1, 0), Vec3(3, 1, 0), Vec3(1, 3, 0)})).pairs,
            0u);
  // Crossing the base's edge outside the base: apart.
  EXPECT_EQ(find_self_intersections(two_triangles(base, {Vec3(1.5, 1.5, -1), Vec3(3, 3, 1), Vec3(1.5, 3, 1)}))
                .pairs,
            0u);
}

// A zero-area triangle lies in every plane through its line, so it must be tested as the segments it is: flattened
// along the x axis (the "dominant" one of its zero normal), segments that miss in space cross.
TEST(SelfIntersections, ZeroAreaTriangleMeetsOnlyWhereItsSegmentDoes) {
  const std::array<Vec3, 3> slanted{Vec3(4, -1, -1), Vec3(1.9, 1, 1), Vec3(3, 1, -1)};  // meets the x axis at 2.95
  const auto pairs = [&](const std::array<Vec3, 3>& flat) {
    return find_self_intersections(two_triangles(flat, slanted)).pairs;
  };
  EXPECT_EQ(pairs({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)}), 0u);  // the reviewer's case: ends at x = 2
  EXPECT_EQ(pairs({Vec3(2, 0, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)}), 0u);  // the same with its corners reordered
  EXPECT_EQ(pairs({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(3, 0, 0)}), 1u);  // reaches 2.95
  EXPECT_EQ(pairs({Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(1, 0, 0)}), 1u);  // the longest edge is not the first
  EXPECT_EQ(pairs({Vec3(3.5, 0, -3), Vec3(3.5, 0, -1), Vec3(3.5, 0, -2)}), 1u);  // ends on its edge's midpoint
  EXPECT_EQ(pairs({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 0)}), 0u);  // two corners equal
  EXPECT_EQ(pairs({Vec3(3.5, 0, -1), Vec3(3.5, 0, -1), Vec3(3.5, 0, -1)}), 1u);  // a point on that midpoint
  EXPECT_EQ(pairs({Vec3(2.9, 0, 0), Vec3(2.9, 0, 0), Vec3(2.9, 0, 0)}), 0u);     // a point beside it
  // In the plane of a triangle: crossing its edge, and beside it where the x-flattened shadows overlap.
  const std::array<Vec3, 3> base{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  EXPECT_EQ(find_self_intersections(two_triangles({Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(1, 3, 0)}, base)).pairs, 1u);
  EXPECT_EQ(
      find_self_intersections(two_triangles({Vec3(1.5, 1.5, 0), Vec3(1.7, 1.5, 0), Vec3(1.9, 1.5, 0)}, base)).pairs,
      0u);
}

// Two zero-area triangles meet where their segments do: skew, parallel, crossing, collinear apart or overlapping.
// Each pair's boxes overlap, and seen along x (the axis of a zero normal) their segments cross or touch.
TEST(SelfIntersections, ZeroAreaTrianglesMeetWhereTheirSegmentsDo) {
  const std::array<Vec3, 3> diagonal{Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(2, 2, 2)};
  const auto pairs = [&](const std::array<Vec3, 3>& other) {
    return find_self_intersections(two_triangles(diagonal, other)).pairs;
  };
  EXPECT_EQ(pairs({Vec3(0, 2, 0), Vec3(1, 0, 2), Vec3(0.5, 1, 1)}), 0u);        // skew
  EXPECT_EQ(pairs({Vec3(1, 0, 0), Vec3(2, 1, 1), Vec3(3, 2, 2)}), 0u);          // parallel
  EXPECT_EQ(pairs({Vec3(2, 0, 0), Vec3(2, 1, 1), Vec3(2, 0.5, 0.5)}), 0u);      // coplanar, beside its end
  EXPECT_EQ(pairs({Vec3(0, 2, 2), Vec3(2, 0, 0), Vec3(1.5, 0.5, 0.5)}), 1u);    // crossing
  EXPECT_EQ(pairs({Vec3(2, 2, 2), Vec3(3, 0, 0), Vec3(2.5, 1, 1)}), 1u);        // an end on its end
  EXPECT_EQ(pairs({Vec3(3, 3, 3), Vec3(4, 4, 4), Vec3(2.5, 2.5, 2.5)}), 0u);    // collinear, apart
  EXPECT_EQ(pairs({Vec3(3, 3, 3), Vec3(4, 4, 4), Vec3(1.5, 1.5, 1.5)}), 1u);    // collinear, overlapping
  EXPECT_EQ(pairs({Vec3(2, 2, 2), Vec3(2, 2, 2), Vec3(2, 2, 2)}), 1u);          // a point at its end
  EXPECT_EQ(pairs({Vec3(1.5, 1, 1), Vec3(1.5, 1, 1), Vec3(1.5, 1, 1)}), 0u);    // a point beside it
}

// A sliver whose normal, computed in doubles from its edge vectors, is zero ((1 + e)(1 - e) - 1 rounds to 0 for
// e = 2^-30): it is still flattened along its true normal (z), so a coplanar triangle beside it stays apart.
TEST(SelfIntersections, SliverIsSeenAlongItsExactNormal) {
  const double e = 0x1p-30;
  const std::array<Vec3, 3> sliver{Vec3(0, 0, 0), Vec3(1 + e, 1, 0), Vec3(1, 1 - e, 0)};
  EXPECT_EQ(find_self_intersections(two_triangles(sliver, {Vec3(0.6, 0.1, 0), Vec3(0.9, 0.1, 0), Vec3(0.6, 0.3, 0)}))
                .pairs,
            0u);
  EXPECT_EQ(find_self_intersections(two_triangles(sliver, {Vec3(0.6, 0.1, 0), Vec3(0.9, 0.1, 0), Vec3(0.6, 0.9, 0)}))
                .pairs,
            1u);
}

TEST(SelfIntersections, TrianglesSharingAVertexAreNotTested) {
  IndexedMesh mesh = generate::icosphere(2);
  // A fin through the sphere from one of its vertices: it shares that vertex with the faces around it, but meets
  // the faces on the far side.
  const auto tip = static_cast<Index>(mesh.positions.size());
  mesh.positions.push_back(Vec3(-2, 0.05, 0));
  mesh.positions.push_back(Vec3(-2, -0.05, 0.1));
  Index top = 0;
  for (Index v = 0; v < tip; ++v) {
    if (mesh.positions[v][0] > mesh.positions[top][0]) top = v;
  }
  mesh.add_triangle(top, tip, tip + 1);
  EXPECT_GT(find_self_intersections(mesh).pairs, 0u);
}

}  // namespace
}  // namespace meshlod
