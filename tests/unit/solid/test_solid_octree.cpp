#include "meshlod/solid/solid_octree.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"
#include "solid_test_meshes.hpp"

namespace meshlod::solid::test {
namespace {

Vec3 cell_centre(const SolidOctree& octree, int d, std::int64_t i, std::int64_t j, std::int64_t l) {
  const double side = std::ldexp(1.0, octree.depth() - d);
  return octree.to_mesh_units((Vec3(static_cast<double>(i), static_cast<double>(j), static_cast<double>(l)) +
                               Vec3::Constant(0.5)) * side);
}

/// Every cell of every depth: grey exactly when its closed box touches the surface (checked through the distance
/// from its centre, away from the rounding margin), otherwise black exactly when its centre is inside.
void expect_exact_colors(const IndexedMesh& convex_mesh, int depth) {
  const SolidOctree octree(convex_mesh, {.depth = depth});
  const TriangleBvh bvh(convex_mesh);
  for (int d = 1; d <= depth; ++d) {
    const std::int64_t across = std::int64_t{1} << d;
    const double half = 0.5 * std::ldexp(octree.cell_size(), depth - d);
    for (std::int64_t l = 0; l < across; ++l) {
      for (std::int64_t j = 0; j < across; ++j) {
        for (std::int64_t i = 0; i < across; ++i) {
          const Vec3 centre = cell_centre(octree, d, i, j, l);
          const NodeColor color = octree.color(d, i, j, l);
          const double distance = bvh.closest_point(centre).distance;
          if (distance <= half * (1 - 1e-6)) {
            ASSERT_EQ(color, NodeColor::grey) << d << " " << i << " " << j << " " << l;
          }
          if (distance > half * std::sqrt(3.0) * (1 + 1e-6)) {
            ASSERT_EQ(color, inside_convex(convex_mesh, centre) ? NodeColor::black : NodeColor::white);
          }
          ASSERT_EQ(octree.is_grey(d, i, j, l), color == NodeColor::grey);
        }
      }
    }
  }
}

TEST(SolidOctree, ColorsOfASphereAreExact) { expect_exact_colors(generate::icosphere(2), 5); }

TEST(SolidOctree, ColorsOfARotatedBoxAreExact) { expect_exact_colors(rotated(generate::cube(2), 0.7), 5); }

TEST(SolidOctree, PruningKeepsTheParentsOfTheGreyCells) {
  const SolidOctree octree(generate::torus(32, 16, 1.0, 0.35), {.depth = 6});
  for (int k = 0; k < octree.depth(); ++k) {
    std::vector<std::uint64_t> parents;
    for (std::uint64_t key : octree.grey_cells(k + 1)) {
      const auto c = SolidOctree::coords(key);
      parents.push_back(SolidOctree::key(static_cast<std::uint64_t>(c[0] / 2), static_cast<std::uint64_t>(c[1] / 2),
                                         static_cast<std::uint64_t>(c[2] / 2)));
    }
    std::sort(parents.begin(), parents.end());
    parents.erase(std::unique(parents.begin(), parents.end()), parents.end());
    EXPECT_EQ(parents, octree.grey_cells(k)) << k;
  }
  for (int k = 1; k <= octree.depth(); ++k) {
    const OctreeLevelCounts counts = octree.counts(k);
    std::size_t inner = 0;
    for (int d = 0; d < k; ++d) inner += octree.grey_cells(d).size();
    EXPECT_EQ(counts.nodes, inner + counts.grey_leaves + counts.black_leaves + counts.white_leaves);
    EXPECT_EQ(counts.nodes, 1 + 8 * inner);
    EXPECT_DOUBLE_EQ(octree.error_bound(k), octree.finest_diagonal() * std::ldexp(1.0, octree.depth() - k));
  }
  EXPECT_GT(octree.counts(6).black_leaves, 0u);
}

TEST(SolidOctree, TorusHoleIsWhiteAndTubeBlack) {
  const SolidOctree octree(generate::torus(48, 24, 1.0, 0.4), {.depth = 5});
  const Vec3 hole = octree.to_grid_units(Vec3(0, 0, 0)) / 4;  // in cells of depth 3
  const auto at = [&](const Vec3& p) {
    return octree.color(3, static_cast<std::int64_t>(p[0]), static_cast<std::int64_t>(p[1]),
                        static_cast<std::int64_t>(p[2]));
  };
  EXPECT_EQ(at(hole), NodeColor::white);
  const Vec3 fine_tube = octree.to_grid_units(Vec3(1, 0, 0));
  EXPECT_EQ(octree.color(5, static_cast<std::int64_t>(fine_tube[0]), static_cast<std::int64_t>(fine_tube[1]),
                         static_cast<std::int64_t>(fine_tube[2])),
            NodeColor::black);
  EXPECT_EQ(octree.color(5, -1, 0, 0), NodeColor::white);  // beyond the root
}

TEST(SolidOctree, InsideOutInputGivesTheSameColors) {
  const IndexedMesh sphere = generate::icosphere(2);
  IndexedMesh flipped = sphere;
  for (std::size_t t = 0; t < flipped.face_count(); ++t) std::swap(flipped.indices[3 * t + 1], flipped.indices[3 * t + 2]);
  const SolidOctree a(sphere, {.depth = 4}), b(flipped, {.depth = 4});
  for (int k = 1; k <= 4; ++k) {
    EXPECT_EQ(a.grey_cells(k), b.grey_cells(k));
    EXPECT_EQ(a.counts(k).black_leaves, b.counts(k).black_leaves);
    EXPECT_EQ(a.counts(k).white_leaves, b.counts(k).white_leaves);
  }
}

TEST(SolidOctree, FacesOnCellFacesMakeBothSidesGrey) {
  // The second box's face x = plane lies exactly on a cell face of depth 4 (and deeper).
  const IndexedMesh outer = box(Vec3(0, 0, 0), Vec3(66, 66, 30));
  const SolidOctree reference(outer, {.depth = 4});
  const double plane = reference.root_box().min.x() + 4 * reference.cell_size();
  const IndexedMesh mesh = combined(outer, box(Vec3(2, 2, 40), Vec3(plane, 64, 66)));
  const SolidOctree octree(mesh, {.depth = 6});
  ASSERT_DOUBLE_EQ(octree.to_grid_units(Vec3(plane, 0, 0)).x(), 16.0);
  const Vec3 face_point = octree.to_grid_units(Vec3(plane, 30, 55));
  const auto j = static_cast<std::int64_t>(face_point.y()), l = static_cast<std::int64_t>(face_point.z());
  EXPECT_TRUE(octree.is_grey(6, 15, j, l));
  EXPECT_TRUE(octree.is_grey(6, 16, j, l));
  EXPECT_EQ(octree.color(6, 14, j, l), NodeColor::black);
  EXPECT_EQ(octree.color(6, 17, j, l), NodeColor::white);
}

TEST(SolidOctree, PolygonFacesAreTriangulated) {
  IndexedMesh quads;
  quads.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  quads.indices = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7};
  quads.face_offsets = {0, 4, 8, 12, 16, 20, 24};
  const SolidOctree a(quads, {.depth = 4}), b(generate::cube(1), {.depth = 4});
  for (int k = 1; k <= 4; ++k) EXPECT_EQ(a.grey_cells(k), b.grey_cells(k));
  EXPECT_EQ(a.counts(4).black_leaves, b.counts(4).black_leaves);
}

TEST(SolidOctree, RejectsAnOpenMesh) {
  try {
    const SolidOctree octree(generate::grid(4, 4), {.depth = 3});
    FAIL() << "an open grid was accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("not a closed solid"), std::string::npos) << e.what();
  }
}

// A sphere of radius 1 holding a cavity of radius 0.5 (its shell facing inward), both centred at the origin.
IndexedMesh hollow_sphere() {
  IndexedMesh mesh = generate::icosphere(3, 1.0);
  const IndexedMesh inner = generate::icosphere(3, 0.5);
  const auto offset = static_cast<Index>(mesh.positions.size());
  mesh.positions.insert(mesh.positions.end(), inner.positions.begin(), inner.positions.end());
  for (std::size_t f = 0; f < inner.face_count(); ++f) {
    const auto [a, b, c] = inner.triangle(f);
    mesh.indices.insert(mesh.indices.end(), {a + offset, c + offset, b + offset});
  }
  return mesh;
}

void expect_same_octree(const SolidOctree& a, const SolidOctree& b, int depth) {
  for (int k = 1; k <= depth; ++k) {
    EXPECT_EQ(a.grey_cells(k), b.grey_cells(k)) << "depth " << k;
    EXPECT_EQ(a.counts(k).black_leaves, b.counts(k).black_leaves) << "depth " << k;
    EXPECT_EQ(a.counts(k).white_leaves, b.counts(k).white_leaves) << "depth " << k;
  }
}

// Faces listed with random windings (as libcgal-demo's *-shuffled.off): the shells are oriented again, outward and
// the cavity inward, so the octree is the consistent input's; turning every shell outward would fill the cavity.
TEST(SolidOctree, ShuffledWindingsGiveTheConsistentSolidsOctree) {
  for (const IndexedMesh& consistent : {generate::cube(2), hollow_sphere()}) {
    IndexedMesh shuffled = consistent;
    std::size_t flipped = 0;
    for (std::size_t f = 0; f < shuffled.face_count(); ++f) {
      if ((f * 2654435761u) % 7 < 3) std::swap(shuffled.indices[3 * f + 1], shuffled.indices[3 * f + 2]), ++flipped;
    }
    const SolidOctree reference(consistent, {.depth = 5}), repaired(shuffled, {.depth = 5});
    EXPECT_EQ(reference.reoriented_faces(), 0u);
    EXPECT_EQ(repaired.reoriented_faces(), flipped);
    expect_same_octree(reference, repaired, 5);
  }
  // The cavity is really there: a cell at the centre is outside the hollow sphere, inside the solid one.
  EXPECT_EQ(SolidOctree(hollow_sphere(), {.depth = 5}).color(5, 16, 16, 16), NodeColor::white);
  EXPECT_EQ(SolidOctree(generate::icosphere(3, 1.0), {.depth = 5}).color(5, 16, 16, 16), NodeColor::black);
}

TEST(SolidOctree, RejectsBadSettingsAndEmptyInput) {
  const IndexedMesh cube = generate::cube(1);
  EXPECT_THROW(SolidOctree(cube, {.depth = 0}), InvalidInput);
  EXPECT_THROW(SolidOctree(cube, {.depth = 17}), InvalidInput);
  EXPECT_THROW(SolidOctree(cube, {.depth = 8, .max_cells = 1000}), InvalidInput);
  EXPECT_THROW(SolidOctree(IndexedMesh{}, {.depth = 3}), InvalidInput);
}

}  // namespace
}  // namespace meshlod::solid::test
