#include "meshlod/simplify/quadric.hpp"

#include <gtest/gtest.h>

namespace meshlod {
namespace {

Quadric plane_through(const Vec3& n, const Vec3& p, double area = 1.0) {
  const Vec3 u = n.normalized();
  return Quadric::plane(u, -u.dot(p), area, area);
}

TEST(Quadric, EvaluatesSquaredDistanceToItsPlane) {
  const Quadric q = plane_through({0, 0, 1}, {0, 0, 2}, 3.0);
  EXPECT_DOUBLE_EQ(q.evaluate({5, -7, 2}), 0.0);
  EXPECT_DOUBLE_EQ(q.evaluate({1, 1, 5}), 3.0 * 9.0);
  EXPECT_DOUBLE_EQ(q.mean_squared_distance({1, 1, 5}), 9.0);
}

TEST(Quadric, SumOfThreePlanesHasTheirIntersectionAsMinimiser) {
  const Vec3 corner(1, 2, 3);
  const Quadric q = plane_through({1, 0, 0}, corner) + plane_through({0, 1, 0}, corner) +
                    plane_through({1, 1, 1}, corner);
  Vec3 p;
  ASSERT_TRUE(q.minimizer(p));
  EXPECT_NEAR((p - corner).norm(), 0.0, 1e-12);
  EXPECT_NEAR(q.evaluate(p), 0.0, 1e-12);
}

TEST(Quadric, SingularSystemsAreReported) {
  // One plane (flat region) and two planes (a crease): A has rank 1 and 2, no unique minimiser.
  Vec3 p;
  const Quadric flat = plane_through({0, 0, 1}, {0, 0, 0});
  EXPECT_FALSE(flat.minimizer(p));
  const Quadric crease = plane_through({0, 0, 1}, {0, 0, 0}) + plane_through({0, 1, 0}, {0, 0, 0});
  EXPECT_FALSE(crease.minimizer(p));
  EXPECT_FALSE(Quadric{}.minimizer(p));
}

TEST(Quadric, SegmentMinimiserIsClampedToTheSegment) {
  const Quadric q = plane_through({1, 0, 0}, {0.25, 0, 0});
  const Vec3 m = q.segment_minimizer({0, 0, 0}, {1, 0, 0});
  EXPECT_NEAR(m.x(), 0.25, 1e-12);
  const Vec3 clamped = q.segment_minimizer({1, 0, 0}, {2, 0, 0});
  EXPECT_NEAR(clamped.x(), 1.0, 1e-12);
  // Along the plane every point costs the same: the midpoint is returned.
  const Vec3 mid = q.segment_minimizer({0.25, 0, 0}, {0.25, 2, 0});
  EXPECT_NEAR(mid.y(), 1.0, 1e-12);
}

TEST(Quadric, EvaluateIsNeverNegative) {
  const Quadric q = plane_through({0.3, 0.4, 0.5}, {1e6, 1e6, 1e6});
  EXPECT_GE(q.evaluate({1e6, 1e6, 1e6}), 0.0);
}

}  // namespace
}  // namespace meshlod
