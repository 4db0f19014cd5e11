#include "meshlod/geometry/curvature.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/core/mesh_measures.hpp"
#include "test_meshes.hpp"

namespace meshlod::geometry {
namespace {

constexpr double kPi = std::numbers::pi;

IndexedMesh jittered(IndexedMesh mesh, double amount, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amount, amount);
  for (Vec3& p : mesh.positions) p += Vec3(u(rng), u(rng), u(rng));
  return mesh;
}

double mean_of(const std::vector<double>& values) {
  double sum = 0;
  for (double x : values) sum += x;
  return sum / static_cast<double>(values.size());
}

TEST(GaussBonnet, HoldsExactlyOnTheManifoldSuite) {
  for (const auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    const Connectivity topology(known.mesh);
    for (VertexArea area : {VertexArea::barycentric, VertexArea::mixed_voronoi}) {
      const GaussianCurvature k = gaussian_curvature(known.mesh, topology, area);
      EXPECT_NEAR(k.total(), 2 * kPi * known.euler_characteristic, 1e-9);
    }
  }
}

TEST(GaussBonnet, HoldsOnJitteredSpheresToriPlatesAndOpenGrids) {
  struct Case {
    const char* name;
    IndexedMesh mesh;
    int chi;
  };
  std::vector<Case> cases;
  cases.push_back({"sphere", jittered(generate::icosphere(3, 3.0), 0.05, 1), 2});
  cases.push_back({"torus", jittered(generate::torus(40, 16, 2.0, 0.5), 0.02, 2), 0});
  cases.push_back({"three_holed_plate", jittered(generate::holed_plate(3), 0.01, 3), -4});
  cases.push_back({"grid", jittered(generate::grid(12, 9), 0.02, 4), 1});
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const Connectivity topology(c.mesh);
    ASSERT_EQ(topology.euler_characteristic(), c.chi);
    const GaussianCurvature k = gaussian_curvature(c.mesh, topology);
    EXPECT_NEAR(k.total(), 2 * kPi * c.chi, 1e-9);
    // The boundary term is what makes an open mesh work: a grid's interior alone sums to ~0, not 2π.
    if (c.chi == 1) {
      EXPECT_GT(std::abs(k.total_geodesic_curvature), 5.0);
    }
  }
}

TEST(VertexAreas, SumToTheSurfaceArea) {
  for (const auto& known : test::manifold_suite()) {
    SCOPED_TRACE(known.name);
    const double total = surface_area(known.mesh);
    for (VertexArea kind : {VertexArea::barycentric, VertexArea::mixed_voronoi}) {
      double sum = 0;
      for (double a : vertex_areas(known.mesh, kind)) {
        EXPECT_GE(a, 0);
        sum += a;
      }
      EXPECT_NEAR(sum, total, 1e-9 * total);
    }
  }
}

TEST(Curvature, SphereOfRadiusRHasMeanOneOverRAndGaussianOneOverRSquared) {
  for (double r : {0.5, 2.0}) {
    SCOPED_TRACE(r);
    const IndexedMesh sphere = generate::icosphere(4, r);
    const Connectivity topology(sphere);
    const GaussianCurvature k = gaussian_curvature(sphere, topology);
    EXPECT_NEAR(mean_of(k.pointwise) * r * r, 1.0, 0.01);
    for (double x : k.pointwise) EXPECT_NEAR(x * r * r, 1.0, 0.06);
    for (MeanCurvatureMethod method : {MeanCurvatureMethod::edges, MeanCurvatureMethod::cotangent}) {
      const MeanCurvature h = mean_curvature(sphere, topology, method);
      for (double x : h.pointwise) EXPECT_NEAR(x * r, 1.0, 0.03);
    }
    const PrincipalCurvatures p = principal_curvatures(sphere, topology);
    const auto absolute = absolute_curvature(p);
    for (std::size_t v = 0; v < sphere.vertex_count(); ++v) {
      EXPECT_NEAR(p.k1[v] * r, 1.0, 0.02);
      EXPECT_NEAR(p.k2[v] * r, 1.0, 0.02);
      EXPECT_GE(p.k1[v], p.k2[v]);
      EXPECT_NEAR(absolute[v] * r, 2.0, 0.04);
      EXPECT_NEAR(p.d1[v].dot(p.normal[v]), 0.0, 1e-3);  // tangent to the fitted graph, not the vertex normal
      EXPECT_NEAR(p.d1[v].dot(p.d2[v]), 0.0, 1e-6);
    }
  }
}

