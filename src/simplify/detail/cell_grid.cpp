#include "simplify/detail/cell_grid.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace meshlod::detail {

// mean + A⁺(−b − A·mean) with the eigenvalues of A below 1e-3 × the largest truncated (a singular A falls back to
// the mean); the clamp keeps the per-cell error bound (the cell diagonal).
Vec3 quadric_representative(const Quadric& q, const Vec3& mean, const Vec3& lo, const Vec3& hi) {
  Eigen::Matrix3d a;
  a << q.a00, q.a01, q.a02, q.a01, q.a11, q.a12, q.a02, q.a12, q.a22;
  const Vec3 residual = -Vec3(q.b0, q.b1, q.b2) - a * mean;

  // When det A > 2.5e-4 (trace A)³, no eigenvalue is truncated (λmin ≥ 4 det / trace², λmax ≤ trace), so A⁺ = A⁻¹:
  // solve by the adjugate instead of the eigendecomposition (cells on curved parts, several times cheaper).
  const double c00 = q.a11 * q.a22 - q.a12 * q.a12, c01 = q.a02 * q.a12 - q.a01 * q.a22,
               c02 = q.a01 * q.a12 - q.a02 * q.a11;
  const double det = q.a00 * c00 + q.a01 * c01 + q.a02 * c02;
  const double trace = q.a00 + q.a11 + q.a22;
  if (trace > 0 && std::isfinite(det) && det > 2.5e-4 * trace * trace * trace) {
    const double c11 = q.a00 * q.a22 - q.a02 * q.a02, c12 = q.a01 * q.a02 - q.a00 * q.a12,
                 c22 = q.a00 * q.a11 - q.a01 * q.a01;
    const Vec3 step(c00 * residual.x() + c01 * residual.y() + c02 * residual.z(),
                    c01 * residual.x() + c11 * residual.y() + c12 * residual.z(),
                    c02 * residual.x() + c12 * residual.y() + c22 * residual.z());
    return (mean + step / det).cwiseMax(lo).cwiseMin(hi);
  }

  Vec3 p = mean;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(a);
  const Vec3 lambda = eig.eigenvalues();
  const double largest = lambda[2];
  if (largest > 0 && std::isfinite(largest)) {
    for (int i = 0; i < 3; ++i) {
      if (lambda[i] <= 1e-3 * largest) continue;
      const Vec3 u = eig.eigenvectors().col(i);
      p += (u.dot(residual) / lambda[i]) * u;
    }
  }
  return p.cwiseMax(lo).cwiseMin(hi);
}

}  // namespace meshlod::detail
