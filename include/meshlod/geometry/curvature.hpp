#pragma once

#include <vector>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/geometry/normals.hpp"

/// Discrete curvatures of a triangle mesh (Meyer, Desbrun, Schröder, Barr: "Discrete differential-geometry operators
/// for triangulated 2-manifolds", 2003; Cohen-Steiner, Morvan: "Restricted Delaunay triangulations and normal cycle",
/// 2003, for the edge-based mean curvature).
///
///   Gaussian   K_v  = 2π − Σ_{corners at v} θ                       interior vertex (angle defect, integral)
///              k_g  =  π − Σ_{corners at v} θ                       boundary vertex (turning angle, integral)
///              Σ K_v + Σ k_g = 2π·χ                                  discrete Gauss–Bonnet, exact up to round-off
///   mean       H_v  = ¼ Σ_{edges e ∋ v} |e|·β_e                      by edges (β: signed dihedral angle)
///              H_v n_v = 1/(4A_v) Σ_j (cot α_ij + cot β_ij)(x_i − x_j) by the cotangent Laplacian (pointwise)
///   principal  fit z = a x² + b xy + c y² + d x + e y over the tangent plane of v to the k-ring, take the
///              eigenvalues and eigenvectors of the shape operator I⁻¹·II of that graph at the origin
///
/// Signs: with outward (counter-clockwise) orientation a convex surface has positive mean and principal curvatures;
/// a sphere of radius r gives H ≈ κ1 ≈ κ2 ≈ 1/r and K ≈ 1/r². Units: integral values are dimensionless (Gaussian)
/// or a length (mean); pointwise values are 1/length (mean, principal) or 1/length² (Gaussian).
namespace meshlod::geometry {

/// The area of the surface attributed to each vertex, which turns integral curvatures into pointwise ones.
enum class VertexArea {
  barycentric,    ///< one third of each incident triangle
  mixed_voronoi,  ///< Meyer et al.'s mixed area: Voronoi region, but half/quarter of obtuse triangles; sums to the area
};

/// The area of every vertex (length²); 0 for vertices no face uses. The areas sum to the surface area.
/// Precondition: a triangle mesh (throws InvalidInput otherwise). O(F).
[[nodiscard]] std::vector<double> vertex_areas(const IndexedMesh& mesh, VertexArea kind = VertexArea::mixed_voronoi);

/// Gaussian curvature by angle defects, with the boundary term that makes Gauss–Bonnet exact on open meshes.
struct GaussianCurvature {
  std::vector<double> angle_defect;        ///< integral K (radians): 2π − Σθ at interior vertices, 0 on the boundary
  std::vector<double> geodesic_curvature;  ///< integral k_g (radians): π − Σθ at boundary vertices, 0 inside
  std::vector<double> pointwise;           ///< angle_defect / vertex area (1/length²); 0 on the boundary
  double total_angle_defect = 0;           ///< Σ angle_defect
  double total_geodesic_curvature = 0;     ///< Σ geodesic_curvature
  /// Σ K + Σ k_g: equals 2π·χ (χ = Connectivity::euler_characteristic()) on a manifold mesh, up to round-off.
  [[nodiscard]] double total() const { return total_angle_defect + total_geodesic_curvature; }
};

/// Gaussian curvature of every vertex. Boundary vertices are those of Connectivity::is_boundary_vertex(); on
/// non-manifold meshes the Gauss–Bonnet sum need not hold. Precondition: `topology` was built from `mesh`. O(F).
[[nodiscard]] GaussianCurvature gaussian_curvature(const IndexedMesh& mesh, const Connectivity& topology,
                                                   VertexArea area = VertexArea::mixed_voronoi);

/// How mean curvature is discretized.
enum class MeanCurvatureMethod {
  edges,      ///< ¼ Σ |e|·β_e over the edges at the vertex (dihedral angles; boundary edges contribute 0)
  cotangent,  ///< the length of the cotangent-Laplacian mean-curvature vector, signed by the vertex normal
};

/// Mean curvature H = (κ1 + κ2)/2 per vertex.
struct MeanCurvature {
  std::vector<double> integral;   ///< H·A_v (length)
  std::vector<double> pointwise;  ///< H (1/length); boundary vertices get 0 for the cotangent method
  std::vector<Vec3> vector;       ///< H·n (cotangent method only, 1/length; empty for edges)
};

/// Mean curvature of every vertex. Precondition: `topology` was built from `mesh`. O(F).
[[nodiscard]] MeanCurvature mean_curvature(const IndexedMesh& mesh, const Connectivity& topology,
                                           MeanCurvatureMethod method = MeanCurvatureMethod::cotangent,
                                           VertexArea area = VertexArea::mixed_voronoi);

/// Settings of principal_curvatures().
struct PrincipalCurvatureSettings {
  /// Neighbourhood of the fit: the k-ring of the vertex, 1 ≤ rings ≤ 8. The 2-ring gives ~18 points on a regular
  /// mesh, which keeps the fit stable under noise; rings grow automatically until at least 5 points are found.
  int rings = 2;
  NormalWeight normal_weight = NormalWeight::angle;  ///< the tangent plane is orthogonal to this vertex normal
};

/// Principal curvatures κ1 ≥ κ2 (1/length) and their unit directions (tangent to the surface) per vertex.
/// Vertices whose neighbourhood is too small for a fit (< 3 points) or that no face uses get zeros.
struct PrincipalCurvatures {
  std::vector<double> k1, k2;
  std::vector<Vec3> d1, d2;
  std::vector<Vec3> normal;  ///< the unit normal used for the tangent plane
};

/// Principal curvatures by quadratic-patch fitting. Precondition: `topology` was built from `mesh`; throws
/// InvalidInput if settings.rings is outside [1, 8]. O(V · ring size).
[[nodiscard]] PrincipalCurvatures principal_curvatures(const IndexedMesh& mesh, const Connectivity& topology,
                                                       const PrincipalCurvatureSettings& settings = {});

/// |κ1| + |κ2| per vertex: the total absolute curvature MAPS uses as its removal priority (1/length).
[[nodiscard]] std::vector<double> absolute_curvature(const PrincipalCurvatures& curvatures);

/// Signed dihedral angle of every edge of `topology` (radians, in [−π, π]): the angle between the normals of its
/// two faces, positive where the surface is convex. 0 for boundary, non-manifold and inconsistent edges.
[[nodiscard]] std::vector<double> dihedral_angles(const IndexedMesh& mesh, const Connectivity& topology);

}  // namespace meshlod::geometry