TEST(Curvature, TorusPrincipalCurvaturesAndDirections) {
  // Major radius R = 2, minor r = 0.5: at the outer equator κ1 = 1/r along the tube, κ2 = 1/(R + r) around the
  // axis; at the inner equator κ2 = −1/(R − r) (saddle).
  const double R = 2.0, r = 0.5;
  const IndexedMesh torus = generate::torus(120, 48, R, r);
  const Connectivity topology(torus);
  const PrincipalCurvatures p = principal_curvatures(torus, topology);
  int outer = 0, inner = 0;
  for (std::size_t v = 0; v < torus.vertex_count(); ++v) {
    const Vec3& x = torus.positions[v];
    const double rho = std::hypot(x.x(), x.y());
    if (std::abs(x.z()) > 1e-9) continue;
    if (std::abs(rho - (R + r)) < 1e-9) {
      ++outer;
      EXPECT_NEAR(p.k1[v], 1 / r, 0.02 / r);
      EXPECT_NEAR(p.k2[v], 1 / (R + r), 0.02 / (R + r));
      EXPECT_GT(std::abs(p.d1[v].z()), 0.999);  // the tube's circle runs vertically at the equator
    } else if (std::abs(rho - (R - r)) < 1e-9) {
      ++inner;
      EXPECT_NEAR(p.k1[v], 1 / r, 0.02 / r);
      EXPECT_NEAR(p.k2[v], -1 / (R - r), 0.02 / (R - r));
    }
  }
  EXPECT_GT(outer, 0);
  EXPECT_GT(inner, 0);
}

TEST(Curvature, FlatGridHasNoCurvature) {
  const IndexedMesh grid = generate::grid(10, 10);
  const Connectivity topology(grid);
  const GaussianCurvature k = gaussian_curvature(grid, topology);
  for (double x : k.angle_defect) EXPECT_NEAR(x, 0.0, 1e-12);
  for (MeanCurvatureMethod method : {MeanCurvatureMethod::edges, MeanCurvatureMethod::cotangent}) {
    for (double x : mean_curvature(grid, topology, method).pointwise) EXPECT_NEAR(x, 0.0, 1e-9);
  }
  const PrincipalCurvatures p = principal_curvatures(grid, topology);
  for (std::size_t v = 0; v < grid.vertex_count(); ++v) {
    EXPECT_NEAR(p.k1[v], 0.0, 1e-9);
    EXPECT_NEAR(p.k2[v], 0.0, 1e-9);
  }
}

TEST(Curvature, CubeEdgesAreConvexRightAngles) {
  const IndexedMesh cube = generate::cube(1);
  const Connectivity topology(cube);
  const auto beta = dihedral_angles(cube, topology);
  int convex = 0;
  for (double b : beta) {
    if (std::abs(b - kPi / 2) < 1e-12) {
      ++convex;
    } else {
      EXPECT_NEAR(b, 0.0, 1e-12);
    }
  }
  EXPECT_EQ(convex, 12);
  // Turned inside out, every edge becomes concave and the mean curvature changes sign.
  IndexedMesh inverted = cube;
  for (std::size_t f = 0; f < inverted.face_count(); ++f) std::swap(inverted.indices[3 * f], inverted.indices[3 * f + 1]);
  const Connectivity inverted_topology(inverted);
  const MeanCurvature h = mean_curvature(cube, topology, MeanCurvatureMethod::edges);
  const MeanCurvature hi = mean_curvature(inverted, inverted_topology, MeanCurvatureMethod::edges);
  for (std::size_t v = 0; v < cube.vertex_count(); ++v) {
    EXPECT_GT(h.integral[v], 0);
    EXPECT_NEAR(hi.integral[v], -h.integral[v], 1e-12);
  }
}

TEST(Curvature, RejectsBadInput) {
  const IndexedMesh sphere = generate::icosphere(1);
  const Connectivity topology(sphere);
  EXPECT_THROW((void)principal_curvatures(sphere, topology, {.rings = 0}), InvalidInput);
  const Connectivity other(generate::icosphere(2));
  EXPECT_THROW((void)gaussian_curvature(sphere, other), InvalidInput);
  IndexedMesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.indices = {0, 1, 2, 3};
  quad.face_offsets = {0, 4};
  EXPECT_THROW((void)vertex_areas(quad), InvalidInput);
}

}  // namespace
}  // namespace meshlod::geometry
