#pragma once

#include <cstddef>
#include <functional>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/terrain/height_field.hpp"
#include "meshlod/terrain/terrain_sequence.hpp"

/// Greedy Delaunay insertion for height fields (Garland & Heckbert 1995, "Fast polygonal approximation of
/// terrains and height fields", algorithm III; the method of delatin and hmm).
///
///   triangulate the four grid corners
///   for every triangle: rasterise it, keep its worst sample (largest |height - plane|) -> max-heap
///   while heap top error > max_error and faces < max_faces:
///     insert the top triangle's worst sample into the Delaunay triangulation (exact predicates)
///     rescan exactly the triangles the insertion created or flipped; update their heap entries
///
/// The error of a triangle is exact: the maximum over every grid sample inside or on it (not a sampled
/// estimate), so the returned mesh's max vertical error, as a verifier rasterising it back would measure it,
/// is the heap top when the loop stops.
namespace meshlod {

/// Why a terrain builder stopped.
enum class TerrainStopReason {
  max_error,     ///< every triangle is within the tolerance
  max_faces,     ///< the face budget was reached
  exact,         ///< the mesh reproduces every sample (error 0)
};

[[nodiscard]] const char* stop_reason_name(TerrainStopReason reason);

/// Settings of greedy_insertion().
struct GreedySettings {
  /// Stop once the max vertical error is <= this, in height units (metres for a DEM). >= 0.
  double max_error = 0.0;
  /// Stop before the triangle count would exceed this (0: no limit). The result has at most this many faces.
  std::size_t max_faces = 0;
  /// Keep the insertion sequence (the multiresolution model) in the result.
  bool keep_sequence = true;
  /// After the insertion stops at max_error: remove every interior vertex whose star, re-triangulated, stays
  /// within max_error (greedy insertion never takes a vertex back; later insertions make some redundant).
  /// The sequence is not affected: its finest level is the mesh before this pass. Ignored with max_faces.
  bool remove_redundant_vertices = true;
};

/// What greedy_insertion() returns.
struct GreedyResult {
  IndexedMesh mesh;          ///< x, y in world units (the field's GeoReference), z = height; CCW seen from +z
  TerrainSequence sequence;  ///< empty unless keep_sequence
  double max_error = 0.0;    ///< max vertical error of `mesh` over all valid samples, height units (exact)
  std::size_t level = 0;     ///< vertices of the result = level of the sequence
  TerrainStopReason stop_reason = TerrainStopReason::max_error;
  std::size_t insertions = 0;
  std::size_t removed_vertices = 0;  ///< by remove_redundant_vertices
  double time_ms = 0.0;
};

/// Builds a terrain mesh by greedy insertion (then, by default, removes redundant vertices). No-data samples are
/// excluded from every error (never pulled towards 0) and the mesh has holes where they are: a triangle holding a
/// no-data sample is split first, whatever the tolerance, at a valid sample beside the no-data ones, until it holds
/// only no-data samples and its corners; such triangles are left out of the mesh. Valid samples left uncovered are
/// then only vertices on the no-data border (isolated valid samples, or corners of cells cut by the diagonal).
/// Throws InvalidInput if the field is smaller than 2 x 2 or max_error < 0.
/// Complexity: O(samples * log(vertices)) typical, O(samples) memory plus the triangulation.
[[nodiscard]] GreedyResult greedy_insertion(const HeightField& field, const GreedySettings& settings = {});

}  // namespace meshlod
