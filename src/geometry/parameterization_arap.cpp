// As-rigid-as-possible parameterization (Liu, Zhang, Xu, Gotsman, Gortler, "A Local/Global Approach to Mesh
// Parameterization", SGP 2008), the ARAP variant (λ = 0): every flattened triangle should map to the plane by a
// rotation.
//
//   E(u, R) = Σ_T Σ_{k} cot θ_k^T · |(u_i − u_j) − R_T (x_i − x_j)|²     (i, j the corners beside corner k)
//
// For fixed u each R_T is the rotation closest to S_T = Σ_k cot θ_k (u_i − u_j)(x_i − x_j)ᵀ; for fixed R the
// minimizer solves L u = b with L the cotangent Laplacian, the same matrix every iteration, so it is factorized once.
#include <cmath>
#include <limits>

#include <Eigen/SparseCholesky>

#include "meshlod/core/error.hpp"
#include "parameterization_steps.hpp"

namespace meshlod::geometry::detail {
namespace {

/// A triangle of the mesh as ARAP sees it: corners, flattened positions and the cotangent at each corner.
struct FlatTriangle {
  std::array<Index, 3> v;
  std::array<Vec2, 3> x;
  std::array<double, 3> cot;
};

double cotangent_2d(const Vec2& at, const Vec2& a, const Vec2& b) {
  const Vec2 u = a - at, w = b - at;
  return u.dot(w) / std::abs(u.x() * w.y() - u.y() * w.x());
}

/// The rotation R maximizing tr(Rᵀ S): for R = [c −s; s c], tr(Rᵀ S) = c(S00 + S11) + s(S10 − S01), so (c, s) is
/// that vector normalized. A closed form of the SVD solution U·Vᵀ that also never returns a reflection.
Eigen::Matrix2d closest_rotation(const Eigen::Matrix2d& s) {
  const double c = s(0, 0) + s(1, 1), sn = s(1, 0) - s(0, 1);
  const double norm = std::hypot(c, sn);
  Eigen::Matrix2d r;
  if (norm == 0) {
    r.setIdentity();
  } else {
    r << c / norm, -sn / norm, sn / norm, c / norm;
  }
  return r;
}

double energy(const std::vector<FlatTriangle>& triangles, const std::vector<Eigen::Matrix2d>& rotations,
              const std::vector<Vec2>& uvs) {
  double e = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const FlatTriangle& tri = triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      const Vec2 r = (uvs[tri.v[i]] - uvs[tri.v[j]]) - rotations[t] * (tri.x[i] - tri.x[j]);
      e += tri.cot[k] * r.squaredNorm();
    }
  }
  return e;
}

}  // namespace

ArapOutcome arap_refine(const IndexedMesh& mesh, const DiskTopology& disk, Index pinned_vertex,
                        const ParameterizationSettings& settings, std::vector<Vec2>& uvs) {
  std::vector<FlatTriangle> triangles(mesh.face_count());
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    FlatTriangle& t = triangles[f];
    t.v = mesh.triangle(f);
    t.x = flatten_triangle(mesh.positions[t.v[0]], mesh.positions[t.v[1]], mesh.positions[t.v[2]]);
    for (int k = 0; k < 3; ++k) t.cot[k] = cotangent_2d(t.x[k], t.x[(k + 1) % 3], t.x[(k + 2) % 3]);
  }
  std::vector<Index> unknown(mesh.vertex_count(), kInvalidIndex);
  Index n = 0;
  for (Index v = 0; v < mesh.vertex_count(); ++v) {
    if (disk.referenced[v] && v != pinned_vertex) unknown[v] = n++;
  }
  // The Dirichlet form Σ cot·|u_i − u_j|² is positive semi-definite with only constants in its kernel (even with
  // negative cotangents), so pinning one vertex makes L positive definite.
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(12 * triangles.size());
  for (const FlatTriangle& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const Index i = unknown[t.v[(k + 1) % 3]], j = unknown[t.v[(k + 2) % 3]];
      const double w = t.cot[k];
      if (i != kInvalidIndex) entries.emplace_back(i, i, w);
      if (j != kInvalidIndex) entries.emplace_back(j, j, w);
      if (i != kInvalidIndex && j != kInvalidIndex) {
        entries.emplace_back(i, j, -w);
        entries.emplace_back(j, i, -w);
      }
    }
  }
  Eigen::SparseMatrix<double> laplacian(n, n);
  laplacian.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(laplacian);
  if (solver.info() != Eigen::Success) throw TopologyError("parameterize: the ARAP system could not be factorized");

  const Vec2 pinned_uv = uvs[pinned_vertex];
  std::vector<Eigen::Matrix2d> rotations(triangles.size());
  Eigen::MatrixX2d rhs(n, 2);
  ArapOutcome outcome;
  double previous = std::numeric_limits<double>::infinity();
  for (int iteration = 1; iteration <= settings.max_iterations; ++iteration) {
    for (std::size_t f = 0; f < triangles.size(); ++f) {
      const FlatTriangle& t = triangles[f];
      Eigen::Matrix2d s = Eigen::Matrix2d::Zero();
      for (int k = 0; k < 3; ++k) {
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        s += t.cot[k] * (uvs[t.v[i]] - uvs[t.v[j]]) * (t.x[i] - t.x[j]).transpose();
      }
      rotations[f] = closest_rotation(s);
    }
    rhs.setZero();
    for (std::size_t f = 0; f < triangles.size(); ++f) {
      const FlatTriangle& t = triangles[f];
      for (int k = 0; k < 3; ++k) {
        const Index vi = t.v[(k + 1) % 3], vj = t.v[(k + 2) % 3];
        const Vec2 target = t.cot[k] * (rotations[f] * (t.x[(k + 1) % 3] - t.x[(k + 2) % 3]));
        // The pinned vertex's column moves to the right-hand side: + w·u_pinned in its neighbour's row.
        if (unknown[vi] != kInvalidIndex) {
          rhs.row(unknown[vi]) += target.transpose();
          if (vj == pinned_vertex) rhs.row(unknown[vi]) += t.cot[k] * pinned_uv.transpose();
        }
        if (unknown[vj] != kInvalidIndex) {
          rhs.row(unknown[vj]) -= target.transpose();
          if (vi == pinned_vertex) rhs.row(unknown[vj]) += t.cot[k] * pinned_uv.transpose();
        }
      }
    }
    const Eigen::MatrixX2d solution = solver.solve(rhs);
    if (!solution.allFinite()) throw TopologyError("parameterize: the ARAP system could not be solved");
    for (Index v = 0; v < mesh.vertex_count(); ++v) {
      if (unknown[v] != kInvalidIndex) uvs[v] = solution.row(unknown[v]).transpose();
    }
    outcome.iterations = iteration;
    outcome.energy = energy(triangles, rotations, uvs);
    if (std::isfinite(previous) && previous - outcome.energy <= settings.tolerance * previous) break;
    previous = outcome.energy;
  }
  return outcome;
}

}  // namespace meshlod::geometry::detail
