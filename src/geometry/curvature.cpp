// Discrete curvatures. The Gaussian curvature uses the angle defect with the boundary turning angle, so that the
// discrete Gauss–Bonnet theorem holds exactly (Σ K + Σ k_g = 2πχ is an identity of the angle sums); the pointwise
// values divide by Meyer et al.'s mixed Voronoi areas (2003, section 3.3). Principal curvatures fit a quadric to the
// k-ring over the tangent plane and take the shape operator of that graph (Goldfeather & Interrante 2004 use the
// same fit; the linear terms absorb the error of the estimated normal).
#include "meshlod/geometry/curvature.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "meshlod/geometry/laplacian.hpp"

namespace meshlod::geometry {
namespace {

void require_triangles(const IndexedMesh& mesh, const char* what) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput(fmt::format("{}: needs a triangle mesh", what));
}

void require_topology(const IndexedMesh& mesh, const Connectivity& topology, const char* what) {
  if (topology.face_count() != mesh.face_count() || topology.vertex_count() != mesh.vertex_count()) {
    throw InvalidInput(fmt::format("{}: the connectivity was built from another mesh", what));
  }
}

/// Vertex adjacency (all neighbours over all fans) in compressed rows, built from the edges.
struct Adjacency {
  std::vector<Index> offsets, neighbours;
};

Adjacency build_adjacency(const Connectivity& topology) {
  Adjacency a;
  a.offsets.assign(topology.vertex_count() + 1, 0);
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const Index h = topology.edge_halfedge(e);
    ++a.offsets[topology.source(h) + 1];
    ++a.offsets[topology.target(h) + 1];
  }
  for (std::size_t v = 0; v < topology.vertex_count(); ++v) a.offsets[v + 1] += a.offsets[v];
  a.neighbours.resize(a.offsets.back());
  std::vector<Index> cursor(a.offsets.begin(), a.offsets.end() - 1);
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const Index h = topology.edge_halfedge(e);
    const Index s = topology.source(h), t = topology.target(h);
    a.neighbours[cursor[s]++] = t;
    a.neighbours[cursor[t]++] = s;
  }
  return a;
}

}  // namespace

std::vector<double> vertex_areas(const IndexedMesh& mesh, VertexArea kind) {
  require_triangles(mesh, "vertex_areas");
  std::vector<double> area(mesh.vertex_count(), 0.0);
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    const Vec3 p[3] = {mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]};
    const double a = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    if (kind == VertexArea::barycentric) {
      for (Index v : t) area[v] += a / 3.0;
      continue;
    }
    // Mixed area: the Voronoi part for non-obtuse triangles, else half the triangle to the obtuse corner and a
    // quarter to each other corner.
    int obtuse = -1;
    for (int k = 0; k < 3; ++k) {
      if ((p[(k + 1) % 3] - p[k]).dot(p[(k + 2) % 3] - p[k]) < 0) obtuse = k;
    }
    if (obtuse >= 0) {
      for (int k = 0; k < 3; ++k) area[t[k]] += k == obtuse ? a / 2 : a / 4;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      // Corner k: ⅛ (|x_k − x_{k+1}|² cot(angle at k+2) + |x_k − x_{k+2}|² cot(angle at k+1)).
      const Vec3 &x = p[k], &y = p[(k + 1) % 3], &z = p[(k + 2) % 3];
      area[t[k]] += ((x - y).squaredNorm() * cotangent(z, x, y) + (x - z).squaredNorm() * cotangent(y, x, z)) / 8;
    }
  }
  return area;
}

GaussianCurvature gaussian_curvature(const IndexedMesh& mesh, const Connectivity& topology, VertexArea area_kind) {
  require_triangles(mesh, "gaussian_curvature");
  require_topology(mesh, topology, "gaussian_curvature");
  const std::size_t nv = mesh.vertex_count();
  std::vector<double> angle_sum(nv, 0.0);
  std::vector<bool> used(nv, false);
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (int k = 0; k < 3; ++k) {
      angle_sum[t[k]] +=
          corner_angle(mesh.positions[t[k]], mesh.positions[t[(k + 1) % 3]], mesh.positions[t[(k + 2) % 3]]);
      used[t[k]] = true;
    }
  }
  GaussianCurvature result;
  result.angle_defect.assign(nv, 0.0);
  result.geodesic_curvature.assign(nv, 0.0);
  result.pointwise.assign(nv, 0.0);
  const std::vector<double> area = vertex_areas(mesh, area_kind);
  constexpr double kPi = std::numbers::pi;
  for (Index v = 0; v < nv; ++v) {
    if (!used[v]) continue;
    if (topology.is_boundary_vertex(v)) {
      result.geodesic_curvature[v] = kPi - angle_sum[v];
      result.total_geodesic_curvature += result.geodesic_curvature[v];
    } else {
      result.angle_defect[v] = 2 * kPi - angle_sum[v];
      result.total_angle_defect += result.angle_defect[v];
      if (area[v] > 0) result.pointwise[v] = result.angle_defect[v] / area[v];
    }
  }
  return result;
}

