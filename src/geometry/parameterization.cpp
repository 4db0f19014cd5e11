#include "meshlod/geometry/parameterization.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "meshlod/core/mesh_measures.hpp"
#include "meshlod/geometry/laplacian.hpp"
#include "parameterization_steps.hpp"

namespace meshlod::geometry {
namespace detail {

std::array<Vec2, 3> flatten_triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a;
  const double l1 = e1.norm();
  const Vec3 x = e1 / l1;
  const double px = e2.dot(x);
  const double py = (e2 - px * x).norm();
  return {Vec2(0, 0), Vec2(l1, 0), Vec2(px, py)};
}

}  // namespace detail

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplets = std::vector<Eigen::Triplet<double>>;

void validate_settings(const IndexedMesh& mesh, const ParameterizationSettings& s) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("parameterize: needs a triangle mesh (call triangulate first)");
  if (s.max_iterations < 1) throw InvalidInput(fmt::format("parameterize: max_iterations = {} < 1", s.max_iterations));
  if (!(s.tolerance > 0)) throw InvalidInput(fmt::format("parameterize: tolerance = {} must be positive", s.tolerance));
}

/// Zero-area triangles have no conformal structure and no cotangents: refuse them before building anything.
void check_no_degenerate_triangles(const IndexedMesh& mesh) {
  const double diagonal = mesh.bounding_box().diagonal();
  const double min_area = 1e-12 * diagonal * diagonal;  // mesh_info's definition of a degenerate face
  std::size_t count = 0, first = 0;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto [a, b, c] = mesh.triangle(f);
    const bool repeated = a == b || b == c || a == c;
    if (repeated || triangle_area(mesh.positions[a], mesh.positions[b], mesh.positions[c]) <= min_area) {
      if (count++ == 0) first = f;
    }
  }
  if (count > 0) {
    throw InvalidInput(fmt::format("parameterize: {} triangles of zero area (the first is face {}); remove them "
                                   "first (meshlod repair)",
                                   count, first));
  }
}

detail::DiskTopology check_disk(const IndexedMesh& mesh, const Connectivity& topology) {
  const std::string cut_hint = "cut it into disk-like charts first";
  const std::size_t nonmanifold_edges = topology.nonmanifold_edges().size();
  const std::size_t nonmanifold_vertices = topology.nonmanifold_vertices().size();
  if (nonmanifold_edges > 0 || nonmanifold_vertices > 0) {
    throw InvalidInput(fmt::format("parameterize: the mesh is not manifold ({} non-manifold edges, {} non-manifold "
                                   "vertices); a parameterization needs a disk (meshlod repair splits them)",
                                   nonmanifold_edges, nonmanifold_vertices));
  }
  std::size_t inconsistent = 0;
  for (Index e = 0; e < topology.edge_count(); ++e) inconsistent += topology.is_inconsistent_edge(e) ? 1 : 0;
  if (inconsistent > 0) {
    throw InvalidInput(fmt::format("parameterize: {} edges join faces of opposite orientation; orient the mesh "
                                   "first (meshlod repair)",
                                   inconsistent));
  }
  const Index components = topology.face_components().count;
  if (components != 1) {
    throw InvalidInput(fmt::format("parameterize: the mesh has {} connected components; a disk has one ({})",
                                   components, components == 0 ? "the mesh has no faces" : "split it first"));
  }
  std::vector<std::vector<Index>> loops = topology.boundary_loops();
  const long long chi = topology.euler_characteristic();
  if (loops.empty()) {
    throw InvalidInput(fmt::format("parameterize: the mesh is closed (genus {}, no boundary); a parameterization "
                                   "needs a disk: {}",
                                   (2 - chi) / 2, cut_hint));
  }
  if (loops.size() > 1) {
    throw InvalidInput(fmt::format("parameterize: the mesh has {} boundary loops; a disk has one (fill the holes or "
                                   "cut between them first)",
                                   loops.size()));
  }
  if (chi != 1) {
    throw InvalidInput(fmt::format("parameterize: the mesh has one boundary loop but genus {} (Euler characteristic "
                                   "{}); a disk has genus 0: {}",
                                   (1 - chi) / 2, chi, cut_hint));
  }
  detail::DiskTopology disk;
  disk.boundary = std::move(loops.front());
  disk.on_boundary.assign(mesh.vertex_count(), false);
  for (Index v : disk.boundary) disk.on_boundary[v] = true;
  disk.referenced.assign(mesh.vertex_count(), false);
  for (Index v : mesh.indices) disk.referenced[v] = true;
  disk.referenced_count = static_cast<std::size_t>(std::count(disk.referenced.begin(), disk.referenced.end(), true));
  return disk;
}

