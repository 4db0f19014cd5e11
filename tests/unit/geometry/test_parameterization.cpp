#include "meshlod/geometry/parameterization.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <random>
#include <string>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/core/mesh_measures.hpp"

namespace meshlod::geometry {
namespace {

/// The faces of `mesh` whose centroid satisfies `keep` (vertices are kept, so some may become unreferenced).
template <typename Keep>
IndexedMesh keep_faces(const IndexedMesh& mesh, Keep keep) {
  IndexedMesh out;
  out.positions = mesh.positions;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto [a, b, c] = mesh.triangle(f);
    if (keep((mesh.positions[a] + mesh.positions[b] + mesh.positions[c]) / 3.0)) out.add_triangle(a, b, c);
  }
  return out;
}

/// The upper part of an icosphere (z > 0.2): a curved disk with irregular triangles and unreferenced vertices.
IndexedMesh spherical_cap() {
  return keep_faces(generate::icosphere(3), [](const Vec3& c) { return c.z() > 0.2; });
}

/// A planar grid over [0,1]² whose interior vertices are jittered: planar, but not a regular grid.
IndexedMesh jittered_grid(int n) {
  IndexedMesh grid = generate::grid(n, n);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.3 / n, 0.3 / n);
  for (Vec3& p : grid.positions) {
    if (p.x() > 0 && p.x() < 1 && p.y() > 0 && p.y() < 1) p += Vec3(jitter(rng), jitter(rng), 0);
  }
  return grid;
}

/// Largest distance between the UVs and the best similarity image of the xy positions (least squares, complex
/// form uv ≈ a·z + b with z = x + iy), relative to the UV extent: 0 iff the map is a similarity.
double distance_from_similarity(const IndexedMesh& mesh) {
  using C = std::complex<double>;
  const std::size_t n = mesh.vertex_count();
  C mean_z = 0, mean_w = 0;
  for (std::size_t v = 0; v < n; ++v) {
    mean_z += C(mesh.positions[v].x(), mesh.positions[v].y());
    mean_w += C(mesh.uvs[v].x(), mesh.uvs[v].y());
  }
  mean_z /= static_cast<double>(n);
  mean_w /= static_cast<double>(n);
  C num = 0;
  double den = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const C z = C(mesh.positions[v].x(), mesh.positions[v].y()) - mean_z;
    num += std::conj(z) * (C(mesh.uvs[v].x(), mesh.uvs[v].y()) - mean_w);
    den += std::norm(z);
  }
  const C a = num / den;
  double worst = 0;
  for (std::size_t v = 0; v < n; ++v) {
    const C z = C(mesh.positions[v].x(), mesh.positions[v].y()) - mean_z;
    worst = std::max(worst, std::abs(a * z + mean_w - C(mesh.uvs[v].x(), mesh.uvs[v].y())));
  }
  return worst;
}

TEST(Parameterization, UniformTutteOfARegularGridOnASquareIsTheIdentity) {
  // On a regular triangulated grid every interior vertex is the average of its six neighbours, and the square's
  // corners go to the grid's corners (its sharpest boundary vertices), the sides by arc length: the identity (up
  // to a quarter turn, whichever corner comes first) is the exact solution.
  IndexedMesh grid = generate::grid(12, 12);
  const auto r = parameterize(grid, {.method = ParameterizationMethod::tutte,
                                     .weight = TutteWeight::uniform,
                                     .boundary = BoundaryShape::square});
  ASSERT_EQ(grid.uvs.size(), grid.vertex_count());
  EXPECT_LT(distance_from_similarity(grid), 1e-12);
  for (const Vec2& uv : grid.uvs) {
    EXPECT_TRUE(uv.x() > -1e-12 && uv.x() < 1 + 1e-12 && uv.y() > -1e-12 && uv.y() < 1 + 1e-12);
  }
  EXPECT_EQ(r.boundary_vertices, 48u);
  EXPECT_EQ(r.vertices, 169u);
  EXPECT_EQ(r.distortion.flipped_triangles, 0u);
  EXPECT_LT(r.distortion.angle_max, 1e-10);
  EXPECT_LT(r.distortion.area_max, 1e-10);
}

