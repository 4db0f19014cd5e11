#include "simplify/detail/cell_grid.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace meshlod::detail {

// mean + A⁺(−b − A·mean) with the eigenvalues of A below 1e-3 × the largest truncated (a singular A falls back to
// the mean); the clamp keeps the per-cell error bound (the cell diagonal).
Vec3 quadric_representative(const Quadric& q, const Vec3& mean, const Vec3& lo, const Vec3& hi) {
  Eigen::Matrix3d a;
  a << q.a00, q.a01, q.a02, q.a01, q.a11, q.a12, q.a02, q.a12, q.a22;
  Vec3 p = mean;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(a);
  const Vec3 lambda = eig.eigenvalues();
  const double largest = lambda[2];
  if (largest > 0 && std::isfinite(largest)) {
    const Vec3 residual = -Vec3(q.b0, q.b1, q.b2) - a * mean;
    for (int i = 0; i < 3; ++i) {
      if (lambda[i] <= 1e-3 * largest) continue;
      const Vec3 u = eig.eigenvectors().col(i);
      p += (u.dot(residual) / lambda[i]) * u;
    }
  }
  return p.cwiseMax(lo).cwiseMin(hi);
}

}  // namespace meshlod::detail