/// Cumulative arc length of the boundary loop at each of its vertices, as a fraction of the perimeter in [0, 1).
std::vector<double> arc_length_fractions(const IndexedMesh& mesh, const std::vector<Index>& loop) {
  std::vector<double> t(loop.size(), 0.0);
  double length = 0;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    t[k] = length;
    length += (mesh.positions[loop[(k + 1) % loop.size()]] - mesh.positions[loop[k]]).norm();
  }
  for (double& x : t) x /= length;
  return t;
}

void place_on_circle(const IndexedMesh& mesh, const std::vector<Index>& loop, std::vector<Vec2>& uvs) {
  const std::vector<double> t = arc_length_fractions(mesh, loop);
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const double angle = 2 * std::numbers::pi * t[k];
    uvs[loop[k]] = Vec2(0.5 + 0.5 * std::cos(angle), 0.5 + 0.5 * std::sin(angle));
  }
}

/// The boundary loop rotated to start at its sharpest vertex (the smallest sum of face angles), so that a mesh with
/// corners of its own (a rectangle, a CAD patch) keeps one of them as a corner of the square.
std::vector<Index> start_at_sharpest(const IndexedMesh& mesh, const detail::DiskTopology& disk) {
  std::vector<double> angle_sum(mesh.vertex_count(), 0.0);
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const std::array<Index, 3> v = mesh.triangle(f);
    for (int k = 0; k < 3; ++k) {
      if (!disk.on_boundary[v[k]]) continue;
      const Vec3 a = mesh.positions[v[(k + 1) % 3]] - mesh.positions[v[k]];
      const Vec3 b = mesh.positions[v[(k + 2) % 3]] - mesh.positions[v[k]];
      angle_sum[v[k]] += std::atan2(a.cross(b).norm(), a.dot(b));
    }
  }
  std::vector<Index> loop = disk.boundary;
  const auto sharpest = std::min_element(loop.begin(), loop.end(),
                                         [&](Index a, Index b) { return angle_sum[a] < angle_sum[b]; });
  std::rotate(loop.begin(), sharpest, loop.end());
  return loop;
}

/// Corners at the sharpest boundary vertex and at those nearest to a quarter, half and three quarters of the
/// perimeter from it (each strictly after the previous one), the sides between them by arc length: every side gets
/// at least its two corners, so no triangle is flattened against a side unless the mesh itself has such a triangle.
void place_on_square(const IndexedMesh& mesh, const detail::DiskTopology& disk, std::vector<Vec2>& uvs) {
  const std::size_t n = disk.boundary.size();
  if (n < 4) {
    throw InvalidInput(fmt::format("parameterize: a square boundary needs at least 4 boundary vertices, not {}", n));
  }
  const std::vector<Index> loop = start_at_sharpest(mesh, disk);
  const std::vector<double> t = arc_length_fractions(mesh, loop);
  std::array<std::size_t, 5> corner = {0, 0, 0, 0, n};
  for (std::size_t m = 1; m < 4; ++m) {
    std::size_t best = corner[m - 1] + 1;
    const std::size_t last = n - (4 - m);  // leave room for the remaining corners
    for (std::size_t k = best; k <= last; ++k) {
      if (std::abs(t[k] - 0.25 * static_cast<double>(m)) < std::abs(t[best] - 0.25 * static_cast<double>(m))) best = k;
    }
    corner[m] = best;
  }
  const std::array<Vec2, 5> square = {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1), Vec2(0, 0)};
  for (std::size_t m = 0; m < 4; ++m) {
    const double t0 = t[corner[m]], t1 = m == 3 ? 1.0 : t[corner[m + 1]];
    for (std::size_t k = corner[m]; k < corner[m + 1]; ++k) {
      const double s = (t[k] - t0) / (t1 - t0);
      uvs[loop[k]] = (1 - s) * square[m] + s * square[m + 1];
    }
  }
}