TEST(Parameterization, TutteFixesTheBoundaryOnTheUnitCircleByArcLength) {
  IndexedMesh cap = spherical_cap();
  for (TutteWeight weight : {TutteWeight::uniform, TutteWeight::cotangent, TutteWeight::mean_value}) {
    const auto r = parameterize(cap, {.method = ParameterizationMethod::tutte, .weight = weight});
    const Connectivity topology(cap);
    const std::vector<Index> loop = topology.boundary_loops().front();
    double perimeter = 0;
    for (std::size_t k = 0; k < loop.size(); ++k) {
      perimeter += (cap.positions[loop[(k + 1) % loop.size()]] - cap.positions[loop[k]]).norm();
    }
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const Vec2 a = cap.uvs[loop[k]] - Vec2(0.5, 0.5), b = cap.uvs[loop[(k + 1) % loop.size()]] - Vec2(0.5, 0.5);
      EXPECT_NEAR(a.norm(), 0.5, 1e-12);
      // Counter-clockwise, and the angle between consecutive vertices is their share of the perimeter.
      const double step = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
      const double length = (cap.positions[loop[(k + 1) % loop.size()]] - cap.positions[loop[k]]).norm();
      EXPECT_NEAR(step, 2 * std::numbers::pi * length / perimeter, 1e-9);
    }
    // Positive weights (uniform, mean value) guarantee a bijection (Tutte, Floater); cotangent weights are
    // positive on this mesh too.
    EXPECT_EQ(r.distortion.flipped_triangles, 0u) << static_cast<int>(weight);
    for (Index v : cap.indices) EXPECT_LE((cap.uvs[v] - Vec2(0.5, 0.5)).norm(), 0.5 + 1e-12);
  }
}

TEST(Parameterization, UnreferencedVerticesGetZeroUvsAndAreNotCounted) {
  IndexedMesh cap = spherical_cap();
  std::vector<bool> used(cap.vertex_count(), false);
  for (Index v : cap.indices) used[v] = true;
  const auto r = parameterize(cap, {.method = ParameterizationMethod::lscm});
  EXPECT_EQ(r.vertices, static_cast<std::size_t>(std::count(used.begin(), used.end(), true)));
  ASSERT_LT(r.vertices, cap.vertex_count());
  for (std::size_t v = 0; v < cap.vertex_count(); ++v) {
    if (!used[v]) {
      EXPECT_EQ(cap.uvs[v], Vec2::Zero());
    }
  }
}

TEST(Parameterization, HarmonicAndMeanValueMapsOfAPlanarSquareDomainAreTheIdentityWithASquareBoundary) {
  // A planar mesh with the boundary already on the square: the identity is harmonic (cotangent weights reproduce
  // linear functions) and mean-value coordinates reproduce linear functions too (Floater 2003), even jittered.
  for (TutteWeight weight : {TutteWeight::cotangent, TutteWeight::mean_value}) {
    IndexedMesh grid = jittered_grid(10);
    const auto r = parameterize(grid, {.method = ParameterizationMethod::tutte, .weight = weight,
                                       .boundary = BoundaryShape::square});
    EXPECT_LT(distance_from_similarity(grid), 1e-10);
    EXPECT_LT(r.distortion.angle_max, 1e-9);
  }
}

TEST(Parameterization, LscmAndArapOfAPlanarMeshAreSimilarities) {
  // A planar mesh has a zero-energy conformal map (itself), so LSCM must find a similarity of it; it is also its
  // own isometric flattening, so ARAP must keep it.
  for (ParameterizationMethod method : {ParameterizationMethod::lscm, ParameterizationMethod::arap}) {
    IndexedMesh grid = jittered_grid(10);
    for (Vec3& p : grid.positions) p.x() *= 2.5;  // not a square, so the fit into [0,1]² is visible
    const auto r = parameterize(grid, {.method = method});
    EXPECT_LT(distance_from_similarity(grid), 1e-9);
    EXPECT_LT(r.distortion.angle_max, 1e-8);
    EXPECT_LT(r.distortion.area_max, 1e-8);
    EXPECT_EQ(r.distortion.flipped_triangles, 0u);
    ASSERT_NE(r.pinned[0], kInvalidIndex);
    // The pinned pair is the diagonal of the 2.5 × 1 rectangle, the farthest pair of boundary vertices.
    EXPECT_NEAR((grid.positions[r.pinned[0]] - grid.positions[r.pinned[1]]).norm(), std::hypot(2.5, 1.0), 1e-12);
    double lo_u = 1, hi_u = 0, lo_v = 1, hi_v = 0;
    for (const Vec2& uv : grid.uvs) {
      lo_u = std::min(lo_u, uv.x()), hi_u = std::max(hi_u, uv.x());
      lo_v = std::min(lo_v, uv.y()), hi_v = std::max(hi_v, uv.y());
    }
    EXPECT_NEAR(lo_u, 0, 1e-12);
    EXPECT_NEAR(lo_v, 0, 1e-12);
    EXPECT_NEAR(std::max(hi_u, hi_v), 1, 1e-12);
  }
}

