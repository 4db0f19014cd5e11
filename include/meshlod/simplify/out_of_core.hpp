#pragma once

/// Simplification of meshes larger than memory: Lindstrom's out-of-core quadric clustering (OoCS), streamed from a
/// binary PLY file, followed by in-core quadric pair contraction (SimplifyMethod::pair) on its result.
///
///     pass 1  stream the vertex element in fixed-size chunks: positions kept as float (12 B per vertex), bounding box
///     grid    cell size h: given, or searched on the kept positions until about cluster_faces / 2 cells are occupied
///             (a closed surface clusters to about two faces per cell)
///     pass 2  stream the face element in chunks (polygons fan-triangulated); per triangle t with cells c0, c1, c2:
///                 Q[c0], Q[c1], Q[c2] += area-weighted plane quadric of t          (hash map: cell key → id)
///                 keep (c0, c1, c2) if the cells are distinct and not yet kept in either orientation
///     cells   mean of each cell's vertices (a pass over the kept positions); representative = argmin Q_c by the
///             eigen-truncated pseudo-inverse about the mean, clamped to the cell (the in-core cluster method's code)
///     in core the positions are freed; simplify() with method pair (pair distance: one cell) on the clustered mesh,
///             to the caller's target. Not qem: clustering leaves folds and non-manifold edges inside cells, whose
///             vertices qem keeps fixed (on the 200 M-triangle test torus it stalled at 4.2 M faces of a 1 M target);
///             pairs closer than a cell may fuse them and change the topology at that scale
///
/// Memory: 12 B per input vertex + about 130 B per occupied cell + 16 B per kept triangle, then the in-core stage on
/// the clustered mesh (about 270 B per face); the file is read through one chunk buffer (never mapped), so its size does not count.
///
/// For the same grid the clustered mesh equals SimplifyMethod::cluster's with quadric representatives (same cells,
/// same representatives, the same faces up to vertex order) when every vertex is used by a face and the file stores
/// float positions; the in-core method's box and means count only used vertices, this one all vertices.
///
/// Reference: P. Lindstrom, "Out-of-core simplification of large polygonal models", SIGGRAPH 2000.

#include <cstddef>
#include <filesystem>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/simplify/simplify.hpp"

namespace meshlod {

/// Options of cluster_out_of_core() and simplify_out_of_core(). Aggregate: use designated initializers.
struct OutOfCoreSettings {
  /// The in-core stage: its stop rules (target_faces, target_ratio of the input triangles, max_error), options and
  /// threads. `method` is ignored (always pair); pair_distance 0 means one cell size; locked_vertices must be empty;
  /// progress is not called.
  SimplifySettings simplify{};
  /// Faces the clustering aims for (it occupies cluster_faces / 2 cells; a closed surface clusters to 2–2.5 faces per
  /// cell). 0 = 2 × the final target, but no more than max(4 000 000, the target) (the in-core stage's memory and
  /// time grow with it).
  std::size_t cluster_faces = 0;
  /// Edge length of a grid cell, in mesh units; 0 = chosen for cluster_faces. The grid's origin is the bounding
  /// box's minimum corner, as in SimplifyMethod::cluster's error-bound grid.
  double cell_size = 0.0;
  /// Bytes read from the file at a time (the read buffer's size). At least 64.
  std::size_t chunk_bytes = std::size_t{4} << 20;
};

/// What the out-of-core path did. Times are wall milliseconds; the file reading is part of passes 1 and 2.
struct OutOfCoreResult {
  std::size_t input_vertices = 0;   ///< vertices in the file
  std::size_t input_faces = 0;      ///< triangles read (polygons counted after fan triangulation)
  std::size_t occupied_cells = 0;   ///< grid cells touched by a triangle corner
  std::size_t clustered_vertices = 0;
  std::size_t clustered_faces = 0;  ///< faces over three distinct cells, duplicates removed
  std::size_t output_vertices = 0;
  std::size_t output_faces = 0;
  double cell_size = 0.0;  ///< grid cell edge length, mesh units
  double diagonal = 0.0;   ///< the input's bounding-box diagonal (all vertices), mesh units
  /// Error bound of the clustering (the cell diagonal, relative to the input's bounding-box diagonal) plus the
  /// in-core stage's error (SimplifyResult::error); error_absolute is the same sum in mesh units.
  double error = 0.0;
  double error_absolute = 0.0;
  StopReason stop_reason = StopReason::no_legal_collapse;  ///< the in-core stage's; target_* when it had nothing to do
  SimplifyResult in_core;  ///< the in-core stage's own result (empty for cluster_out_of_core)

  double vertices_ms = 0.0;         ///< pass 1: vertex element read, bounding box
  double grid_ms = 0.0;             ///< cell-size search
  double faces_ms = 0.0;            ///< pass 2: face element read, quadrics, kept triangles
  double representatives_ms = 0.0;  ///< cell means, representatives, clustered mesh
  double in_core_ms = 0.0;          ///< the in-core pair-contraction stage
  double time_ms = 0.0;             ///< all stages, file reading included
  double triangles_per_second = 0.0;  ///< input_faces / time_ms
  /// Largest sum of the streaming stages' arrays (positions, cell table, quadrics, kept triangles, read buffer), bytes.
  std::size_t streaming_peak_bytes = 0;
  /// The process's peak resident set size when the function returned (getrusage), bytes; 0 where unavailable.
  std::size_t peak_rss_bytes = 0;
};

/// Clusters the binary PLY file `input` on a uniform grid without loading it (passes 1–2 and the representatives
/// above) and stores the clustered mesh in `output` (positions and triangles only; attributes are not read).
///
/// Throws IoError (file, byte offset, problem) for a missing or unreadable file, an ASCII PLY, a header whose counts
/// cannot fit in the file, a truncated body, a vertex index out of range or a non-finite coordinate; InvalidInput for
/// settings out of range, a vertex count beyond 32-bit indices, or a cell size giving more than 2^21 cells per axis.
OutOfCoreResult cluster_out_of_core(const std::filesystem::path& input, IndexedMesh& output,
                                    const OutOfCoreSettings& settings = {});

/// cluster_out_of_core(), then simplify() with method pair on the clustered mesh to settings.simplify's target
/// (a target_ratio counts the input's triangles; relative lengths the input's diagonal). Throws as cluster_out_of_core() and simplify().
OutOfCoreResult simplify_out_of_core(const std::filesystem::path& input, IndexedMesh& output,
                                     const OutOfCoreSettings& settings = {});

}  // namespace meshlod