/// Off-diagonal weights w_ij (row i: the equation of interior vertex i), as triplets (i, j, w_ij).
Triplets tutte_weights(const IndexedMesh& mesh, const Connectivity& topology, TutteWeight weight) {
  Triplets w;
  if (weight == TutteWeight::mean_value) {
    w.reserve(6 * mesh.face_count());
    for (std::size_t f = 0; f < mesh.face_count(); ++f) {
      const std::array<Index, 3> v = mesh.triangle(f);
      for (int k = 0; k < 3; ++k) {
        const Index i = v[k], j = v[(k + 1) % 3], l = v[(k + 2) % 3];
        const Vec3 a = mesh.positions[j] - mesh.positions[i], b = mesh.positions[l] - mesh.positions[i];
        const double la = a.norm(), lb = b.norm();
        // tan(γ/2) = sin γ / (1 + cos γ) = |a×b| / (|a||b| + a·b): no cancellation for small angles.
        const double tan_half = a.cross(b).norm() / (la * lb + a.dot(b));
        w.emplace_back(i, j, tan_half / la);
        w.emplace_back(i, l, tan_half / lb);
      }
    }
    return w;
  }
  const LaplacianWeight laplacian = weight == TutteWeight::uniform ? LaplacianWeight::uniform : LaplacianWeight::cotangent;
  const std::vector<double> edge_w = edge_weights(mesh, topology, laplacian);
  w.reserve(2 * topology.edge_count());
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const Index h = topology.edge_halfedge(e);
    // edge_weights gives ½(cot α + cot β); the factor does not change the solution.
    w.emplace_back(topology.source(h), topology.target(h), edge_w[e]);
    w.emplace_back(topology.target(h), topology.source(h), edge_w[e]);
  }
  return w;
}

template <typename Solver>
Eigen::MatrixX2d solve_system(const SparseMatrix& a, const Eigen::MatrixX2d& b, const char* what) {
  Solver solver;
  solver.compute(a);
  if (solver.info() != Eigen::Success) {
    throw TopologyError(fmt::format("parameterize: the {} system could not be factorized", what));
  }
  Eigen::MatrixX2d x = solver.solve(b);
  if (solver.info() != Eigen::Success || !x.allFinite()) {
    throw TopologyError(fmt::format("parameterize: the {} system could not be solved", what));
  }
  return x;
}

