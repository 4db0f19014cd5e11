#include "meshlod/maps/verified_remesh.hpp"

#include <gtest/gtest.h>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"

namespace meshlod::maps {
namespace {

// A 48 × 24 torus at ε = 1 %: the plain adaptive remesh meets its estimate E(t) ≤ ε·B, but between E's sample
// points the flat triangles are farther from the torus than ε·B.
struct TorusCase {
  IndexedMesh mesh = generate::torus(48, 24);
  Hierarchy hierarchy = build_hierarchy(mesh);
  double bound = 0.01 * largest_box_side(mesh);
  CompareSettings measure{.samples = 200000};
  CompareSettings check{.samples = 20000};
};

TEST(VerifiedRemesh, TightensUntilTheMeasuredDistanceIsWithinTheBound) {
  const TorusCase t;
  const RemeshResult plain = adaptive_remesh(t.mesh, t.hierarchy, {.tolerance = 0.01});
  ASSERT_TRUE(plain.is_bound_met);
  ASSERT_GT(compare(t.mesh, plain.mesh, t.measure).hausdorff, t.bound) << "the case no longer shows the gap";

  const VerifiedRemeshResult r = verified_adaptive_remesh(t.mesh, t.hierarchy, {.remesh = {.tolerance = 0.01}, .check = t.check, .confirm = t.measure});
  EXPECT_TRUE(r.is_verified);
  EXPECT_GT(r.rounds, 1);
  EXPECT_LT(r.remesh_tolerance, 0.01);
  EXPECT_LE(r.distances.hausdorff, t.bound);
  // Measured again with other samples (another seed, denser): still within the bound.
  CompareSettings other = t.measure;
  other.seed = 7;
  EXPECT_LE(compare(t.mesh, r.remesh.mesh, other).hausdorff, t.bound);
  EXPECT_GT(r.remesh.mesh.face_count(), plain.mesh.face_count());
}

TEST(VerifiedRemesh, TheConfirmingMeasurementOverrulesALightCheck) {
  // A check of 64 samples without peak climbing sees hardly more than the vertices, where the remesh is within
  // the bound; the full measurement is what decides, and what is returned.
  const TorusCase t;
  const CompareSettings blind{.samples = 64, .include_vertices = false, .refine_max = false};
  const VerifiedRemeshResult r = verified_adaptive_remesh(
      t.mesh, t.hierarchy, {.remesh = {.tolerance = 0.01}, .check = blind, .confirm = t.measure, .certify = false});
  EXPECT_TRUE(r.is_verified);
  EXPECT_FALSE(r.is_certified);
  EXPECT_GT(r.rounds, 1);
  EXPECT_EQ(r.distances.samples, t.measure.samples);
  EXPECT_LE(r.distances.hausdorff, t.bound);
}

TEST(VerifiedRemesh, ACertificateProvesTheBoundWithoutTheFullMeasurement) {
  const TorusCase t;
  const RemeshResult plain = adaptive_remesh(t.mesh, t.hierarchy, {.tolerance = 0.01});
  EXPECT_FALSE(certify_hausdorff_within(t.mesh, plain.mesh, t.bound).is_within) << "proved a remesh measured over";

  const VerifiedRemeshResult r = verified_adaptive_remesh(t.mesh, t.hierarchy, {.remesh = {.tolerance = 0.01}, .check = t.check, .confirm = t.measure});
  ASSERT_TRUE(r.is_certified);
  EXPECT_TRUE(r.is_verified);
  EXPECT_EQ(r.distances.samples, t.check.samples);  // the light check is what was measured
  EXPECT_LE(r.certificate.upper_bound, t.bound);
  EXPECT_LE(r.measured_distance(), r.certificate.upper_bound);
  EXPECT_GE(r.measured_distance(), r.distances.hausdorff);
  // A denser measurement with other samples never exceeds the proved bound.
  CompareSettings other = t.measure;
  other.seed = 7;
  EXPECT_LE(compare(t.mesh, r.remesh.mesh, other).hausdorff, r.certificate.upper_bound);
}

TEST(VerifiedRemesh, KeepsTheFirstRemeshWhenItIsAlreadyWithin) {
  // On a sphere the flat triangles' largest distance is at the points E(t) samples (their centroids).
  const IndexedMesh sphere = generate::icosphere(3);
  const Hierarchy hierarchy = build_hierarchy(sphere);
  const VerifiedRemeshResult r =
      verified_adaptive_remesh(sphere, hierarchy, {.remesh = {.tolerance = 0.01}, .check = {.samples = 20000}, .confirm = {.samples = 100000}});
  ASSERT_TRUE(r.is_verified);
  EXPECT_EQ(r.rounds, 1);
  EXPECT_EQ(r.remesh_tolerance, 0.01);
  EXPECT_EQ(r.remesh.mesh.positions, adaptive_remesh(sphere, hierarchy, {.tolerance = 0.01}).mesh.positions);
}

TEST(VerifiedRemesh, StopsWhenTheRemeshMissesItsOwnEstimate) {
  const TorusCase t;
  const VerifiedRemeshResult r =
      verified_adaptive_remesh(t.mesh, t.hierarchy, {.remesh = {.tolerance = 1e-5, .max_level = 1}, .check = t.check, .confirm = t.measure});
  EXPECT_FALSE(r.is_verified);
  EXPECT_FALSE(r.remesh.is_bound_met);
  EXPECT_EQ(r.rounds, 1);
}

TEST(VerifiedRemesh, RejectsBadRounds) {
  const TorusCase t;
  EXPECT_THROW((void)verified_adaptive_remesh(t.mesh, t.hierarchy, {.remesh = {}, .check = {}, .confirm = {}, .max_rounds = 0}), InvalidInput);
}

}  // namespace
}  // namespace meshlod::maps
