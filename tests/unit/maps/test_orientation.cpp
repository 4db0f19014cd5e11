#include "meshlod/maps/orientation.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/maps/dk_hierarchy.hpp"
#include "meshlod/maps/remesh.hpp"

namespace meshlod::maps {
namespace {

// Whether face g lists the corners of face f in the same cyclic order (same face, same orientation).
bool is_same_winding(const std::array<Index, 3>& f, const std::array<Index, 3>& g) {
  for (int r = 0; r < 3; ++r) {
    if (g[0] == f[r] && g[1] == f[(r + 1) % 3] && g[2] == f[(r + 2) % 3]) return true;
  }
  return false;
}

TEST(Orientation, RandomlyFlippedFacesAreReorientedBeforeTheHierarchy) {
  const IndexedMesh torus = generate::torus(32, 12);
  IndexedMesh shuffled = torus;
  std::mt19937 random(6);
  std::size_t flips = 0;
  for (std::size_t f = 0; f < shuffled.face_count(); ++f) {
    if (random() % 2 == 0) continue;
    std::swap(shuffled.indices[3 * f + 1], shuffled.indices[3 * f + 2]);
    ++flips;
  }
  ASSERT_GT(flips, 0u);
  EXPECT_THROW((void)build_hierarchy(shuffled), TopologyError);

  EXPECT_GT(orient_for_hierarchy(shuffled), 0u);
  // The closed torus faces outward again, as generated: every face has its original winding.
  for (std::size_t f = 0; f < torus.face_count(); ++f) {
    EXPECT_TRUE(is_same_winding(torus.triangle(f), shuffled.triangle(f))) << f;
  }
  const Hierarchy h = build_hierarchy(shuffled);
  EXPECT_EQ(h.folded_triangles, 0u);
  const RemeshResult r = adaptive_remesh(shuffled, h, {.tolerance = 0.01, .max_level = 12});
  EXPECT_TRUE(r.is_bound_met);
  EXPECT_EQ(orient_for_hierarchy(shuffled), 0u);  // already consistent: left alone
}

TEST(Orientation, ANonOrientableStripIsRefusedByName) {
  // A Möbius strip: two vertices across, n around, the last quad joined to the first one with a half twist.
  const int n = 24;
  IndexedMesh strip;
  for (int i = 0; i < n; ++i) {
    const double theta = 2 * std::numbers::pi * i / n;
    for (int j = 0; j < 2; ++j) {
      const double w = (j - 0.5) * 0.4;
      const double r = 1 + w * std::cos(theta / 2);
      strip.positions.emplace_back(r * std::cos(theta), r * std::sin(theta), w * std::sin(theta / 2));
    }
  }
  for (int i = 0; i < n; ++i) {
    const bool is_seam = i == n - 1;
    const Index a = static_cast<Index>(2 * i), d = a + 1;
    const Index b = is_seam ? 1 : a + 2, c = is_seam ? 0 : a + 3;
    strip.add_triangle(a, b, c);
    strip.add_triangle(a, c, d);
  }
  try {
    (void)orient_for_hierarchy(strip);
    ADD_FAILURE() << "a Moebius strip was oriented";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("not orientable"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace meshlod::maps