std::vector<Vec2> tutte_uvs(const IndexedMesh& mesh, const Connectivity& topology, const detail::DiskTopology& disk,
                            const ParameterizationSettings& settings) {
  std::vector<Vec2> uvs(mesh.vertex_count(), Vec2::Zero());
  if (settings.boundary == BoundaryShape::square) {
    place_on_square(mesh, disk, uvs);
  } else {
    place_on_circle(mesh, disk.boundary, uvs);
  }
  std::vector<Index> unknown(mesh.vertex_count(), kInvalidIndex);
  Index n = 0;
  for (Index v = 0; v < mesh.vertex_count(); ++v) {
    if (disk.referenced[v] && !disk.on_boundary[v]) unknown[v] = n++;
  }
  if (n == 0) return uvs;
  // Row i: Σ_j w_ij u_i − Σ_{j interior} w_ij u_j = Σ_{j boundary} w_ij u_j.
  Triplets a;
  Eigen::MatrixX2d b = Eigen::MatrixX2d::Zero(n, 2);
  for (const auto& t : tutte_weights(mesh, topology, settings.weight)) {
    const Index i = unknown[static_cast<Index>(t.row())];
    if (i == kInvalidIndex) continue;
    const Index j = static_cast<Index>(t.col());
    a.emplace_back(i, i, t.value());
    if (unknown[j] == kInvalidIndex) {
      b.row(i) += t.value() * uvs[j].transpose();
    } else {
      a.emplace_back(i, unknown[j], -t.value());
    }
  }
  SparseMatrix matrix(n, n);
  matrix.setFromTriplets(a.begin(), a.end());
  const Eigen::MatrixX2d x =
      settings.weight == TutteWeight::mean_value
          ? solve_system<Eigen::SparseLU<SparseMatrix>>(matrix, b, "mean-value Tutte")
          : solve_system<Eigen::SimplicialLDLT<SparseMatrix>>(matrix, b, "Tutte");
  for (Index v = 0; v < mesh.vertex_count(); ++v) {
    if (unknown[v] != kInvalidIndex) uvs[v] = x.row(unknown[v]).transpose();
  }
  return uvs;
}

/// The two boundary vertices farthest apart: exact up to 4096 boundary vertices, else the double sweep (the
/// farthest from the farthest of the first, twice), which is within a few percent of the diameter.
std::array<Index, 2> farthest_boundary_pair(const IndexedMesh& mesh, const std::vector<Index>& loop) {
  const auto dist2 = [&](Index a, Index b) { return (mesh.positions[a] - mesh.positions[b]).squaredNorm(); };
  std::array<Index, 2> best = {loop[0], loop[1]};
  if (loop.size() <= 4096) {
    for (std::size_t i = 0; i < loop.size(); ++i) {
      for (std::size_t j = i + 1; j < loop.size(); ++j) {
        if (dist2(loop[i], loop[j]) > dist2(best[0], best[1])) best = {loop[i], loop[j]};
      }
    }
    return best;
  }
  Index from = loop[0];
  for (int sweep = 0; sweep < 3; ++sweep) {
    Index far = from;
    for (Index v : loop) far = dist2(from, v) > dist2(from, far) ? v : far;
    if (dist2(from, far) > dist2(best[0], best[1])) best = {from, far};
    from = far;
  }
  return best;
}

/// Scales and translates the referenced UVs into [0, 1]², keeping their shape.
void fit_unit_square(const detail::DiskTopology& disk, std::vector<Vec2>& uvs) {
  Vec2 lo = Vec2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t v = 0; v < uvs.size(); ++v) {
    if (!disk.referenced[v]) continue;
    lo = lo.cwiseMin(uvs[v]);
    hi = hi.cwiseMax(uvs[v]);
  }
  const double extent = (hi - lo).maxCoeff();
  for (std::size_t v = 0; v < uvs.size(); ++v) {
    uvs[v] = disk.referenced[v] ? Vec2((uvs[v] - lo) / extent) : Vec2::Zero();
  }
}

}  // namespace

