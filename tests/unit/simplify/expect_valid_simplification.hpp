#pragma once

// The validity every topology-keeping simplification method promises, checked with the independent counts of
// simplify_checks.hpp: the known input's Euler characteristic, boundary loops and components, and no non-manifold,
// inconsistent, degenerate, duplicate or flipped face.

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

}  // namespace meshlod::test
