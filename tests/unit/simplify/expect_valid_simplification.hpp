#pragma once

// The validity every topology-keeping simplification method promises, checked with the independent counts of
// simplify_checks.hpp: the known input's Euler characteristic, boundary loops and components, and no non-manifold,
// inconsistent, degenerate, duplicate or flipped face; and that locked vertices stay where they were.

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "simplify/simplify_checks.hpp"
#include "test_meshes.hpp"

namespace meshlod::test {

inline void expect_valid_simplification(const KnownMesh& known, const IndexedMesh& output,
                                        const std::vector<Index>& vertex_origin) {
  const Topology after = topology(output);
  EXPECT_EQ(after.euler(), known.euler_characteristic);
  EXPECT_EQ(after.boundary_loops, known.boundary_loops);
  EXPECT_EQ(after.components, known.components);
  EXPECT_EQ(after.nonmanifold_edges, 0);
  EXPECT_EQ(after.inconsistent_edges, 0);
  EXPECT_EQ(after.degenerate_faces, 0);
  EXPECT_EQ(after.duplicate_faces, 0);
  EXPECT_EQ(flipped_faces(known.mesh, output, vertex_origin), 0);
}

/// Every locked input vertex is in the output, at its input position.
inline void expect_locked_in_place(const IndexedMesh& input, const IndexedMesh& output,
                                   const std::vector<Index>& vertex_origin, const std::vector<bool>& locked) {
  std::size_t kept = 0;
  for (std::size_t v = 0; v < output.vertex_count(); ++v) {
    if (!locked[vertex_origin[v]]) continue;
    ++kept;
    EXPECT_EQ(output.positions[v], input.positions[vertex_origin[v]]);
  }
  EXPECT_EQ(kept, static_cast<std::size_t>(std::count(locked.begin(), locked.end(), true)));
}

}  // namespace meshlod::test