TEST(Parameterization, EachMethodWinsOnTheEnergyItMinimizesOnACurvedCap) {
  IndexedMesh tutte = spherical_cap(), lscm = tutte, arap = tutte;
  const auto t = parameterize(tutte, {.method = ParameterizationMethod::tutte, .weight = TutteWeight::uniform});
  const auto l = parameterize(lscm, {.method = ParameterizationMethod::lscm});
  const auto a = parameterize(arap, {.method = ParameterizationMethod::arap});
  for (const auto* r : {&t, &l, &a}) EXPECT_EQ(r->distortion.flipped_triangles, 0u);
  EXPECT_LT(l.distortion.conformal_energy, t.distortion.conformal_energy);
  EXPECT_LT(l.distortion.angle_mean, t.distortion.angle_mean);
  EXPECT_LT(a.distortion.arap_energy, l.distortion.arap_energy);
  EXPECT_LT(a.distortion.arap_energy, t.distortion.arap_energy);
  EXPECT_LT(a.distortion.area_mean, l.distortion.area_mean);
  // The cap is far from developable: none of them is free of distortion.
  EXPECT_GT(a.distortion.angle_mean, 1e-3);
  EXPECT_GT(a.iterations, 1);
  EXPECT_LT(a.iterations, 100);
  EXPECT_GT(a.arap_energy, 0);
}

TEST(Parameterization, ArapReducesItsEnergyMonotonicallyAsIterationsGrow) {
  double previous = std::numeric_limits<double>::infinity();
  for (int iterations : {1, 2, 4, 8}) {
    IndexedMesh cap = spherical_cap();
    const auto r = parameterize(cap, {.method = ParameterizationMethod::arap, .max_iterations = iterations,
                                      .tolerance = 1e-300});
    EXPECT_EQ(r.iterations, iterations);
    EXPECT_LT(r.arap_energy, previous);
    previous = r.arap_energy;
  }
}

TEST(Parameterization, ExistingCornerUvsAreReplacedByTheNewVertexUvs) {
  IndexedMesh grid = generate::grid(3, 3);
  grid.corner_uvs.values = {Vec2(7, 7)};
  grid.corner_uvs.indices.assign(grid.indices.size(), 0);
  parameterize(grid);
  EXPECT_TRUE(grid.corner_uvs.empty());
  EXPECT_EQ(grid.uvs.size(), grid.vertex_count());
}

