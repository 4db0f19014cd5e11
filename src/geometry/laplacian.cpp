#include "meshlod/geometry/laplacian.hpp"

#include <algorithm>

#include "meshlod/core/error.hpp"

namespace meshlod::geometry {

double cotangent(const Vec3& at, const Vec3& a, const Vec3& b) {
  const Vec3 u = a - at, v = b - at;
  const double sine = u.cross(v).norm();
  const double floor = 1e-12 * u.norm() * v.norm();
  return u.dot(v) / std::max(sine, floor > 0 ? floor : 1e-300);
}

void edge_weights(const IndexedMesh& mesh, const Connectivity& topology, LaplacianWeight weight, bool clamp_negative,
                  std::vector<double>& w) {
  if (topology.face_count() != mesh.face_count()) throw InvalidInput("edge_weights: connectivity of another mesh");
  w.assign(topology.edge_count(), weight == LaplacianWeight::uniform ? 1.0 : 0.0);
  if (weight == LaplacianWeight::uniform) return;
  for (Index h = 0; h < topology.halfedge_count(); ++h) {
    // The angle opposite half-edge h sits at the third corner of its face.
    const Vec3& c = mesh.positions[topology.source(Connectivity::prev(h))];
    w[topology.edge(h)] += 0.5 * cotangent(c, mesh.positions[topology.source(h)], mesh.positions[topology.target(h)]);
  }
  if (clamp_negative) {
    for (double& x : w) x = std::max(x, 0.0);
  }
}

std::vector<double> edge_weights(const IndexedMesh& mesh, const Connectivity& topology, LaplacianWeight weight,
                                 bool clamp_negative) {
  std::vector<double> w;
  edge_weights(mesh, topology, weight, clamp_negative, w);
  return w;
}

Eigen::SparseMatrix<double> laplacian_matrix(const IndexedMesh& mesh, const Connectivity& topology,
                                             LaplacianWeight weight, bool clamp_negative) {
  const std::vector<double> w = edge_weights(mesh, topology, weight, clamp_negative);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(4 * w.size());
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const Index h = topology.edge_halfedge(e);
    const Index i = topology.source(h), j = topology.target(h);
    triplets.emplace_back(i, j, w[e]);
    triplets.emplace_back(j, i, w[e]);
    triplets.emplace_back(i, i, -w[e]);
    triplets.emplace_back(j, j, -w[e]);
  }
  const auto n = static_cast<Eigen::Index>(mesh.vertex_count());
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(triplets.begin(), triplets.end());
  return L;
}

}  // namespace meshlod::geometry
