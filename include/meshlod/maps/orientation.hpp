#pragma once

#include <cstddef>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod::maps {

/// Prepares the orientation build_hierarchy() needs. A mesh in which some edge is traversed the same way by its
/// two faces (faces listed with random windings, as in libcgal-demo's *-shuffled.off) is re-oriented component by
/// component with core's orient_consistently() (closed components then face outward); a consistently oriented mesh
/// is left exactly as it is, as is a mesh with non-manifold edges (build_hierarchy() names those). Returns the
/// number of faces flipped. Throws TopologyError naming a face of a component that is not orientable (a Möbius
/// strip, a Klein bottle): no orientation makes its faces agree. Precondition: a triangle mesh.
std::size_t orient_for_hierarchy(IndexedMesh& mesh);

}  // namespace meshlod::maps
