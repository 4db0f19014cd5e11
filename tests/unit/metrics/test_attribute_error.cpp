#include "meshlod/metrics/attribute_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"

namespace meshlod {
namespace {

IndexedMesh coloured_grid(float red) {
  IndexedMesh m = generate::grid(8, 8);
  for (const Vec3& p : m.positions) {
    m.colors.emplace_back(red, static_cast<float>(p.x()), 0.0f, 1.0f);
    m.normals.emplace_back(0, 0, 1);
    m.uvs.emplace_back(p.x(), p.y());
  }
  return m;
}

TEST(AttributeError, IsZeroAgainstItself) {
  const IndexedMesh m = coloured_grid(0.5f);
  const AttributeErrorResult e = attribute_error(m, m);
  EXPECT_NEAR(e.color.max, 0.0, 1e-6);
  EXPECT_NEAR(e.normal.max, 0.0, 1e-9);
  EXPECT_NEAR(e.uv.max, 0.0, 1e-12);
  EXPECT_EQ(e.color.samples, 4 * m.face_count() + m.vertex_count());
}

TEST(AttributeError, MeasuresAConstantShiftAndATilt) {
  const IndexedMesh a = coloured_grid(0.5f);
  IndexedMesh b = coloured_grid(0.75f);
  const double tilt = 0.3;  // radians
  for (Vec3& n : b.normals) n = Vec3(std::sin(tilt), 0, std::cos(tilt));
  for (Vec2& uv : b.uvs) uv += Vec2(0.03, 0.04);
  const AttributeErrorResult e = attribute_error(a, b);
  EXPECT_NEAR(e.color.mean, 0.25, 1e-6);
  EXPECT_NEAR(e.color.max, 0.25, 1e-6);
  EXPECT_NEAR(e.normal.mean, tilt * 180 / std::numbers::pi, 1e-9);
  EXPECT_NEAR(e.uv.mean, 0.05, 1e-12);
}

TEST(AttributeError, ComparesAtTheClosestPointOfTheReference) {
  // B is A's square at half resolution: a linear colour ramp interpolates exactly on both, so no deviation,
  // while a ramp that A holds on its finer grid only (a bump at one inner vertex) shows in B.
  IndexedMesh a = coloured_grid(0.0f), b = generate::grid(4, 4);
  for (const Vec3& p : b.positions) b.colors.emplace_back(0.0f, static_cast<float>(p.x()), 0.0f, 1.0f);
  EXPECT_NEAR(attribute_error(a, b).color.max, 0.0, 1e-6);
  a.colors[9 * 1 + 1].x() = 1.0f;  // vertex (1, 1) of the 9 × 9 vertex grid: no vertex of B there
  const AttributeErrorResult e = attribute_error(a, b);
  EXPECT_GT(e.color.max, 0.1);
  EXPECT_LT(e.color.mean, e.color.max);
}

TEST(AttributeError, SkipsAttributesOneMeshLacks) {
  const IndexedMesh a = coloured_grid(0.5f);
  const IndexedMesh b = generate::grid(8, 8);
  const AttributeErrorResult e = attribute_error(a, b);
  EXPECT_EQ(e.color.samples, 0u);
  EXPECT_EQ(e.normal.samples, 0u);
  EXPECT_EQ(e.uv.samples, 0u);
  EXPECT_THROW((void)attribute_error(IndexedMesh{}, a), InvalidInput);
}

}  // namespace
}  // namespace meshlod
