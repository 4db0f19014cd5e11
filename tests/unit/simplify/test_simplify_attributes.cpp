// Per-vertex attributes in the metric of qem and halfedge (SimplifySettings::normal_weight, color_weight,
// uv_weight): a colour or normal border that the geometry does not show survives when weighted, weight 0 changes
// nothing, the output stays valid and deterministic, and the attribute values stay in range.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/metrics/attribute_error.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "simplify/expect_valid_simplification.hpp"
#include "simplify/simplify_checks.hpp"

namespace meshlod {
namespace {

constexpr double kBorder = 0.51;  // between the grid lines x = 0.5 and x = 0.525 of a 40 × 40 grid
const Color kRed(1, 0, 0, 1);
const Color kBlue(0, 0, 1, 1);

// The unit square as a flat 40 × 40 grid, red left of x = kBorder and blue right of it.
IndexedMesh two_colour_grid() {
  IndexedMesh m = generate::grid(40, 40);
  for (const Vec3& p : m.positions) m.colors.push_back(p.x() < kBorder ? kRed : kBlue);
  return m;
}

// Faces of a simplified two-colour grid with corners on both sides of the input's one-face-wide colour ramp:
// they blend red into blue over more than the input's ramp.
std::size_t faces_across_border(const IndexedMesh& m) {
  std::size_t n = 0;
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    bool left = false, right = false;
    for (const Index v : m.triangle(f)) {
      left = left || m.positions[v].x() < 0.5 - 1e-9;
      right = right || m.positions[v].x() > 0.525 + 1e-9;
    }
    n += left && right ? 1 : 0;
  }
  return n;
}

test::KnownMesh known_grid(IndexedMesh m) { return {"grid", std::move(m), 1, -1, 1, 1}; }

class ColourBorder : public testing::TestWithParam<SimplifyMethod> {};

TEST_P(ColourBorder, WeightedColourKeepsTheBorderThatGeometryDoesNotShow) {
  const IndexedMesh input = two_colour_grid();
  IndexedMesh plain = input, weighted = input;
  const SimplifyResult r0 = simplify(plain, {.method = GetParam(), .target_ratio = 0.1});
  const SimplifyResult r1 = simplify(weighted, {.method = GetParam(), .target_ratio = 0.1, .color_weight = 0.05});
  const AttributeErrorResult e0 = attribute_error(input, plain);
  const AttributeErrorResult e1 = attribute_error(input, weighted);
  // Both reach the target, and the weighted run leaves the border sharp where the plain one smears it.
  EXPECT_LE(r0.output_faces, 321u);
  EXPECT_LE(r1.output_faces, 321u);
  EXPECT_LT(e1.color.mean, 0.5 * e0.color.mean) << e1.color.mean << " vs " << e0.color.mean;
  EXPECT_LT(e1.color.max, 0.25 * e0.color.max) << e1.color.max << " vs " << e0.color.max;
  EXPECT_LT(faces_across_border(weighted), faces_across_border(plain))
      << faces_across_border(weighted) << " vs " << faces_across_border(plain);
  test::expect_valid_simplification(known_grid(input), weighted, r1.vertex_origin);
  for (const Color& c : weighted.colors) {
    EXPECT_TRUE((c.array() >= 0.0f).all() && (c.array() <= 1.0f).all()) << c.transpose();
  }
}

INSTANTIATE_TEST_SUITE_P(QemAndHalfedge, ColourBorder, testing::Values(SimplifyMethod::qem, SimplifyMethod::halfedge));

TEST(SimplifyAttributes, WeightedNormalsKeepANormalBorderOnAFlatSheet) {
  // A flat grid whose normals tilt by 37° right of the border: only the normals tell the two halves apart.
  IndexedMesh input = generate::grid(40, 40);
  for (const Vec3& p : input.positions) input.normals.push_back(p.x() < kBorder ? Vec3(0, 0, 1) : Vec3(0.6, 0, 0.8));
  IndexedMesh plain = input, weighted = input;
  (void)simplify(plain, {.target_ratio = 0.1});
  const SimplifyResult r = simplify(weighted, {.target_ratio = 0.1, .normal_weight = 0.05});
  const AttributeErrorResult e0 = attribute_error(input, plain);
  const AttributeErrorResult e1 = attribute_error(input, weighted);
  EXPECT_LT(e1.normal.mean, 0.5 * e0.normal.mean) << e1.normal.mean << " vs " << e0.normal.mean;
  test::expect_valid_simplification(known_grid(input), weighted, r.vertex_origin);
  for (const Vec3& n : weighted.normals) EXPECT_NEAR(n.norm(), 1.0, 1e-12);
}

TEST(SimplifyAttributes, WeightedUvsKeepAChartBorderOfPerVertexUvs) {
  // Per-vertex UVs that jump by 5 in u at the border (two charts; unlike corner UVs, no seam tells the engine).
  IndexedMesh input = generate::grid(40, 40);
  for (const Vec3& p : input.positions) input.uvs.emplace_back(p.x() + (p.x() < kBorder ? 0 : 5), p.y());
  IndexedMesh plain = input, weighted = input;
  (void)simplify(plain, {.target_ratio = 0.1});
  const SimplifyResult r = simplify(weighted, {.target_ratio = 0.1, .uv_weight = 0.01});
  const AttributeErrorResult e0 = attribute_error(input, plain);
  const AttributeErrorResult e1 = attribute_error(input, weighted);
  EXPECT_LT(e1.uv.mean, 0.5 * e0.uv.mean) << e1.uv.mean << " vs " << e0.uv.mean;
  EXPECT_LT(faces_across_border(weighted), faces_across_border(plain));
  test::expect_valid_simplification(known_grid(input), weighted, r.vertex_origin);
  // Inside a chart the map is affine, so the optimum of a moved vertex is its own UV (not clamped to [0, 1]).
  for (std::size_t v = 0; v < weighted.vertex_count(); ++v) {
    const Vec3& p = weighted.positions[v];
    if (p.x() < 0.5 - 1e-9 || p.x() > 0.525 + 1e-9) {
      EXPECT_NEAR(weighted.uvs[v].x(), p.x() + (p.x() < kBorder ? 0 : 5), 1e-9) << v;
      EXPECT_NEAR(weighted.uvs[v].y(), p.y(), 1e-9) << v;
    }
  }
}

TEST(SimplifyAttributes, QemMovesNormalsToTheOptimumAndKeepsThemUnit) {
  IndexedMesh sphere = generate::icosphere(4);
  sphere.normals = sphere.positions;  // the exact unit normals
  const IndexedMesh input = sphere;
  const SimplifyResult r = simplify(sphere, {.target_ratio = 0.1, .normal_weight = 0.5});
  std::size_t changed = 0;
  for (std::size_t v = 0; v < sphere.vertex_count(); ++v) {
    EXPECT_NEAR(sphere.normals[v].norm(), 1.0, 1e-12);
    // The optimum of a smooth field near the new position: close to the sphere's normal there.
    EXPECT_GT(sphere.normals[v].dot(sphere.positions[v].normalized()), 0.99);
    changed += sphere.normals[v] != input.normals[r.vertex_origin[v]] ? 1 : 0;
  }
  EXPECT_GT(changed, sphere.vertex_count() / 2);  // qem moved most vertices, and their normals with them
}

TEST(SimplifyAttributes, HalfedgeKeepsInputValues) {
  const IndexedMesh input = two_colour_grid();
  IndexedMesh m = input;
  const SimplifyResult r = simplify(m, {.method = SimplifyMethod::halfedge, .target_ratio = 0.2, .color_weight = 1});
  ASSERT_EQ(m.colors.size(), m.vertex_count());
  for (std::size_t v = 0; v < m.vertex_count(); ++v) {
    EXPECT_EQ(m.positions[v], input.positions[r.vertex_origin[v]]);
    EXPECT_EQ(m.colors[v], input.colors[r.vertex_origin[v]]);
  }
}

TEST(SimplifyAttributes, WeightZeroIsTheRunWithoutAttributes) {
  IndexedMesh with = two_colour_grid();
  with.normals.assign(with.vertex_count(), Vec3(0, 0, 1));
  with.uvs.clear();
  for (const Vec3& p : with.positions) with.uvs.emplace_back(p.x(), p.y());
  IndexedMesh without = generate::grid(40, 40);
  const SimplifyResult r_with = simplify(with, {.target_ratio = 0.1});
  const SimplifyResult r_without = simplify(without, {.target_ratio = 0.1});
  EXPECT_EQ(with.positions, without.positions);
  EXPECT_EQ(with.indices, without.indices);
  EXPECT_EQ(r_with.error, r_without.error);
  // A weight for an attribute the mesh does not have changes nothing either.
  IndexedMesh weighted = generate::grid(40, 40);
  (void)simplify(weighted, {.target_ratio = 0.1, .normal_weight = 1, .color_weight = 1, .uv_weight = 1});
  EXPECT_EQ(weighted.positions, without.positions);
  EXPECT_EQ(weighted.indices, without.indices);
}

// A sphere with a red band around its equator: the band's edges are colour borders on a smooth surface.
IndexedMesh banded_sphere(int level) {
  IndexedMesh m = generate::icosphere(level);
  for (const Vec3& p : m.positions) m.colors.push_back(std::abs(p.z()) < 0.2 ? kRed : Color(1, 1, 1, 1));
  return m;
}

TEST(SimplifyAttributes, WeightedColourKeepsABandOnACurvedSurface) {
  // Here the geometry drives the collapse order (unlike on the flat grid, where every collapse is free).
  const IndexedMesh input = banded_sphere(5);
  IndexedMesh plain = input, weighted = input;
  (void)simplify(plain, {.target_ratio = 0.1});
  const SimplifyResult r = simplify(weighted, {.target_ratio = 0.1, .color_weight = 0.1});
  const AttributeErrorResult e0 = attribute_error(input, plain);
  const AttributeErrorResult e1 = attribute_error(input, weighted);
  EXPECT_LT(e1.color.mean, 0.5 * e0.color.mean) << e1.color.mean << " vs " << e0.color.mean;
  EXPECT_LE(r.output_faces, 2049u);
  test::expect_valid_simplification({"sphere", input, 2, 0, 0, 1}, weighted, r.vertex_origin);
}

TEST(SimplifyAttributes, WeightedRunIsIdenticalForAnyThreadCount) {
  const IndexedMesh input = banded_sphere(6);  // 81 920 faces: the edge sweep runs in parallel
  IndexedMesh one = input, two = input;
  const SimplifyResult r1 = simplify(one, {.target_ratio = 0.05, .color_weight = 0.1, .threads = 1});
  const SimplifyResult r2 = simplify(two, {.target_ratio = 0.05, .color_weight = 0.1, .threads = 2});
  EXPECT_EQ(one.positions, two.positions);
  EXPECT_EQ(one.indices, two.indices);
  EXPECT_EQ(one.colors, two.colors);
  EXPECT_EQ(r1.error, r2.error);
  EXPECT_EQ(r1.vertex_origin, r2.vertex_origin);
}

TEST(SimplifyAttributes, StopRulesHoldWithWeights) {
  const IndexedMesh input = banded_sphere(4);
  IndexedMesh by_faces = input;
  const SimplifyResult rf = simplify(by_faces, {.target_faces = 500, .color_weight = 0.1});
  EXPECT_EQ(rf.stop_reason, StopReason::target_faces);
  EXPECT_GE(rf.output_faces, 500u);
  EXPECT_LE(rf.output_faces, 501u);
  // max_error bounds the combined metric, which the colour term raises: the run stops earlier than without it.
  IndexedMesh bounded = input, plain = input;
  const SimplifyResult rb = simplify(bounded, {.target_ratio = 0.01, .max_error = 2e-3, .color_weight = 0.1});
  const SimplifyResult rp = simplify(plain, {.target_ratio = 0.01, .max_error = 2e-3});
  EXPECT_EQ(rb.stop_reason, StopReason::max_error);
  EXPECT_LE(rb.error, 2e-3);
  EXPECT_GT(rb.output_faces, rp.output_faces);
  test::expect_valid_simplification({"sphere", input, 2, 0, 0, 1}, bounded, rb.vertex_origin);
}

TEST(SimplifyAttributes, RejectsNegativeOrNonFiniteWeights) {
  IndexedMesh m = two_colour_grid();
  EXPECT_THROW((void)simplify(m, {.color_weight = -1}), InvalidInput);
  EXPECT_THROW((void)simplify(m, {.normal_weight = std::nan("")}), InvalidInput);
  EXPECT_THROW((void)simplify(m, {.uv_weight = INFINITY}), InvalidInput);
}

}  // namespace
}  // namespace meshlod
