#include "meshlod/geometry/conformal_flattening.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "meshlod/core/error.hpp"

namespace meshlod::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

double angle_2d(const Vec2& a, const Vec2& b) { return std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)); }

TEST(ConformalFlattening, PlanarRingIsUnchanged) {
  // A flat ring already fills 2π: z^1 is the identity (up to the rotation that puts ring[0] on the x axis).
  std::vector<Vec3> ring;
  const std::vector<double> radii{1.0, 0.5, 2.0, 1.5, 0.7};
  const std::vector<double> angles{0.0, 1.0, 2.5, 3.9, 5.0};
  for (std::size_t j = 0; j < radii.size(); ++j) {
    ring.emplace_back(radii[j] * std::cos(angles[j]), radii[j] * std::sin(angles[j]), 0.0);
  }
  const FlattenedRing flat = flatten_one_ring(Vec3::Zero(), ring, false);
  EXPECT_NEAR(flat.exponent, 1.0, 1e-12);
  for (std::size_t j = 0; j < ring.size(); ++j) {
    EXPECT_NEAR((flat.points[j] - ring[j].head<2>()).norm(), 0.0, 1e-12) << j;
  }
  EXPECT_TRUE(is_star_shaped_fan(flat.points, false));
}

TEST(ConformalFlattening, ConeRingOpensToFullDiskWithScaledAnglesAndRadii) {
  // A cone apex: the 3D angles sum to less than 2π, so a > 1 and every angle grows by the same factor.
  const Vec3 apex(0, 0, 1);
  std::vector<Vec3> ring;
  const int k = 7;
  for (int j = 0; j < k; ++j) {
    const double t = 2 * kPi * j / k + 0.1 * std::sin(j);  // uneven sectors
    ring.emplace_back(std::cos(t), std::sin(t), 0.0);
  }
  const FlattenedRing flat = flatten_one_ring(apex, ring, false);
  double total3d = 0;
  for (int j = 0; j < k; ++j) {
    const Vec3 u = ring[j] - apex, v = ring[(j + 1) % k] - apex;
    total3d += std::atan2(u.cross(v).norm(), u.dot(v));
  }
  EXPECT_NEAR(flat.exponent, 2 * kPi / total3d, 1e-12);
  EXPECT_GT(flat.exponent, 1.0);
  double total2d = 0;
  for (int j = 0; j < k; ++j) {
    const Vec3 u = ring[j] - apex, v = ring[(j + 1) % k] - apex;
    const double expected = flat.exponent * std::atan2(u.cross(v).norm(), u.dot(v));
    const double actual = angle_2d(flat.points[j], flat.points[(j + 1) % k]);
    EXPECT_NEAR(actual, expected, 1e-12) << j;
    total2d += actual;
    EXPECT_NEAR(flat.points[j].norm(), std::pow(u.norm(), flat.exponent), 1e-12);
  }
  EXPECT_NEAR(total2d, 2 * kPi, 1e-12);
  EXPECT_TRUE(is_star_shaped_fan(flat.points, false));
}

TEST(ConformalFlattening, SaddleRingWithMoreThanTwoPiShrinksAngles) {
  // A saddle (angles summing to more than 2π) gets a < 1 and stays a simple star-shaped polygon.
  std::vector<Vec3> ring;
  const int k = 8;
  for (int j = 0; j < k; ++j) {
    const double t = 2 * kPi * j / k;
    ring.emplace_back(std::cos(t), std::sin(t), (j % 2 == 0 ? 0.8 : -0.8));
  }
  const FlattenedRing flat = flatten_one_ring(Vec3::Zero(), ring, false);
  EXPECT_LT(flat.exponent, 1.0);
  EXPECT_TRUE(is_star_shaped_fan(flat.points, false));
}

TEST(ConformalFlattening, BoundaryRingMapsOntoUpperHalfDisk) {
  const Vec3 centre(0, 0, 0.3);
  const std::vector<Vec3> ring{{1, 0, 0}, {0.6, 0.8, 0.1}, {-0.2, 1, 0}, {-1, 0.1, 0}};
  const FlattenedRing flat = flatten_one_ring(centre, ring, true);
  EXPECT_EQ(flat.points.front().y(), 0.0);
  EXPECT_GT(flat.points.front().x(), 0.0);
  EXPECT_EQ(flat.points.back().y(), 0.0);
  EXPECT_LT(flat.points.back().x(), 0.0);
  for (std::size_t j = 1; j + 1 < ring.size(); ++j) EXPECT_GT(flat.points[j].y(), 0.0);
  EXPECT_TRUE(is_star_shaped_fan(flat.points, true));
  // The closing side runs through the origin: the centre lies on the boundary edge of the flattened hole.
  EXPECT_FALSE(is_star_shaped_fan(flat.points, false));
}

TEST(ConformalFlattening, RejectsShortRingsAndVerticesAtTheCentre) {
  const std::vector<Vec3> two{{1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW((void)flatten_one_ring(Vec3::Zero(), two, false), InvalidInput);
  const std::vector<Vec3> one{{1, 0, 0}};
  EXPECT_THROW((void)flatten_one_ring(Vec3::Zero(), one, true), InvalidInput);
  const std::vector<Vec3> collapsed{{1, 0, 0}, {0, 0, 0}, {0, 1, 0}};
  EXPECT_THROW((void)flatten_one_ring(Vec3::Zero(), collapsed, false), InvalidInput);
}

}  // namespace
}  // namespace meshlod::geometry
