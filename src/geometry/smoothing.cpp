#include "meshlod/geometry/smoothing.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#include <fmt/format.h>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/core/mesh_measures.hpp"
#include "meshlod/geometry/curvature.hpp"

namespace meshlod::geometry {
namespace {

void validate(const IndexedMesh& mesh, const SmoothingSettings& s) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("smooth: needs a triangle mesh (call triangulate first)");
  if (s.iterations < 0) throw InvalidInput(fmt::format("smooth: iterations = {} < 0", s.iterations));
  for (Index v : s.fixed_vertices) {
    if (v >= mesh.vertex_count()) {
      throw InvalidInput(fmt::format("smooth: fixed vertex {} >= vertex count {}", v, mesh.vertex_count()));
    }
  }
  if (s.method != SmoothingMethod::implicit && !(s.lambda > 0 && s.lambda <= 1)) {
    throw InvalidInput(fmt::format("smooth: lambda = {} is outside (0, 1]", s.lambda));
  }
  if (s.method == SmoothingMethod::taubin && !(s.mu < -s.lambda)) {
    throw InvalidInput(fmt::format("smooth: Taubin needs mu < -lambda (mu = {}, lambda = {})", s.mu, s.lambda));
  }
  if (s.method == SmoothingMethod::implicit && !(s.time_step > 0)) {
    throw InvalidInput(fmt::format("smooth: time_step = {} must be positive", s.time_step));
  }
}

/// Buffers of the explicit steps, kept from step to step: a fresh multi-megabyte buffer per step costs more in page
/// faults than the step's arithmetic (docs/BENCHMARKS.md, smoothing).
struct ExplicitScratch {
  std::vector<std::array<Index, 2>> ends;  ///< each edge's two vertices, read from the Connectivity once
  std::vector<Vec3> sum;
  std::vector<double> weight_sum;
  std::vector<double> w;  ///< cotangent weights only (uniform weights are 1)
};

/// One explicit step x ← x + factor·(normalized Laplacian of x) over the free vertices. The uniform weight sums (the
/// valences) are counted at the first step only; cotangent weights at every step (they follow the moving positions).
void explicit_step(IndexedMesh& mesh, const Connectivity& topology, LaplacianWeight weight, double factor,
                   const std::vector<bool>& fixed, ExplicitScratch& s) {
  const std::size_t nv = mesh.vertex_count();
  const bool is_uniform = weight == LaplacianWeight::uniform;
  const bool reweigh = !is_uniform || s.weight_sum.size() != nv;
  if (!is_uniform) edge_weights(mesh, topology, weight, /*clamp_negative=*/true, s.w);
  if (reweigh) s.weight_sum.assign(nv, 0.0);
  s.sum.assign(nv, Vec3::Zero());
  if (s.ends.size() != topology.edge_count()) {
    s.ends.resize(topology.edge_count());
    for (Index e = 0; e < topology.edge_count(); ++e) {
      const Index h = topology.edge_halfedge(e);
      s.ends[e] = {topology.source(h), topology.target(h)};
    }
  }
  const Vec3* p = mesh.positions.data();
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const auto [a, b] = s.ends[e];
    const double w = is_uniform ? 1.0 : s.w[e];
    const Vec3 d = w * (p[b] - p[a]);
    s.sum[a] += d;
    s.sum[b] -= d;
    if (reweigh) {
      s.weight_sum[a] += w;
      s.weight_sum[b] += w;
    }
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (!fixed[v] && s.weight_sum[v] > 0) mesh.positions[v] += factor * s.sum[v] / s.weight_sum[v];
  }
}

struct ImplicitStats {
  int iterations = 0;
  double error = 0;
};

