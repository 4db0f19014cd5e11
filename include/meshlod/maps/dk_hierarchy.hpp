#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

/// The MAPS hierarchy (Lee, Sweldens, Schröder, Cowsar, Dobkin, "MAPS: Multiresolution Adaptive Parameterization
/// of Surfaces", SIGGRAPH 1998, §3): a Dobkin–Kirkpatrick sequence of ever coarser meshes down to a base domain,
/// and the bijection Π from the original mesh onto that base domain.
///
///   Π(v) <- v for every original vertex
///   repeat (one level) until a level removes nothing:
///     candidates <- vertices of outdegree ≤ max_outdegree that are neither corners nor darts of the features
///     priority(v) <- λ · area(1-ring) / max area + (1 − λ) · curvature(v) / max curvature   (this level's mesh)
///     for v in increasing priority, skipping vertices marked in this level:
///       flatten the 1-ring with z^a (half disk on the boundary; each side of a feature path its own half disk)
///       retriangulate the hole by constrained Delaunay triangulation in that plane
///       refuse v if this creates an edge that exists already, a folded triangle (in the plane or against the
///       ring's normal in 3D) or a duplicate face: the mesh stays a manifold of the same topology
///       re-express v and every original vertex mapped into the 1-ring in barycentric coordinates of the
///       triangle of the new triangulation that contains its flattened position
///       mark v's neighbours (the removed set is independent)
///   base domain <- the last level; Π(v) = (base triangle, barycentrics) for every original vertex
///   flip repair: while an original triangle is folded in a base-vertex chart, move its free vertices to the
///                average of their neighbours (in a chart holding the whole 1-ring), as the paper does
///
/// The base domain's vertices are original vertices with their original positions. Removing a vertex only ever
/// replaces a topological disk by a triangulation of the same disk, so the base domain has the input's genus,
/// boundary loops and components.
/// Complexity: O(N log N) for N vertices (O(log N) levels, each linear in the level's size).
namespace meshlod::maps {

/// Options of build_hierarchy().
struct HierarchySettings {
  double area_weight = 0.5;  ///< λ in [0, 1]: weight of the relative 1-ring area against the relative curvature
  int max_outdegree = 12;    ///< vertices of higher valence are not removed in a level; ≥ 3
  /// Edges whose faces' normals differ by more than this many degrees are feature edges (0: no dihedral
  /// features). Feature paths map onto base-domain edges; vertices where one or more than two feature edges
  /// meet (darts and corners) stay in the base domain.
  double feature_angle_degrees = 0;
  std::vector<std::array<Index, 2>> feature_edges = {};  ///< user-tagged feature edges (vertex pairs of mesh edges)
  std::vector<Index> feature_vertices = {};             ///< user-tagged vertices, never removed
  /// Stopping rule where the surface bends: a vertex is not removed when a face of its 1-ring (of the side being
  /// flattened, on a feature path) or a triangle that would replace them has a normal more than this many degrees
  /// from the side's area-weighted normal. This keeps the base domain larger on curved featureless surfaces, where
  /// a tiny base folds Π and misses the remesh's bound (docs/MAPS.md). In (0, 180]; 90 or more leaves only the
  /// no-fold test on the new triangles (the base of a featureless genus-0 mesh is then a tetrahedron).
  double max_normal_cone_degrees = 75;
  /// Refuse a removal after which an original triangle at a moved vertex has its three vertices in the star of no
  /// vertex of the coarser level. Such a triangle's image spans several base triangles; Π⁻¹ can only lay it out
  /// straight in a chart unfolded across them, where it covers the wrong part of the domain, and the remesh jumps
  /// there (CAD slivers, triangles along holes). Off by default: the base grows (the 3-holed torus: 110 -> 122).
  bool keep_triangles_in_stars = false;
};

/// A point of the base domain: a base triangle and barycentric coordinates of its three corners (each in [0, 1],
/// summing to 1).
struct DomainPoint {
  Index face = kInvalidIndex;
  Vec3 barycentric = Vec3::Zero();
};

/// The hierarchy's outcome.
struct Hierarchy {
  IndexedMesh base;                      ///< the base domain (positions of the surviving original vertices)
  std::vector<Index> base_to_original;   ///< base vertex -> original vertex
  std::vector<Index> original_to_base;   ///< original vertex -> base vertex, kInvalidIndex if it was removed
  std::vector<DomainPoint> parameter;    ///< Π: one per original vertex (unreferenced ones: face kInvalidIndex)
  /// Undirected base edges (vertex pairs, smaller first) that carry a feature path or lie on the boundary.
  std::vector<std::array<Index, 2>> base_feature_edges;
  std::vector<std::size_t> level_vertices;  ///< vertices of each level, finest (the input) first
  int levels = 0;                           ///< levels built: level_vertices.size()
  std::size_t feature_edges = 0;            ///< feature edges of the input (dihedral and user-given)
  std::size_t fixed_vertices = 0;           ///< corners, darts and user-given vertices kept in the base domain
  /// Original triangles still folded in the parameter domain after the flip repair (0: Π is one-to-one).
  std::size_t folded_triangles = 0;
  double seconds = 0;
};

/// Builds the hierarchy and Π for a triangle mesh that is a closed or bounded 2-manifold (any genus, any number
/// of components, consistently oriented).
/// Throws InvalidInput for a polygon mesh, an inconsistent mesh, a setting out of range or a user feature edge
/// that is not an edge of the mesh; TopologyError naming the problem for non-manifold edges or vertices,
/// inconsistently oriented faces, and faces that repeat a vertex.
[[nodiscard]] Hierarchy build_hierarchy(const IndexedMesh& mesh, const HierarchySettings& settings = {});

}  // namespace meshlod::maps
