#include "meshlod/geometry/smoothing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/core/mesh_measures.hpp"

namespace meshlod::geometry {
namespace {

IndexedMesh noisy_sphere(double radius = 1.0) {
  IndexedMesh sphere = generate::icosphere(3, radius);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.03 * radius, 0.03 * radius);
  for (Vec3& p : sphere.positions) p += u(rng) * p.normalized();
  return sphere;
}

/// Standard deviation of the distance to the origin, relative to its mean: 0 for a perfect sphere.
double radial_roughness(const IndexedMesh& mesh) {
  double sum = 0, sum2 = 0;
  for (const Vec3& p : mesh.positions) sum += p.norm(), sum2 += p.squaredNorm();
  const double n = static_cast<double>(mesh.vertex_count()), mean = sum / n;
  return std::sqrt(std::max(0.0, sum2 / n - mean * mean)) / mean;
}

TEST(Smoothing, TaubinKeepsTheVolumeOfANoisySphereBetterThanLaplacian) {
  const IndexedMesh input = noisy_sphere();
  const double volume = signed_volume(input);
  IndexedMesh laplacian = input, taubin = input;
  const auto lr = smooth(laplacian, {.method = SmoothingMethod::laplacian, .iterations = 20});
  const auto tr = smooth(taubin, {.method = SmoothingMethod::taubin, .iterations = 20});
  EXPECT_NEAR(lr.volume_before, volume, 1e-12);
  const double laplacian_loss = std::abs(lr.volume_after - volume) / volume;
  const double taubin_loss = std::abs(tr.volume_after - volume) / volume;
  EXPECT_GT(laplacian_loss, 0.05);
  EXPECT_LT(taubin_loss, 0.02);
  EXPECT_LT(taubin_loss, laplacian_loss / 5);
  // Both remove the noise.
  EXPECT_LT(radial_roughness(taubin), radial_roughness(input) / 3);
  EXPECT_LT(radial_roughness(laplacian), radial_roughness(input) / 2);
  EXPECT_EQ(tr.iterations, 20);
  EXPECT_GT(tr.max_displacement, 0);
}

TEST(Smoothing, BoundaryAndSelectedVerticesStayExactlyFixed) {
  IndexedMesh grid = generate::grid(12, 12);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (Vec3& p : grid.positions) p.z() = u(rng);
  const Connectivity topology(grid);
  const std::vector<Index> selected = {40, 77, 100};
  for (SmoothingMethod method : {SmoothingMethod::laplacian, SmoothingMethod::taubin, SmoothingMethod::implicit}) {
    for (LaplacianWeight weight : {LaplacianWeight::uniform, LaplacianWeight::cotangent}) {
      IndexedMesh mesh = grid;
      const auto result = smooth(mesh, {.method = method, .weight = weight, .iterations = 5, .time_step = 0.01,
                                        .fixed_vertices = selected});
      std::size_t fixed = 0, moved = 0;
      for (Index v = 0; v < mesh.vertex_count(); ++v) {
        const bool is_fixed = topology.is_boundary_vertex(v) || std::count(selected.begin(), selected.end(), v);
        if (is_fixed) {
          ++fixed;
          EXPECT_EQ(mesh.positions[v], grid.positions[v]) << "vertex " << v;
        } else {
          moved += mesh.positions[v] != grid.positions[v];
        }
      }
      EXPECT_EQ(result.fixed_vertices, fixed);
      EXPECT_EQ(moved, mesh.vertex_count() - fixed);
    }
  }
}

TEST(Smoothing, ImplicitFlowShrinksASphereLikeMeanCurvatureFlow) {
  // dx/dt = −2H·n on a sphere gives dr/dt = −2/r. One semi-implicit step keeps the operator of the old sphere
  // (cotangents are scale-invariant, masses are r0²-areas), so L·x1 = −2·A0·(r1/r0²)·n and r1 = r0 / (1 + 2·dt/r0²).
  const IndexedMesh sphere = generate::icosphere(3, 1.0);
  const double diagonal = sphere.bounding_box().diagonal();
  IndexedMesh mesh = sphere;
  const double step = 0.002;
  smooth(mesh, {.method = SmoothingMethod::implicit, .weight = LaplacianWeight::cotangent, .iterations = 1,
                .time_step = step});
  const double dt = step * diagonal * diagonal;
  const double expected = 1 / (1 + 2 * dt);
  double mean = 0;
  for (const Vec3& p : mesh.positions) mean += p.norm();
  mean /= static_cast<double>(mesh.vertex_count());
  EXPECT_NEAR(mean, expected, 0.01 * (1 - expected) + 1e-3);
  EXPECT_LT(radial_roughness(mesh), 1e-3);
}

TEST(Smoothing, LdltAndConjugateGradientAgree) {
  const IndexedMesh input = noisy_sphere();
  IndexedMesh a = input, b = input;
  const SmoothingSettings base{.method = SmoothingMethod::implicit, .weight = LaplacianWeight::cotangent,
                               .iterations = 3, .time_step = 1e-3};
  SmoothingSettings cg = base;
  cg.solver = SparseSolver::conjugate_gradient;
  smooth(a, base);
  const auto result = smooth(b, cg);
  EXPECT_GT(result.solver_iterations, 0);
  EXPECT_LT(result.solver_error, 1e-9);
  for (std::size_t v = 0; v < a.vertex_count(); ++v) EXPECT_LT((a.positions[v] - b.positions[v]).norm(), 1e-7);
}

TEST(Smoothing, ImplicitFlowCanPreserveTheVolume) {
  IndexedMesh mesh = noisy_sphere(2.0);
  const auto result = smooth(mesh, {.method = SmoothingMethod::implicit, .weight = LaplacianWeight::cotangent,
                                    .iterations = 5, .time_step = 1e-3, .preserve_volume = true});
  EXPECT_NEAR(result.volume_after, result.volume_before, 1e-9 * result.volume_before);
  EXPECT_LT(radial_roughness(mesh), radial_roughness(noisy_sphere(2.0)) / 3);
}

TEST(Smoothing, RejectsBadSettings) {
  IndexedMesh mesh = generate::icosphere(1);
  EXPECT_THROW(smooth(mesh, {.iterations = -1}), InvalidInput);
  EXPECT_THROW(smooth(mesh, {.method = SmoothingMethod::taubin, .lambda = 0.5, .mu = -0.4}), InvalidInput);
  EXPECT_THROW(smooth(mesh, {.method = SmoothingMethod::laplacian, .lambda = 1.5}), InvalidInput);
  EXPECT_THROW(smooth(mesh, {.method = SmoothingMethod::implicit, .time_step = 0}), InvalidInput);
  EXPECT_THROW(smooth(mesh, {.fixed_vertices = {100000}}), InvalidInput);
}

}  // namespace
}  // namespace meshlod::geometry
