#pragma once

#include <array>
#include <cstddef>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/geometry/parameterization_distortion.hpp"

/// Parameterization of a disk-like triangle mesh: one UV per vertex, written to IndexedMesh::uvs.
///
///   tutte  boundary loop → convex polygon (circle or square, by arc length); every interior vertex the weighted
///          average of its neighbours:  Σ_j w_ij (u_j − u_i) = 0.  Uniform (Tutte 1963) and mean-value weights
///          (Floater 2003; positive, so the map is bijective) or cotangent weights (the harmonic map, Pinkall &
///          Polthier 1993; may fold on obtuse meshes). Symmetric weights: SimplicialLDLT; mean value: SparseLU.
///   lscm   least-squares conformal map with a free boundary (Lévy, Petitjean, Ray, Maillot 2002): minimize
///          Σ_T A_T |∇v − rot90(∇u)|² with two boundary vertices pinned (the farthest pair, at their 3D distance);
///          normal equations solved by SimplicialLDLT.
///   arap   as-rigid-as-possible (Liu, Zhang, Xu, Gotsman, Gortler 2008), free boundary, started from LSCM:
///            local:  R_T = the rotation closest to the UV triangle's map from its flattened 3D triangle
///            global: L u = Σ_T cot-weighted R_T (x_i − x_j)   (cotangent Laplacian, one vertex pinned)
///          L is factorized once; iterations stop when the energy decreases by less than `tolerance` (relative).
///
/// Tutte's UVs lie in [0, 1]² by construction; LSCM's and ARAP's are scaled uniformly and translated into it
/// (touching two opposite sides). Per-corner UVs (`corner_uvs`) are cleared since they would override the new
/// per-vertex ones in the writers. Unreferenced vertices get UV (0, 0).
namespace meshlod::geometry {

enum class ParameterizationMethod { tutte, lscm, arap };

/// Tutte edge weights.
enum class TutteWeight {
  uniform,     ///< w = 1 (barycentric mapping)
  cotangent,   ///< w = cot α + cot β (harmonic; negative on obtuse triangles, so flips are possible)
  mean_value,  ///< w_ij = (tan(γ/2) + tan(δ/2)) / |x_i − x_j|, γ, δ the angles at i beside edge ij (not symmetric)
};

/// The convex polygon the boundary of a Tutte map is fixed to.
enum class BoundaryShape {
  circle,  ///< centre (½, ½), radius ½, vertices placed by arc length
  square,  ///< [0, 1]²; the four boundary vertices nearest to quarter arc lengths become its corners
};

struct ParameterizationSettings {
  ParameterizationMethod method = ParameterizationMethod::lscm;
  TutteWeight weight = TutteWeight::mean_value;    ///< tutte only
  BoundaryShape boundary = BoundaryShape::circle;  ///< tutte only
  int max_iterations = 100;                        ///< arap: local/global iterations, ≥ 1
  double tolerance = 1e-6;                         ///< arap: stop when (E_prev − E)/E_prev < tolerance, > 0
};

struct ParameterizationResult {
  ParameterizationDistortion distortion;  ///< of the final UVs; distortion.flipped_triangles is the bijectivity check
  std::size_t vertices = 0;               ///< vertices the faces use
  std::size_t faces = 0;
  std::size_t boundary_vertices = 0;
  /// lscm and arap: the two boundary vertices pinned by LSCM.
  std::array<Index, 2> pinned = {kInvalidIndex, kInvalidIndex};
  int iterations = 0;       ///< arap local/global iterations (0 for tutte and lscm)
  double arap_energy = 0;   ///< arap: final Σ_T Σ_edges cot·|Δu − R_T Δx|² (mesh units²)
  double seconds = 0;
};

/// Computes UVs for a disk-like triangle mesh and stores them in mesh.uvs (positions and faces are unchanged).
///
/// The mesh must be a topological disk: a triangle mesh, one connected component, manifold and consistently
/// oriented, exactly one boundary loop and Euler characteristic 1. Anything else throws InvalidInput naming what
/// is wrong (closed, several boundary loops, a handle, non-manifold edges or vertices, several components); such a
/// mesh has to be cut into disks first. Also InvalidInput for a polygon mesh, triangles of zero area (repair the
/// mesh), a square boundary with fewer than 4 boundary vertices, or settings out of range; TopologyError if a
/// linear system cannot be factorized.
/// Complexity: one sparse factorization (tutte, lscm) plus, for arap, O(F) per iteration and one back-substitution.
ParameterizationResult parameterize(IndexedMesh& mesh, const ParameterizationSettings& settings = {});

}  // namespace meshlod::geometry
