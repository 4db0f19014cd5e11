#pragma once

#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Keeps the faces f with keep[f] true, in order, with their corner attributes and materials.
/// Vertices are untouched (see compact_vertices). Precondition: keep.size() == mesh.face_count(). O(corners).
void keep_faces(IndexedMesh& mesh, const std::vector<bool>& keep);

/// Renumbers vertices: vertex v becomes new_index[v] (kInvalidIndex drops it; several old vertices may share a new
/// index, the lowest old index wins for positions and per-vertex attributes). Corner indices are rewritten.
/// Precondition: new_index.size() == vertex_count(), every face corner maps to a valid index below new_count.
void remap_vertices(IndexedMesh& mesh, const std::vector<Index>& new_index, std::size_t new_count);

/// Drops the vertices that no face uses. Returns the old→new map (kInvalidIndex for dropped vertices). O(V + corners).
std::vector<Index> compact_vertices(IndexedMesh& mesh);

}  // namespace meshlod
