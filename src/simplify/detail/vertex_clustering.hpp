#pragma once

/// Vertex clustering on a uniform grid (method cluster).
///
///     box  <- bounding box of the input positions;  cells are [box.min - s·h + i·h, box.min - s·h + (i+1)·h)
///     h    <- max_error:     h = E / √3 (the cell diagonal is the error bound)
///             target faces:  search h (power-law step, log-secant and bisection, then grid shifts s) with an
///                            exact count of the triangles that survive, until within 1 % of the target; a
///                            bracket narrower than 0.1 % holds a jump of the count and moves on to the next shift
///     key[v] <- cell of v (a locked vertex is a cell of its own)
///     cluster[v] <- dense id of key[v], numbered by first appearance in vertex order
///     for each face: Q[cluster of each corner] += area-weighted plane quadric   (quadric representative)
///     rep[c] <- argmin Q_c (eigen-truncated pseudo-inverse around the cell mean, Lindstrom 2000), clamped to the
///               cell;  or the vertex of highest grade in the cell (Rossignac–Borrel), grade = area × curvature
///     faces  <- input faces whose corners lie in three distinct clusters, minus duplicates (either orientation;
///               the first in input order is kept), in input order: the list the last count made
///     vertices <- the clusters such faces use; attributes averaged over the cell's vertices
///
/// The output face count is exactly the count the search measures, so the result is within 1 % of the target
/// whenever the search found such a grid.
///
/// References: J. Rossignac, P. Borrel, "Multi-resolution 3D approximations for rendering complex scenes", 1993;
/// P. Lindstrom, "Out-of-core simplification of large polygonal models", SIGGRAPH 2000.

#include "simplify/detail/edge_collapse.hpp"

namespace meshlod::detail {

/// Runs vertex clustering on a consistent triangle mesh and replaces `mesh` with the clustered, compacted result.
/// Fills every field of `result` except input_*, time_ms (the caller's). `collapses` counts the input vertices
/// merged into another one (input_vertices − output_vertices). The observer's per-collapse callbacks are not
/// called (clustering merges whole cells at once); locked vertices stay, each as a cell of its own;
/// preserve_boundary and threads are ignored. Deterministic. O(V + F) per search pass, at most 32 + 14·4 passes.
void cluster_vertices(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                      SimplifyResult& result);

}  // namespace meshlod::detail