std::vector<double> dihedral_angles(const IndexedMesh& mesh, const Connectivity& topology) {
  require_topology(mesh, topology, "dihedral_angles");
  const std::vector<Vec3> normals = face_normals(mesh);
  std::vector<double> angle(topology.edge_count(), 0.0);
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const Index h = topology.edge_halfedge(e), o = topology.opposite(h);
    if (o == kInvalidIndex) continue;
    const Vec3& nf = normals[Connectivity::face(h)];
    const Vec3& ng = normals[Connectivity::face(o)];
    const Vec3 axis = mesh.positions[topology.target(h)] - mesh.positions[topology.source(h)];
    const Vec3 cross = nf.cross(ng);
    const double magnitude = std::atan2(cross.norm(), nf.dot(ng));
    angle[e] = cross.dot(axis) >= 0 ? magnitude : -magnitude;
  }
  return angle;
}

MeanCurvature mean_curvature(const IndexedMesh& mesh, const Connectivity& topology, MeanCurvatureMethod method,
                             VertexArea area_kind) {
  require_triangles(mesh, "mean_curvature");
  require_topology(mesh, topology, "mean_curvature");
  const std::size_t nv = mesh.vertex_count();
  const std::vector<double> area = vertex_areas(mesh, area_kind);
  MeanCurvature result;
  result.integral.assign(nv, 0.0);
  result.pointwise.assign(nv, 0.0);
  if (method == MeanCurvatureMethod::edges) {
    const std::vector<double> beta = dihedral_angles(mesh, topology);
    for (Index e = 0; e < topology.edge_count(); ++e) {
      const Index h = topology.edge_halfedge(e);
      const Index s = topology.source(h), t = topology.target(h);
      const double contribution = 0.25 * (mesh.positions[t] - mesh.positions[s]).norm() * beta[e];
      result.integral[s] += contribution;
      result.integral[t] += contribution;
    }
    for (Index v = 0; v < nv; ++v) {
      if (area[v] > 0) result.pointwise[v] = result.integral[v] / area[v];
    }
    return result;
  }
  // Σ_j w_ij (x_i − x_j) with w = ½(cot α + cot β) is 2·A·H·n (Meyer et al., eq. 8 with the ½ folded into w).
  const std::vector<double> w = edge_weights(mesh, topology, LaplacianWeight::cotangent);
  std::vector<Vec3> sum(nv, Vec3::Zero());
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const Index h = topology.edge_halfedge(e);
    const Index s = topology.source(h), t = topology.target(h);
    const Vec3 d = w[e] * (mesh.positions[s] - mesh.positions[t]);
    sum[s] += d;
    sum[t] -= d;
  }
  const std::vector<Vec3> normals = vertex_normals(mesh, NormalWeight::angle);
  result.vector.assign(nv, Vec3::Zero());
  for (Index v = 0; v < nv; ++v) {
    if (area[v] <= 0 || topology.is_boundary_vertex(v)) continue;
    result.vector[v] = sum[v] / (2 * area[v]);
    const double h = result.vector[v].norm();
    result.pointwise[v] = result.vector[v].dot(normals[v]) >= 0 ? h : -h;
    result.integral[v] = result.pointwise[v] * area[v];
  }
  return result;
}

