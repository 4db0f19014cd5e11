#include "meshlod/metrics/hausdorff_certificate.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/io/mesh_io.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "skip_under_sanitizers.hpp"

namespace meshlod {
namespace {

IndexedMesh translated(IndexedMesh mesh, const Vec3& by) {
  for (Vec3& p : mesh.positions) p += by;
  return mesh;
}

/// The roof z = |x| + lift over [-1, 1] x [0, 1], nx columns (even, so one column of vertices lies on the crease).
IndexedMesh roof(int nx, int ny, double lift) {
  IndexedMesh mesh = translated(generate::grid(nx, ny, 2.0, 1.0), Vec3(-1, 0, 0));
  for (Vec3& p : mesh.positions) p.z() = std::abs(p.x()) + lift;
  return mesh;
}

// In a plane, a piece of A over an edge of B has a corner e off either face of B, at sqrt(d² + e²): it is proved
// once split below e = d·sqrt(2m) for a margin m over the offset d, and never below d.
TEST(HausdorffCertificate, PlaneAgainstItsOffsetIsProvedAboveTheOffsetOnly) {
  const IndexedMesh a = generate::grid(12, 9, 2.0, 1.5);
  const double d = 0.037;
  const IndexedMesh b = translated(generate::grid(5, 7, 2.0, 1.5), Vec3(0, 0, d));  // another tessellation
  const HausdorffCertificate above = certify_hausdorff_within(a, b, d * 1.01);
  EXPECT_TRUE(above.is_within);
  EXPECT_LE(above.upper_bound, d * 1.01);
  EXPECT_GE(above.upper_bound, d);
  EXPECT_NEAR(above.lower_bound, d, 1e-15);
  EXPECT_EQ(above.a_to_b.unproved + above.b_to_a.unproved, 0u);
  const HausdorffCertificate below = certify_hausdorff_within(a, b, d * (1 - 1e-9));
  EXPECT_FALSE(below.is_within);
  EXPECT_GT(below.a_to_b.unproved, 0u);
  EXPECT_GT(below.b_to_a.unproved, 0u);
  EXPECT_NEAR(below.lower_bound, d, 1e-15);
}

IndexedMesh scaled(IndexedMesh mesh, double by) {
  for (Vec3& p : mesh.positions) p *= by;
  return mesh;
}

// The point-triangle distance multiplies up to four coordinates: without rescaling, a plane 0.5·s over another
// was "proved" within 0.01·s at s = 1e155 (overflow: NaN distances dropped, no closest face) and at s = 1e-170
// (squared distances underflowing to 0). The result must be the unit case's, scaled.
TEST(HausdorffCertificate, ExtremeCoordinateScalesGiveTheUnitScaleResult) {
  const IndexedMesh a = generate::grid(6, 5, 2.0, 1.5);
  const IndexedMesh b = translated(generate::grid(4, 3, 2.0, 1.5), Vec3(0, 0, 0.5));
  for (const double s : {1.0, 1e155, 1e300, 1e-170, 1e-300}) {
    const IndexedMesh as = scaled(a, s), bs = scaled(b, s);
    const HausdorffCertificate near = certify_hausdorff_within(as, bs, 0.01 * s);
    EXPECT_FALSE(near.is_within) << s;
    EXPECT_NEAR(near.lower_bound / s, 0.5, 1e-9) << s;
    const HausdorffCertificate far = certify_hausdorff_within(as, bs, 0.51 * s);
    EXPECT_TRUE(far.is_within) << s;
    EXPECT_GE(far.upper_bound / s, 0.5) << s;
    EXPECT_LE(far.upper_bound / s, 0.51) << s;
  }
}

// A regular icosahedron P and the concentric copy scaled by s: every point of P lies (s - 1)·h from sP (h the
// inradius: P's faces are parallel to sP's), and sP's vertices, at (s - 1)·R from P, are the farthest of sP.
TEST(HausdorffCertificate, ScaledIcosahedronHasTheAnalyticDistancesBothWays) {
  const double s = 1.1;
  const IndexedMesh p = generate::icosphere(0, 1.0);
  const IndexedMesh q = generate::icosphere(0, s);
  const auto [i, j, k] = p.triangle(0);
  const Vec3 normal = (p.positions[j] - p.positions[i]).cross(p.positions[k] - p.positions[i]).normalized();
  const double inradius = std::abs(normal.dot(p.positions[i]));
  const double hausdorff = s - 1;
  const HausdorffCertificate c = certify_hausdorff_within(p, q, hausdorff * (1 + 1e-6));
  EXPECT_TRUE(c.is_within);
  EXPECT_GE(c.a_to_b.upper_bound, (s - 1) * inradius * (1 - 1e-12));
  EXPECT_NEAR(c.a_to_b.lower_bound, (s - 1) * inradius, 1e-12);
  EXPECT_NEAR(c.b_to_a.lower_bound, hausdorff, 1e-12);
  // One-sided P -> sP is proved at its own value too (the parallel face covers each face of P).
  const HausdorffCertificate inner = certify_hausdorff_within(p, q, (s - 1) * inradius * (1 + 1e-9));
  EXPECT_EQ(inner.a_to_b.unproved, 0u);
  EXPECT_LE(inner.a_to_b.upper_bound, (s - 1) * inradius * (1 + 1e-9));
  EXPECT_FALSE(inner.is_within);  // sP's vertices are farther
  EXPECT_FALSE(certify_hausdorff_within(p, q, hausdorff * (1 - 1e-6)).is_within);
}

// Two roofs d apart: A's crease is d from B's (the nearest point of B to it is B's crease line, not a face
// interior), B's boundary is d from A's. Proving needs pieces of A near the crease split fine enough that one face
// of B covers each.
TEST(HausdorffCertificate, CreaseIsProvedWithAMarginAndNeverBelowItsDistance) {
  const double d = 0.05;
  const IndexedMesh a = roof(16, 6, 0.0);
  const IndexedMesh b = roof(6, 4, d);
  const HausdorffCertificate above = certify_hausdorff_within(a, b, 1.01 * d);
  EXPECT_TRUE(above.is_within);
  EXPECT_GE(above.a_to_b.upper_bound, d);
  EXPECT_NEAR(above.a_to_b.lower_bound, d, 1e-15);
  EXPECT_GT(above.a_to_b.evaluations, a.vertex_count() + a.face_count());  // the crease needed splits
  EXPECT_FALSE(certify_hausdorff_within(a, b, 0.999 * d).is_within);
}

// Different tessellations of the same surfaces: the certified bound is never below compare()'s dense sampled
// maximum, is proved 2 % above it, and is never proved below it.
TEST(HausdorffCertificate, BoundsTheSampledMaximumOfCompareOnCurvedSurfaces) {
  MESHLOD_SKIP_UNDER_SANITIZERS();
  const std::pair<IndexedMesh, IndexedMesh> cases[] = {
      {generate::icosphere(4), generate::icosphere(2)},
      {generate::torus(64, 32, 1.0, 0.35), generate::torus(24, 10, 1.0, 0.35)},
      {generate::trefoil(200, 24), generate::trefoil(90, 10)},
  };
  for (const auto& [fine, coarse] : cases) {
    SCOPED_TRACE(fine.face_count());
    const CompareResult sampled = compare(fine, coarse, {.samples = 400000, .threads = 0});
    const HausdorffCertificate proved = certify_hausdorff_within(fine, coarse, 1.02 * sampled.hausdorff);
    EXPECT_TRUE(proved.is_within);
    EXPECT_GE(proved.upper_bound, sampled.hausdorff);
    EXPECT_GE(proved.a_to_b.upper_bound, sampled.a_to_b.max);
    EXPECT_GE(proved.b_to_a.upper_bound, sampled.b_to_a.max);
    EXPECT_LE(proved.lower_bound, sampled.hausdorff * (1 + 1e-9));
    const HausdorffCertificate below = certify_hausdorff_within(fine, coarse, 0.999 * sampled.hausdorff);
    EXPECT_FALSE(below.is_within);
    EXPECT_GE(below.upper_bound, sampled.hausdorff);
  }
}

// Real meshes against their simplifications (MESHLOD_DATA_CACHE/cgal): a CAD part with feature edges and a sliver
// CAD part. compare() (400,000 samples per side, peaks climbed) gives h; the proof holds 0.5 % above h,
// with each one-sided bound at least compare()'s, and never 0.1 % below it.
TEST(HausdorffCertificate, BoundsCompareOnRealMeshesAgainstTheirSimplifications) {
  MESHLOD_SKIP_UNDER_SANITIZERS();
  const char* cache = std::getenv("MESHLOD_DATA_CACHE");
  if (cache == nullptr) GTEST_SKIP() << "MESHLOD_DATA_CACHE not set";
  for (const char* name : {"fandisk.off", "anchor.off"}) {
    SCOPED_TRACE(name);
    const std::filesystem::path file = std::filesystem::path(cache) / "cgal" / name;
    if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " missing";
    const IndexedMesh original = read_mesh(file);
    IndexedMesh simplified = original;
    (void)simplify(simplified, {.target_ratio = 0.2});
    const CompareResult sampled = compare(original, simplified, {.samples = 400000, .threads = 0});
    const HausdorffCertificate proved =
        certify_hausdorff_within(original, simplified, 1.005 * sampled.hausdorff, {.max_depth = 10, .threads = 0});
    EXPECT_TRUE(proved.is_within);
    EXPECT_GE(proved.a_to_b.upper_bound, sampled.a_to_b.max);
    EXPECT_GE(proved.b_to_a.upper_bound, sampled.b_to_a.max);
    EXPECT_LE(proved.lower_bound, sampled.hausdorff * (1 + 1e-9));
    EXPECT_FALSE(
        certify_hausdorff_within(original, simplified, 0.999 * sampled.hausdorff, {.max_depth = 10, .threads = 0})
            .is_within);
  }
}

TEST(HausdorffCertificate, ResultDoesNotDependOnTheThreadCount) {
  // More vertices than one hint block (1024) on both sides, so blocks and threads interleave.
  const IndexedMesh a = generate::torus(96, 24, 1.0, 0.35);
  const IndexedMesh b = generate::torus(64, 20, 1.0, 0.35);
  const HausdorffCertificate one = certify_hausdorff_within(a, b, 0.01, {.max_depth = 10, .threads = 1});
  for (int threads : {2, 0}) {
    SCOPED_TRACE(threads);
    const HausdorffCertificate many = certify_hausdorff_within(a, b, 0.01, {.max_depth = 10, .threads = threads});
    EXPECT_EQ(one.is_within, many.is_within);
    EXPECT_EQ(one.upper_bound, many.upper_bound);
    EXPECT_EQ(one.lower_bound, many.lower_bound);
    for (const auto& [x, y] : {std::pair{one.a_to_b, many.a_to_b}, std::pair{one.b_to_a, many.b_to_a}}) {
      EXPECT_EQ(x.upper_bound, y.upper_bound);
      EXPECT_EQ(x.evaluations, y.evaluations);
      EXPECT_EQ(x.unproved, y.unproved);
    }
  }
}

TEST(HausdorffCertificate, DepthZeroStillGivesAValidBound) {
  const IndexedMesh a = generate::icosphere(3);
  const IndexedMesh b = generate::icosphere(1);
  const CompareResult sampled = compare(a, b, {.samples = 100000});
  const HausdorffCertificate c = certify_hausdorff_within(a, b, 0.0, {.max_depth = 0, .threads = 1});
  EXPECT_FALSE(c.is_within);
  EXPECT_GE(c.upper_bound, sampled.hausdorff);
  EXPECT_EQ(c.a_to_b.evaluations, a.vertex_count() + a.face_count());  // vertices and one centroid per face
}

TEST(HausdorffCertificate, RejectsBadArguments) {
  const IndexedMesh a = generate::icosphere(1);
  EXPECT_THROW((void)certify_hausdorff_within(a, IndexedMesh{}, 0.1), InvalidInput);
  EXPECT_THROW((void)certify_hausdorff_within(a, a, -1.0), InvalidInput);
  EXPECT_THROW((void)certify_hausdorff_within(a, a, std::nan("")), InvalidInput);
  EXPECT_THROW((void)certify_hausdorff_within(a, a, 0.1, {.max_depth = 17, .threads = 1}), InvalidInput);
  EXPECT_THROW((void)certify_hausdorff_within(a, a, 0.1, {.max_depth = 7, .threads = -1}), InvalidInput);
}

}  // namespace
}  // namespace meshlod
