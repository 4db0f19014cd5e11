#pragma once

// Surface-to-surface distance between two meshes: meshlod's Metro (Cignoni, Rocchini, Scopigno, "Metro: measuring
// error on simplified surfaces", 1998).
//
//   for (X, Y) in ((A, B), (B, A)):
//     samples <- n area-uniform stratified samples of X (surface_sampling.hpp) + X's vertices
//     for each sample s, in chunks of 4096 samples, in parallel:
//       d(s) <- distance from s to Y through a BVH over Y (triangle_bvh.hpp), hinted with the previous sample's face
//     one-sided distance X->Y: max, mean and RMS of d over the samples
//     if refine_max: climb from the 64 largest chunk maxima to the local peak of d on their face
//   hausdorff <- max(max A->B, max B->A)
//
// Units: every distance in CompareResult is absolute, in the meshes' coordinate units. For figures relative to the
// size of the model divide by `diagonal` (A's bounding-box diagonal), as MeshLab's "w.r.t. BBox Diag" figures do.
//
// Determinism: sample i depends only on (seed, i); each chunk restarts its hint, and the chunk sums are reduced in
// chunk order, so the result is bit-identical for every thread count.

#include <cstdint>
#include <functional>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Options of compare().
struct CompareSettings {
  /// Area samples drawn on each mesh (vertices come on top, see include_vertices). 0: automatic,
  /// max(1,000,000, 2 × the larger triangle count of A and B), which keeps max, mean and RMS within 1% between seeds on the
  /// test suite and on real scans against their simplifications (docs/METRO.md).
  std::size_t samples = 0;
  std::uint64_t seed = 1;  ///< seed of the sample positions; the same seed gives the same result
  int threads = 1;         ///< worker threads, >= 0; 0 = all cores. The result does not depend on it.
  bool include_vertices = true;   ///< also sample every vertex used by a face (as Metro and MeshLab do)
  bool per_vertex_error = false;  ///< fill CompareResult::a_vertex_distance and b_vertex_distance
  /// Called with the fraction done in [0, 1] (non-decreasing, never concurrently, possibly from a worker thread);
  /// return false to cancel, and compare() throws Cancelled. May be empty.
  std::function<bool(double)> progress = {};
  /// Climb from the largest samples to the local peak of the distance on their face (a compass search over the
  /// face's barycentric coordinates, from the 64 best sample chunks): max then converges to the true peak instead
  /// of depending on the luckiest sample. false: the plain sampled max, as Metro and MeshLab report it.
  /// Affects only max and hausdorff, never mean or rms.
  bool refine_max = true;
};

/// Distance from the samples of one surface to the other surface, absolute (mesh units).
struct OneSidedDistance {
  double max = 0;   ///< largest sample distance
  double mean = 0;  ///< average sample distance
  double rms = 0;   ///< root mean square of the sample distances
  std::size_t samples = 0;  ///< samples taken: area samples plus vertices when included
};

/// Outcome of compare(). All distances absolute, in mesh units; divide by `diagonal` for relative figures.
struct CompareResult {
  OneSidedDistance a_to_b;  ///< samples of A, distances to B
  OneSidedDistance b_to_a;  ///< samples of B, distances to A
  double hausdorff = 0;     ///< max(a_to_b.max, b_to_a.max): the symmetric Hausdorff distance (sampled)
  double diagonal = 0;      ///< A's bounding-box diagonal, the unit of relative errors
  std::size_t samples = 0;  ///< area samples per mesh actually used (settings.samples resolved)
  /// When per_vertex_error: distance from each vertex of A to B (also unreferenced vertices), else empty.
  std::vector<float> a_vertex_distance;
  std::vector<float> b_vertex_distance;  ///< the same for B's vertices against A
};

/// Measures the distance between surfaces A and B both ways (see the pseudocode above).
/// Polygon faces are triangulated in a copy. Degenerate (zero-area) triangles are kept as targets and receive no
/// area sample; a mesh of zero area is sampled at its vertices only.
/// Throws InvalidInput when a mesh has no face or fails check_consistent(), when threads < 0, or when a mesh has
/// zero area and include_vertices is false; Cancelled when the progress callback returns false.
/// O((n + V) log T) time for n samples, O(V + T) memory.
[[nodiscard]] CompareResult compare(const IndexedMesh& a, const IndexedMesh& b, const CompareSettings& settings = {});

}  // namespace meshlod
