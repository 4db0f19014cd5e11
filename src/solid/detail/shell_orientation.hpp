#pragma once

#include <cstddef>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod::solid::detail {

/// Orients a closed solid whose faces were listed with random windings (libcgal-demo's *-shuffled.off): every
/// component is made consistent and outward (core's orient_consistently), then every closed shell lying inside an
/// odd number of the others is turned inward, since it bounds a cavity. Returns the number of faces whose winding
/// differs from the input's. A component that no orientation makes consistent is left for the caller's closedness
/// check to name. Precondition: a triangle mesh. O(F) plus, per shell inside another's box, one winding number
/// over that other shell's faces.
std::size_t orient_shells(IndexedMesh& mesh);

}  // namespace meshlod::solid::detail
