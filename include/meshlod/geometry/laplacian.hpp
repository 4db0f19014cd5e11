#pragma once

#include <vector>

#include <Eigen/SparseCore>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/indexed_mesh.hpp"

/// Discrete Laplace–Beltrami operators of a triangle mesh, shared by curvature, smoothing and parameterization.
///
///   (L x)_i = Σ_{j ∈ N(i)} w_ij (x_j − x_i)      w_ij = 1 (uniform) or ½(cot α_ij + cot β_ij) (cotangent)
///
/// α_ij and β_ij are the angles opposite edge ij in its (one or two) faces. L is symmetric and negative
/// semi-definite when all weights are non-negative (always for uniform; for cotangent on Delaunay meshes).
namespace meshlod::geometry {

enum class LaplacianWeight {
  uniform,    ///< w = 1: the umbrella operator, moves vertices tangentially too (regularizes sampling)
  cotangent,  ///< w = ½(cot α + cot β): the mean-curvature normal, depends only on the geometry
};

/// Cotangent of the angle at `at` in the triangle (at, a, b): (u·v)/|u×v|, with |u×v| floored at 1e-12·|u||v| so a
/// degenerate triangle gives a large finite value instead of infinity.
[[nodiscard]] double cotangent(const Vec3& at, const Vec3& a, const Vec3& b);

/// The weight of every undirected edge of `topology` (indexed like Connectivity::edge()). Non-manifold edges sum the
/// cotangents of all their faces. `clamp_negative` replaces negative cotangent weights by 0 (keeps L negative
/// semi-definite on obtuse meshes). Precondition: `topology` was built from `mesh`. O(F).
[[nodiscard]] std::vector<double> edge_weights(const IndexedMesh& mesh, const Connectivity& topology,
                                               LaplacianWeight weight, bool clamp_negative = false);

/// The same weights written into `out` (resized to the edge count), reusing its memory: for callers that recompute
/// them every iteration. O(F).
void edge_weights(const IndexedMesh& mesh, const Connectivity& topology, LaplacianWeight weight, bool clamp_negative,
                  std::vector<double>& out);

/// The V × V matrix L above (off-diagonal w_ij, diagonal −Σ_j w_ij). Precondition: `topology` was built from `mesh`.
/// O(V + E).
[[nodiscard]] Eigen::SparseMatrix<double> laplacian_matrix(const IndexedMesh& mesh, const Connectivity& topology,
                                                           LaplacianWeight weight, bool clamp_negative = false);

}  // namespace meshlod::geometry
