#pragma once

// Private to the geometry module: the scheme implementations behind subdivide().

#include <cstdint>
#include <vector>

#include "meshlod/geometry/subdivision.hpp"

namespace meshlod::geometry::detail {

/// Input edges marked sharp, as sorted (min, max) vertex pairs, shared by the schemes that honour creases.
struct CreaseSet {
  std::vector<std::array<Index, 2>> pairs;  ///< sorted, unique
  [[nodiscard]] bool contains(Index a, Index b) const;
};

/// Sorts and deduplicates settings.crease_edges. Throws InvalidInput for a vertex out of range.
[[nodiscard]] CreaseSet make_crease_set(const IndexedMesh& mesh, const SubdivisionSettings& settings);

/// The schemes. Each runs settings.iterations steps on `mesh` and fills the counters of `result` it knows.
/// Loop writes its output positions and triangles into `positions` and `tris`, reusing their capacity.
void loop_subdivide(IndexedMesh& mesh, const SubdivisionSettings& settings, SubdivisionResult& result,
                    std::vector<Vec3> positions, std::vector<Index> tris);
void butterfly_subdivide(IndexedMesh& mesh, int iterations);
void sqrt3_subdivide(IndexedMesh& mesh, int iterations);
void catmull_clark_subdivide(IndexedMesh& mesh, const SubdivisionSettings& settings, SubdivisionResult& result);
void doo_sabin_subdivide(IndexedMesh& mesh, int iterations);

}  // namespace meshlod::geometry::detail
