// SimplifySettings::preserve_volume: qem's placement under Lindstrom–Turk's volume constraint.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "meshlod/core/generators.hpp"
#include "meshlod/core/mesh_measures.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "simplify/expect_valid_simplification.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

double relative_volume_change(const IndexedMesh& before, const IndexedMesh& after) {
  const double v0 = signed_volume(before);
  return std::abs(signed_volume(after) - v0) / std::abs(v0);
}

// Every collapse keeps the volume of the faces around its edge, so a closed mesh keeps its volume to round-off
// (up to the collapses whose constrained position was refused as too far from the edge). The plain quadric's
// placement, chords from its optimum near the surface to the ring, loses volume on the convex sphere and changes
// it on the torus.
TEST(SimplifyVolume, PreserveVolumeKeepsTheEnclosedVolumeOfClosedMeshes) {
  for (const auto& [name, input] : {std::pair{"icosphere", generate::icosphere(4)},
                                    std::pair{"torus", generate::torus(64, 32)}}) {
    for (const double ratio : {0.1, 0.02}) {
      SCOPED_TRACE(std::string(name) + " at " + std::to_string(ratio));
      IndexedMesh plain = input, kept = input;
      simplify(plain, {.target_ratio = ratio});
      simplify(kept, {.target_ratio = ratio, .preserve_volume = true});
      ASSERT_EQ(kept.face_count(), plain.face_count());
      const double plain_change = relative_volume_change(input, plain);
      const double kept_change = relative_volume_change(input, kept);
      EXPECT_LT(kept_change, 1e-6);
      // The bound above is one the plain placement misses by far (the setting is what keeps the volume).
      EXPECT_GT(plain_change, 1e-3);
    }
  }
}

TEST(SimplifyVolume, PreserveVolumeKeepsTopologyValidityAndOrientation) {
  for (const test::KnownMesh& known : test::manifold_suite()) {
    for (const double ratio : {0.1, 0.02}) {
      SCOPED_TRACE(known.name + " at " + std::to_string(ratio));
      IndexedMesh mesh = known.mesh;
      const SimplifyResult r = simplify(mesh, {.target_ratio = ratio, .preserve_volume = true});
      test::expect_valid_simplification(known, mesh, r.vertex_origin);
      EXPECT_GT(r.collapses, 0u);
    }
  }
}

TEST(SimplifyVolume, PreserveVolumeIsDeterministicAcrossThreadCounts) {
  const IndexedMesh input = generate::torus(200, 100);  // 40 000 faces: above the parallel sweep's threshold
  IndexedMesh one = input, two = input;
  simplify(one, {.target_ratio = 0.05, .preserve_volume = true, .threads = 1});
  simplify(two, {.target_ratio = 0.05, .preserve_volume = true, .threads = 2});
  EXPECT_EQ(one.indices, two.indices);
  EXPECT_EQ(one.positions, two.positions);
}

}  // namespace
}  // namespace meshlod
