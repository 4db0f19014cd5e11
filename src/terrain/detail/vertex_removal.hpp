#pragma once

// Post-pass of greedy insertion: remove vertices whose removal keeps every re-triangulated sample within the
// tolerance (greedy insertion never takes a vertex back, though later insertions often make earlier ones
// redundant). Works in grid coordinates on a plain triangle list.
#include <array>
#include <cstdint>
#include <vector>

#include "meshlod/core/types.hpp"
#include "meshlod/terrain/height_field.hpp"

namespace meshlod::terrain_detail {

struct GridVertex {
  std::int64_t x = 0, y = 0;
  double z = 0.0;
};

/// Tries to remove each interior vertex (in `order`) and re-triangulate its star by Delaunay-preferring ear
/// clipping; keeps the removal only if every new triangle's exact max error is <= tolerance. Triangles are
/// counter-clockwise in grid coordinates, `errors` holds each one's exact max error; dead ones are erased from
/// both on return. Returns the number of vertices removed.
std::size_t remove_redundant_vertices(const HeightField& field, const std::vector<GridVertex>& vertices,
                                      std::vector<std::array<Index, 3>>& triangles, std::vector<double>& errors,
                                      double tolerance, const std::vector<Index>& order);

}  // namespace meshlod::terrain_detail
