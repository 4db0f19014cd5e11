#pragma once

#include <array>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

/// Uniform subdivision surfaces.
///
///   loop           triangles, 1→4, approximating (Loop 1987; β_n = (5/8 − (3/8 + ¼cos(2π/n))²)/n)
///                     vertex  (1 − nβ) v + β Σ v_j          edge  ⅜(a + b) + ⅛(c + d)
///                     crease/boundary vertex ⅛(a + 6v + b),  crease/boundary edge ½(a + b),  corner fixed
///   butterfly      triangles, 1→4, interpolating: modified butterfly (Zorin, Schröder, Sweldens 1996):
///                     the 10-point stencil between regular vertices, the valence-k stencil at extraordinary
///                     ones (averaged when both are), the 4-point rule on boundary edges
///   catmull_clark  any polygons → quads (Catmull & Clark 1978): face point = centroid,
///                     edge ¼(a + b + f₁ + f₂), vertex (Q + 2R + (n − 3)v)/n; creases and boundaries as cubic
///                     B-splines: edge ½(a + b), vertex ⅛(a + 6v + b), corner fixed
///   doo_sabin      any polygons (Doo & Sabin 1978): one point per corner, Σ α_k p_k with α_0 = (n + 5)/4n,
///                     α_k = (3 + 2cos(2πk/n))/4n; a face per face, per interior edge and per interior vertex
///   sqrt3          triangles, 1→3 (Kobbelt 2000): face centroids, vertex (1 − α)v + α/n Σ v_j with
///                     α = (4 − 2cos(2π/n))/9, old edges flipped; boundary vertices and edges kept as they are
///
/// Output vertex order (by construction, so results are deterministic): loop and butterfly: old vertices, then one
/// per edge; catmull_clark: old vertices, face points, edge points; doo_sabin: one per input corner; sqrt3: old
/// vertices, then face centroids. The children of a face are contiguous and in the order of its corners, so
/// face_materials are carried to them; other attributes (normals, colours, UVs, channels, wedges) are dropped.
/// Non-manifold edges are subdivided like creases.
namespace meshlod::geometry {

enum class SubdivisionScheme { loop, butterfly, catmull_clark, doo_sabin, sqrt3 };

/// Settings of subdivide().
struct SubdivisionSettings {
  SubdivisionScheme scheme = SubdivisionScheme::loop;
  int iterations = 1;  ///< ≥ 0; every iteration multiplies the face count by 4 (loop, butterfly), 3 (sqrt3) or so
  /// loop and catmull_clark: edges (pairs of input vertex indices, either order) to keep sharp; they and their
  /// children follow the crease rules. Pairs that are not edges of the mesh are ignored (and counted).
  std::vector<std::array<Index, 2>> crease_edges = {};
  /// loop and catmull_clark: edges whose dihedral angle exceeds this many degrees are creases too; ≥ 180 disables.
  double crease_angle_degrees = 180;
  /// loop only: after the last iteration, move every vertex to its limit position (Loop's limit masks:
  /// (εv + Σ v_j)/(ε + n) with ε = 3/(8β_n); (v_a + 4v + v_b)/6 on creases; corners stay).
  bool limit_positions = false;
};

/// What subdivide() did.
struct SubdivisionResult {
  std::size_t vertices_before = 0, faces_before = 0;
  std::size_t vertices_after = 0, faces_after = 0;
  int iterations = 0;
  std::size_t crease_edges = 0;     ///< input edges marked sharp (given or by angle; boundary edges not counted)
  std::size_t ignored_creases = 0;  ///< crease_edges pairs that are no edge of the mesh
  double seconds = 0;
};

/// Subdivides the mesh in place. loop, butterfly and sqrt3 need a triangle mesh; catmull_clark and doo_sabin take
/// any polygon mesh and return a polygon mesh (face_offsets set). Throws InvalidInput for a polygon mesh given to a
/// triangle scheme, iterations < 0, a crease vertex out of range, or (loop, butterfly) an output beyond 32-bit
/// indices, refused before the mesh is touched. A mesh without faces is left as it is. O(output size) per iteration.
SubdivisionResult subdivide(IndexedMesh& mesh, const SubdivisionSettings& settings = {});

/// subdivide() of a copy of `input`, written to `output`, whose buffers are reused: a caller that subdivides again
/// and again (an interactive level of detail) keeps one output mesh, and once its capacity suffices a Loop call
/// allocates only O(input) memory. The result equals subdivide() on a copy of `input`. Throws as subdivide().
SubdivisionResult subdivide(const IndexedMesh& input, IndexedMesh& output, const SubdivisionSettings& settings = {});

/// Moves every vertex of a triangle mesh to its Loop limit position (see SubdivisionSettings::limit_positions;
/// boundary and non-manifold edges are creases). Throws InvalidInput for a polygon mesh. O(V + F).
void project_to_loop_limit(IndexedMesh& mesh);

}  // namespace meshlod::geometry
