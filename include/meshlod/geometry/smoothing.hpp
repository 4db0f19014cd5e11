#pragma once

#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/geometry/laplacian.hpp"

/// Mesh smoothing (fairing) by diffusion of the vertex positions.
///
///   laplacian  x_i ← x_i + λ·Σ_j w_ij (x_j − x_i) / Σ_j w_ij                      (explicit, shrinks)
///   taubin     a λ step, then a μ step with μ < −λ < 0: a low-pass filter that does not shrink
///              (Taubin 1995; pass band k_PB = 1/λ + 1/μ, 0.1 by default)
///   implicit   (M − dt·L) x' = M x  with L the cotangent (or uniform) Laplacian and M the lumped mass matrix,
///              solved by a sparse Cholesky (SimplicialLDLT) or conjugate gradients: mean-curvature flow that is
///              stable for any step (Desbrun, Meyer, Schröder, Barr 1999)
///
/// Fixed vertices (the boundary unless asked otherwise, and settings.fixed_vertices) keep their positions exactly:
/// the explicit steps skip them; the implicit solve moves their columns to the right-hand side.
namespace meshlod::geometry {

enum class SmoothingMethod { laplacian, taubin, implicit };

enum class SparseSolver {
  ldlt,                ///< Eigen::SimplicialLDLT: direct, exact, memory O(fill-in)
  conjugate_gradient,  ///< Eigen::ConjugateGradient with a diagonal preconditioner, warm-started at the positions
};

/// Settings of smooth(). The defaults give a gentle Taubin filter over the uniform Laplacian.
struct SmoothingSettings {
  SmoothingMethod method = SmoothingMethod::taubin;
  /// Explicit methods: uniform (also evens out the sampling) or cotangent (moves along the normal only; negative
  /// cotangents are clamped to 0 so a step stays a convex combination). Implicit: cotangent is mean-curvature flow.
  LaplacianWeight weight = LaplacianWeight::uniform;
  /// Explicit steps (laplacian), λ|μ pairs (taubin) or implicit time steps. ≥ 0.
  int iterations = 10;
  double lambda = 0.5;  ///< explicit step in (0, 1]
  double mu = -0.53;    ///< Taubin's negative step; needs μ < −λ
  /// Implicit step. Cotangent weights: dt relative to the squared bounding-box diagonal (dt_abs = time_step·d²),
  /// so the flow is independent of the mesh's units. Uniform weights: dimensionless (umbrella steps; M = degrees).
  double time_step = 1e-4;
  SparseSolver solver = SparseSolver::ldlt;
  /// Conjugate gradients only: relative residual tolerance and iteration limit per solve.
  double tolerance = 1e-10;
  int max_solver_iterations = 1000;
  bool fix_boundary = true;          ///< keep vertices on unpaired edges (boundary, non-manifold) in place
  std::vector<Index> fixed_vertices = {};  ///< further vertices to keep in place
  /// Implicit flow on a closed mesh without fixed vertices: rescale about the centroid after each step so the
  /// enclosed volume stays that of the input (Desbrun et al. §5.4).
  bool preserve_volume = false;
};

/// What smooth() did.
struct SmoothingResult {
  int iterations = 0;              ///< steps (pairs for taubin) performed
  std::size_t fixed_vertices = 0;  ///< vertices held in place
  double max_displacement = 0;     ///< largest vertex movement, relative to the input's bounding-box diagonal
  double volume_before = 0;        ///< signed volume (meaningful for closed meshes), mesh units³
  double volume_after = 0;
  int solver_iterations = 0;       ///< conjugate-gradient iterations summed over the steps (0 for LDLT)
  double solver_error = 0;         ///< largest relative residual of a conjugate-gradient solve
  double seconds = 0;
};

/// Smooths the positions of a triangle mesh in place; connectivity and attributes are unchanged.
/// Throws InvalidInput for a polygon mesh, a fixed vertex out of range, iterations < 0, λ outside (0, 1], μ ≥ −λ
/// (taubin) or time_step ≤ 0 (implicit); TopologyError if the implicit system cannot be factorized.
/// Complexity: O(iterations · F) explicit; implicit adds one sparse factorization or CG solve per step.
SmoothingResult smooth(IndexedMesh& mesh, const SmoothingSettings& settings = {});

}  // namespace meshlod::geometry