namespace detail {

std::vector<Vec2> lscm_uvs(const IndexedMesh& mesh, const DiskTopology& disk, std::array<Index, 2>& pinned) {
  pinned = farthest_boundary_pair(mesh, disk.boundary);
  std::vector<Vec2> uvs(mesh.vertex_count(), Vec2::Zero());
  uvs[pinned[1]] = Vec2((mesh.positions[pinned[1]] - mesh.positions[pinned[0]]).norm(), 0);
  std::vector<Index> unknown(mesh.vertex_count(), kInvalidIndex);
  Index n = 0;
  for (Index v = 0; v < mesh.vertex_count(); ++v) {
    if (disk.referenced[v] && v != pinned[0] && v != pinned[1]) unknown[v] = n++;
  }
  // Each triangle gives two rows r = (R∇u − ∇v)·√A_T; with e_k the edge opposite corner k (counter-clockwise in the
  // flattened frame), 2A·∇f = Σ_k f_k·rot90(e_k), so r = −Σ_k (e_k u_k + rot90(e_k) v_k) / (2√A_T).
  // Pinned values move to the right-hand side b.
  Triplets a;
  a.reserve(12 * mesh.face_count());
  Eigen::VectorXd b = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(2 * mesh.face_count()));
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const std::array<Index, 3> v = mesh.triangle(f);
    const std::array<Vec2, 3> x = flatten_triangle(mesh.positions[v[0]], mesh.positions[v[1]], mesh.positions[v[2]]);
    const double scale = 1.0 / std::sqrt(2.0 * x[1].x() * x[2].y());  // 1 / (2√A), A = ½·l1·py
    const auto row_x = static_cast<Eigen::Index>(2 * f), row_y = row_x + 1;
    for (int k = 0; k < 3; ++k) {
      const Vec2 e = scale * (x[(k + 2) % 3] - x[(k + 1) % 3]);
      // row x: e_x u − e_y v;  row y: e_y u + e_x v
      const Index var = unknown[v[k]];
      if (var == kInvalidIndex) {
        const Vec2& p = uvs[v[k]];
        b(row_x) -= e.x() * p.x() - e.y() * p.y();
        b(row_y) -= e.y() * p.x() + e.x() * p.y();
        continue;
      }
      a.emplace_back(row_x, 2 * var, e.x());
      a.emplace_back(row_x, 2 * var + 1, -e.y());
      a.emplace_back(row_y, 2 * var, e.y());
      a.emplace_back(row_y, 2 * var + 1, e.x());
    }
  }
  SparseMatrix matrix(static_cast<Eigen::Index>(2 * mesh.face_count()), 2 * static_cast<Eigen::Index>(n));
  matrix.setFromTriplets(a.begin(), a.end());
  const SparseMatrix normal = matrix.transpose() * matrix;
  Eigen::SimplicialLDLT<SparseMatrix> solver(normal);
  if (solver.info() != Eigen::Success) throw TopologyError("parameterize: the LSCM system could not be factorized");
  const Eigen::VectorXd solution = solver.solve(matrix.transpose() * b);
  if (solver.info() != Eigen::Success || !solution.allFinite()) {
    throw TopologyError("parameterize: the LSCM system could not be solved");
  }
  for (Index v = 0; v < mesh.vertex_count(); ++v) {
    if (unknown[v] != kInvalidIndex) uvs[v] = Vec2(solution(2 * unknown[v]), solution(2 * unknown[v] + 1));
  }
  return uvs;
}

}  // namespace detail

ParameterizationResult parameterize(IndexedMesh& mesh, const ParameterizationSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  validate_settings(mesh, settings);
  check_no_degenerate_triangles(mesh);
  const Connectivity topology(mesh);
  const detail::DiskTopology disk = check_disk(mesh, topology);

  ParameterizationResult result;
  result.vertices = disk.referenced_count;
  result.faces = mesh.face_count();
  result.boundary_vertices = disk.boundary.size();
  std::vector<Vec2> uvs;
  if (settings.method == ParameterizationMethod::tutte) {
    uvs = tutte_uvs(mesh, topology, disk, settings);
  } else {
    uvs = detail::lscm_uvs(mesh, disk, result.pinned);
    if (settings.method == ParameterizationMethod::arap) {
      const detail::ArapOutcome arap = detail::arap_refine(mesh, disk, result.pinned[0], settings, uvs);
      result.iterations = arap.iterations;
      result.arap_energy = arap.energy;
    }
    fit_unit_square(disk, uvs);
  }
  result.distortion = measure_distortion(mesh, uvs);
  mesh.uvs = std::move(uvs);
  mesh.corner_uvs = {};
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace meshlod::geometry