TEST(Parameterization, NonDiskMeshesAreRefusedWithTheReason) {
  const auto message = [](IndexedMesh mesh) {
    try {
      parameterize(mesh);
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(generate::icosphere(2)).find("closed (genus 0"), std::string::npos);
  EXPECT_NE(message(generate::torus(12, 6)).find("closed (genus 1"), std::string::npos);
  const IndexedMesh annulus =
      keep_faces(generate::grid(8, 8), [](const Vec3& c) { return (c - Vec3(0.5, 0.5, 0)).norm() > 0.2; });
  EXPECT_NE(message(annulus).find("2 boundary loops"), std::string::npos) << message(annulus);
  IndexedMesh holed_torus = generate::torus(12, 6);
  holed_torus.indices.resize(holed_torus.indices.size() - 3);
  EXPECT_NE(message(holed_torus).find("genus 1"), std::string::npos) << message(holed_torus);
  IndexedMesh two = generate::grid(2, 2);
  IndexedMesh other = generate::grid(2, 2);
  const auto offset = static_cast<Index>(two.vertex_count());
  for (const Vec3& p : other.positions) two.positions.push_back(p + Vec3(5, 0, 0));
  for (Index v : other.indices) two.indices.push_back(v + offset);
  EXPECT_NE(message(two).find("2 connected components"), std::string::npos) << message(two);
  EXPECT_NE(message(generate::bowtie()).find("not manifold"), std::string::npos);
  EXPECT_NE(message(generate::edge_fan(3)).find("not manifold"), std::string::npos);
  IndexedMesh flipped = generate::grid(2, 2);
  std::swap(flipped.indices[0], flipped.indices[1]);
  EXPECT_NE(message(flipped).find("opposite orientation"), std::string::npos) << message(flipped);
  IndexedMesh degenerate = generate::grid(2, 2);
  degenerate.positions.push_back(Vec3(0.5, 0, 0));
  degenerate.add_triangle(0, 1, static_cast<Index>(degenerate.vertex_count() - 1));
  EXPECT_NE(message(degenerate).find("zero area"), std::string::npos) << message(degenerate);
  IndexedMesh quads;
  quads.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  quads.indices = {0, 1, 2, 3};
  quads.face_offsets = {0, 4};
  EXPECT_NE(message(quads).find("triangle mesh"), std::string::npos);
  EXPECT_NE(message(IndexedMesh{}).find("no faces"), std::string::npos) << message(IndexedMesh{});
}

TEST(Parameterization, SettingsOutOfRangeAndATooShortSquareBoundaryAreRefused) {
  IndexedMesh triangle;
  triangle.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  triangle.add_triangle(0, 1, 2);
  EXPECT_THROW(parameterize(triangle, {.method = ParameterizationMethod::tutte, .boundary = BoundaryShape::square}),
               InvalidInput);
  EXPECT_EQ(parameterize(triangle, {.method = ParameterizationMethod::tutte}).distortion.flipped_triangles, 0u);
  IndexedMesh grid = generate::grid(2, 2);
  EXPECT_THROW(parameterize(grid, {.method = ParameterizationMethod::arap, .max_iterations = 0}), InvalidInput);
  EXPECT_THROW(parameterize(grid, {.method = ParameterizationMethod::arap, .tolerance = 0}), InvalidInput);
}

TEST(ParameterizationDistortion, AStretchByTwoHasTheClosedFormEnergies) {
  // uv = (x, 2y) on a planar grid: σ = (2, 1), normalized to equal area σ = (√2, 1/√2).
  const IndexedMesh grid = generate::grid(4, 4);
  std::vector<Vec2> uvs;
  for (const Vec3& p : grid.positions) uvs.emplace_back(p.x(), 2 * p.y());
  const ParameterizationDistortion d = measure_distortion(grid, uvs);
  const double s1 = std::sqrt(2.0), s2 = 1 / std::sqrt(2.0);
  EXPECT_NEAR(d.mips_energy, s1 / s2 + s2 / s1, 1e-12);
  EXPECT_NEAR(d.conformal_energy, 0.5 * (s1 - s2) * (s1 - s2), 1e-12);
  EXPECT_NEAR(d.arap_energy, (s1 - 1) * (s1 - 1) + (s2 - 1) * (s2 - 1), 1e-12);
  EXPECT_NEAR(d.area_mean, 0, 1e-12);
  // The grid's right isosceles triangles: the 45° corners become atan(2) and atan(1/2) (+-18.43°), the right angle
  // stays (the legs stay axis-aligned).
  EXPECT_NEAR(d.angle_max, std::atan(2.0) - std::numbers::pi / 4, 1e-12);
  EXPECT_EQ(d.flipped_triangles, 0u);
}

TEST(ParameterizationDistortion, MirroredImagesAreNotFlippedButFoldedTrianglesAre) {
  const IndexedMesh grid = generate::grid(4, 4);
  std::vector<Vec2> mirrored;
  for (const Vec3& p : grid.positions) mirrored.emplace_back(p.x(), -p.y());
  EXPECT_EQ(measure_distortion(grid, mirrored).flipped_triangles, 0u);
  std::vector<Vec2> folded;
  for (const Vec3& p : grid.positions) folded.emplace_back(p.x(), p.y());
  // Vertex 6 is interior (row 1, column 1); moving it past its neighbour folds the triangles around it.
  ASSERT_EQ(grid.positions[6], Vec3(0.25, 0.25, 0));
  folded[6] = Vec2(0.6, 0.6);
  const ParameterizationDistortion d = measure_distortion(grid, folded);
  EXPECT_GT(d.flipped_triangles, 0u);
  EXPECT_LT(d.flipped_triangles, 6u);
  EXPECT_THROW((void)measure_distortion(grid, std::vector<Vec2>(3)), InvalidInput);
  EXPECT_THROW((void)measure_distortion(grid, std::vector<Vec2>(grid.vertex_count(), Vec2(1, 1))), InvalidInput);
}

}  // namespace
}  // namespace meshlod::geometry
