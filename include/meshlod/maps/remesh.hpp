#pragma once

#include <cstddef>

#include "meshlod/maps/dk_hierarchy.hpp"

/// Subdivision-connectivity remeshing through the MAPS parameterization (Lee et al. 1998, §4).
///
/// Uniform:  every base triangle is split m times 1:4 in the domain; each domain vertex goes to the surface
///           through Π⁻¹ (SurfaceLocator). 4^m · base faces triangles.
/// Adaptive: a domain triangle t is split 1:4 while E(t) > ε · B, where
///             E(t) = max distance to the flat triangle Π⁻¹(corners of t) of the original vertices mapped into t
///                    and of Π⁻¹ of t's centroid,   B = the largest side of the original's bounding box;
///           then made conforming by restricted red-green closure: a triangle with two or more split edges, or
///           next to a triangle two levels finer, is split 1:4 too (repeat until stable), a triangle with one
///           split edge is halved towards it (green) unless a half would exceed the bound, in which case it is
///           split 1:4 as well. No edge carries a hanging vertex, so the remesh is crack-free, and every triangle
///           (red or green) satisfies E ≤ ε·B unless max_level stopped its refinement.
///
/// Domain vertices are shared through canonical keys (base vertex, base edge and position along it, or base
/// triangle and barycentrics), so neighbouring base triangles share their edge vertices exactly.
namespace meshlod::maps {

/// Options of adaptive_remesh().
struct AdaptiveRemeshSettings {
  double tolerance = 0.01;  ///< ε: the bound relative to B, the largest side of the bounding box; > 0
  int max_level = 12;       ///< deepest 1:4 level in [0, 16]; a triangle at this level is not split further
};

/// What a remesh produced.
struct RemeshResult {
  IndexedMesh mesh;
  int max_level = 0;             ///< deepest 1:4 level used
  std::size_t approximate_points = 0;  ///< domain vertices that Π⁻¹ placed on a nearest triangle (see SurfaceLocator)
  double bound = 0;              ///< adaptive: ε · B (absolute units); uniform: 0
  /// Largest E(t) over the output triangles (absolute units): the vertex-to-remesh bound the remesh guarantees.
  double estimated_error = 0;
  bool is_bound_met = true;      ///< adaptive: every triangle has E(t) ≤ bound (false when max_level or the
                                 ///< triangle budget, max(16 × the input's faces, 2^16), stopped it)
  double seconds = 0;
};

/// m levels of uniform 1:4 subdivision of the base domain mapped back onto `original`. Precondition: `hierarchy`
/// was built from `original`. Throws InvalidInput for levels outside [0, 10]. O(4^m · base faces + original size).
[[nodiscard]] RemeshResult uniform_remesh(const IndexedMesh& original, const Hierarchy& hierarchy, int levels);

/// Adaptive, crack-free subdivision-connectivity remesh within ε·B (see above). Precondition as uniform_remesh.
/// Throws InvalidInput for a tolerance ≤ 0 or not finite, or max_level outside [0, 16].
[[nodiscard]] RemeshResult adaptive_remesh(const IndexedMesh& original, const Hierarchy& hierarchy,
                                           const AdaptiveRemeshSettings& settings = {});

/// B: the largest side of the mesh's bounding box (0 for an empty mesh), the unit of the adaptive tolerance.
[[nodiscard]] double largest_box_side(const IndexedMesh& mesh);

}  // namespace meshlod::maps