PrincipalCurvatures principal_curvatures(const IndexedMesh& mesh, const Connectivity& topology,
                                         const PrincipalCurvatureSettings& settings) {
  require_triangles(mesh, "principal_curvatures");
  require_topology(mesh, topology, "principal_curvatures");
  if (settings.rings < 1 || settings.rings > 8) {
    throw InvalidInput(fmt::format("principal_curvatures: rings = {} is outside [1, 8]", settings.rings));
  }
  const std::size_t nv = mesh.vertex_count();
  PrincipalCurvatures result;
  result.k1.assign(nv, 0.0);
  result.k2.assign(nv, 0.0);
  result.d1.assign(nv, Vec3::Zero());
  result.d2.assign(nv, Vec3::Zero());
  result.normal = vertex_normals(mesh, settings.normal_weight);
  const Adjacency adjacency = build_adjacency(topology);

  std::vector<Index> stamp(nv, kInvalidIndex);
  std::vector<Index> ring;
  Eigen::Matrix<double, Eigen::Dynamic, 5> A;
  Eigen::VectorXd b;
  for (Index v = 0; v < nv; ++v) {
    const Vec3 n = result.normal[v];
    if (n.isZero()) continue;
    // Breadth-first k-ring, growing past settings.rings until 5 points (or the component is exhausted).
    ring.assign(1, v);
    stamp[v] = v;
    std::size_t level_begin = 0;
    for (int level = 0; level < 8; ++level) {
      if (level >= settings.rings && ring.size() >= 6) break;
      const std::size_t level_end = ring.size();
      for (std::size_t i = level_begin; i < level_end; ++i) {
        const Index u = ring[i];
        for (Index k = adjacency.offsets[u]; k < adjacency.offsets[u + 1]; ++k) {
          const Index w = adjacency.neighbours[k];
          if (stamp[w] != v) {
            stamp[w] = v;
            ring.push_back(w);
          }
        }
      }
      if (ring.size() == level_end) break;
      level_begin = level_end;
    }
    const std::size_t m = ring.size() - 1;
    if (m < 3) continue;

    // Tangent frame (t1, t2, n).
    const Vec3 t1 = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
    const Vec3 t2 = n.cross(t1);
    const bool with_linear = m >= 5;
    const int unknowns = with_linear ? 5 : 3;
    A.resize(static_cast<Eigen::Index>(m), 5);
    b.resize(static_cast<Eigen::Index>(m));
    for (std::size_t i = 0; i < m; ++i) {
      const Vec3 d = mesh.positions[ring[i + 1]] - mesh.positions[v];
      const double x = d.dot(t1), y = d.dot(t2);
      A.row(static_cast<Eigen::Index>(i)) << x * x, x * y, y * y, x, y;
      b(static_cast<Eigen::Index>(i)) = d.dot(n);
    }
    // A neighbourhood collapsed onto the normal line gives no fit. Column pivoting keeps the solve stable whatever
    // the mesh's units.
    if (!(A.leftCols(3).cwiseAbs().maxCoeff() > 0)) continue;
    const Eigen::VectorXd coefficients = A.leftCols(unknowns).colPivHouseholderQr().solve(b);
    const double fxx = 2 * coefficients(0), fxy = coefficients(1), fyy = 2 * coefficients(2);
    const double fx = with_linear ? coefficients(3) : 0.0, fy = with_linear ? coefficients(4) : 0.0;
    const double root = std::sqrt(1 + fx * fx + fy * fy);
    Eigen::Matrix2d first, second;
    first << 1 + fx * fx, fx * fy, fx * fy, 1 + fy * fy;
    second << fxx / root, fxy / root, fxy / root, fyy / root;
    // II v = λ I v; the surface bends away from the outward normal on convex parts, so κ = −λ.
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix2d> solver(second, first);
    if (solver.info() != Eigen::Success) continue;
    const Eigen::Vector2d lambda = solver.eigenvalues();  // ascending: −λ0 is the larger curvature
    const Vec3 ex = t1 + fx * n, ey = t2 + fy * n;
    auto direction = [&](int k) {
      const Eigen::Vector2d c = solver.eigenvectors().col(k);
      return Vec3((c(0) * ex + c(1) * ey).normalized());
    };
    result.k1[v] = -lambda(0);
    result.k2[v] = -lambda(1);
    result.d1[v] = direction(0);
    result.d2[v] = direction(1);
  }
  return result;
}

std::vector<double> absolute_curvature(const PrincipalCurvatures& curvatures) {
  std::vector<double> result(curvatures.k1.size());
  for (std::size_t v = 0; v < result.size(); ++v) result[v] = std::abs(curvatures.k1[v]) + std::abs(curvatures.k2[v]);
  return result;
}

}  // namespace meshlod::geometry
