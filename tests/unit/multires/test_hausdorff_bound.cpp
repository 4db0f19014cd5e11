#include "multires/detail/hausdorff_bound.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "meshlod/core/generators.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/simplify/simplify.hpp"

namespace meshlod {
namespace {

// A grid bent into bumps of amplitude `height`, so that simplifying it moves the surface.
IndexedMesh bumpy_grid(int n, double height) {
  IndexedMesh grid = generate::grid(n, n);
  for (Vec3& p : grid.positions) p.z() = height * std::sin(7.0 * p.x()) * std::cos(5.0 * p.y());
  return grid;
}

TEST(HausdorffBound, ParallelSheetsGiveTheirOffset) {
  const IndexedMesh a = generate::grid(16, 16);
  IndexedMesh b = generate::grid(11, 13);  // other triangles: no vertex of one lies on a vertex of the other
  for (Vec3& p : b.positions) p.z() = 0.05;
  const double bound = detail::hausdorff_bound(a, b);
  EXPECT_GE(bound, 0.05);
  EXPECT_LE(bound, 0.05 * 1.05 + 1e-12);
}

TEST(HausdorffBound, IdenticalSurfacesGiveAboutZero) {
  const IndexedMesh a = bumpy_grid(20, 0.1);
  const double diagonal = a.bounding_box().diagonal();
  EXPECT_LE(detail::hausdorff_bound(a, a), 1e-3 * diagonal);
}

TEST(HausdorffBound, BoundsTheMeasuredDistanceTightly) {
  for (const int faces : {400, 150, 40}) {
    const IndexedMesh fine = bumpy_grid(24, 0.08);
    IndexedMesh coarse = fine;
    (void)simplify(coarse, {.method = SimplifyMethod::halfedge, .target_faces = static_cast<std::size_t>(faces)});
    detail::HausdorffBoundStats stats;
    const double bound = detail::hausdorff_bound(fine, coarse, &stats);
    const CompareResult measured = compare(fine, coarse, {.samples = 200000});
    // compare() climbs to the local peaks from its samples: it can only fall short of the true distance.
    EXPECT_GE(bound, measured.hausdorff * (1.0 - 1e-9)) << faces;
    EXPECT_LE(bound, 1.1 * measured.hausdorff) << faces;
    EXPECT_GT(stats.queries, fine.vertex_count()) << faces;
  }
}

}  // namespace
}  // namespace meshlod