/// One step of (M − dt·L) x' = M x with the fixed vertices' columns moved to the right-hand side.
ImplicitStats implicit_step(IndexedMesh& mesh, const Connectivity& topology, const SmoothingSettings& s, double dt,
                            const std::vector<bool>& fixed, const std::vector<Index>& free_index,
                            Eigen::Index free_count) {
  const std::vector<double> w = edge_weights(mesh, topology, s.weight, /*clamp_negative=*/true);
  std::vector<double> mass;
  if (s.weight == LaplacianWeight::cotangent) {
    mass = vertex_areas(mesh, VertexArea::barycentric);
  } else {
    mass.assign(mesh.vertex_count(), 0.0);
    for (Index e = 0; e < topology.edge_count(); ++e) {
      const Index h = topology.edge_halfedge(e);
      mass[topology.source(h)] += 1;
      mass[topology.target(h)] += 1;
    }
  }
  Eigen::MatrixXd rhs(free_count, 3);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(4 * w.size() + mesh.vertex_count());
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    if (fixed[v]) continue;
    const auto i = static_cast<Eigen::Index>(free_index[v]);
    // Isolated vertices get an identity row.
    const double m = mass[v] > 0 ? mass[v] : 1.0;
    triplets.emplace_back(i, i, m);
    rhs.row(i) = m * mesh.positions[v].transpose();
  }
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const Index h = topology.edge_halfedge(e);
    const Index a = topology.source(h), b = topology.target(h);
    const double k = dt * w[e];
    // −dt·L: +dt·w on the diagonal, −dt·w off it.
    for (auto [p, q] : {std::pair{a, b}, std::pair{b, a}}) {
      if (fixed[p]) continue;
      const auto i = static_cast<Eigen::Index>(free_index[p]);
      triplets.emplace_back(i, i, k);
      if (fixed[q]) {
        rhs.row(i) += k * mesh.positions[q].transpose();
      } else {
        triplets.emplace_back(i, static_cast<Eigen::Index>(free_index[q]), -k);
      }
    }
  }
  Eigen::SparseMatrix<double> A(free_count, free_count);
  A.setFromTriplets(triplets.begin(), triplets.end());

  Eigen::MatrixXd x(free_count, 3);
  ImplicitStats stats;
  if (s.solver == SparseSolver::ldlt) {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
    if (solver.info() != Eigen::Success) throw TopologyError("smooth: the implicit system could not be factorized");
    x = solver.solve(rhs);
  } else {
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> solver;
    solver.setTolerance(s.tolerance);
    solver.setMaxIterations(s.max_solver_iterations);
    solver.compute(A);
    Eigen::MatrixXd guess(free_count, 3);
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
      if (!fixed[v]) guess.row(static_cast<Eigen::Index>(free_index[v])) = mesh.positions[v].transpose();
    }
    for (int c = 0; c < 3; ++c) {
      x.col(c) = solver.solveWithGuess(rhs.col(c), guess.col(c));
      stats.iterations += static_cast<int>(solver.iterations());
      stats.error = std::max(stats.error, solver.error());
    }
  }
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    if (!fixed[v]) mesh.positions[v] = x.row(static_cast<Eigen::Index>(free_index[v])).transpose();
  }
  return stats;
}

}  // namespace

SmoothingResult smooth(IndexedMesh& mesh, const SmoothingSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  validate(mesh, settings);
  const Connectivity topology(mesh);
  const std::size_t nv = mesh.vertex_count();
  std::vector<bool> fixed(nv, false);
  for (Index v : settings.fixed_vertices) fixed[v] = true;
  if (settings.fix_boundary) {
    for (Index v = 0; v < nv; ++v) {
      if (topology.is_boundary_vertex(v)) fixed[v] = true;
    }
  }
  SmoothingResult result;
  result.fixed_vertices = static_cast<std::size_t>(std::count(fixed.begin(), fixed.end(), true));
  result.volume_before = signed_volume(mesh);
  const std::vector<Vec3> original = mesh.positions;
  const double diagonal = mesh.bounding_box().diagonal();

  if (settings.method == SmoothingMethod::implicit) {
    std::vector<Index> free_index(nv, kInvalidIndex);
    Eigen::Index free_count = 0;
    for (std::size_t v = 0; v < nv; ++v) {
      if (!fixed[v]) free_index[v] = static_cast<Index>(free_count++);
    }
    const double dt =
        settings.weight == LaplacianWeight::cotangent ? settings.time_step * diagonal * diagonal : settings.time_step;
    const bool rescale = settings.preserve_volume && result.fixed_vertices == 0 && result.volume_before != 0;
    for (int i = 0; i < settings.iterations && free_count > 0; ++i) {
      const ImplicitStats stats = implicit_step(mesh, topology, settings, dt, fixed, free_index, free_count);
      result.solver_iterations += stats.iterations;
      result.solver_error = std::max(result.solver_error, stats.error);
      if (rescale) {
        const double volume = signed_volume(mesh);
        if (volume != 0 && (volume > 0) == (result.volume_before > 0)) {
          Vec3 centroid = Vec3::Zero();
          for (const Vec3& p : mesh.positions) centroid += p;
          centroid /= static_cast<double>(nv);
          const double factor = std::cbrt(result.volume_before / volume);
          for (Vec3& p : mesh.positions) p = centroid + factor * (p - centroid);
        }
      }
      ++result.iterations;
    }
  } else {
    ExplicitScratch scratch;
    for (int i = 0; i < settings.iterations; ++i) {
      explicit_step(mesh, topology, settings.weight, settings.lambda, fixed, scratch);
      if (settings.method == SmoothingMethod::taubin) {
        explicit_step(mesh, topology, settings.weight, settings.mu, fixed, scratch);
      }
      ++result.iterations;
    }
  }
  result.volume_after = signed_volume(mesh);
  double max_move = 0;
  for (std::size_t v = 0; v < nv; ++v) max_move = std::max(max_move, (mesh.positions[v] - original[v]).norm());
  result.max_displacement = diagonal > 0 ? max_move / diagonal : 0.0;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace meshlod::geometry
