#pragma once

#include "meshlod/simplify/simplify.hpp"
#include "simplify/detail/edge_collapse.hpp"

namespace meshlod::detail {

/// SimplifyMethod::vertex_removal (Schroeder, Zarge, Lorensen 1992) on a triangle mesh in place:
///
///     classify every vertex from its ring and the feature angle:
///         simple (closed ring, no feature edge), interior edge (closed, two feature edges), boundary (open ring,
///         no feature edge), corner (other feature counts) or complex (no single fan); corners, complex and
///         locked vertices stay
///     error(v) = distance of v to its ring's average plane (simple) or to the line of its two boundary or
///                feature neighbours (boundary, interior edge), plus the largest error already passed to v
///     queue all removable vertices by error
///     while no stop rule holds: pop the smallest; split its hole's loop (simplify/detail/loop_splitting.hpp;
///         an interior edge's loop first along the feature line); refuse it if a triangle would fold (against
///         the average plane or the input's normals), be a sliver or duplicate an edge or face; otherwise
///         replace the ring's faces, pass the error to the ring vertices and re-queue them
///
/// Dead faces get kInvalidIndex corners (compaction is the caller's job). Fills the counters, error and stop
/// reason of `result`; `error` is the largest accumulated criterion distance of an applied removal.
void remove_vertices(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                     SimplifyObserver* observer, SimplifyResult& result);

}  // namespace meshlod::detail
