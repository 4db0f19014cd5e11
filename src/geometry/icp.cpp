#include "meshlod/geometry/icp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/geometry/kd_tree.hpp"
#include "meshlod/geometry/normals.hpp"

namespace meshlod::geometry {
namespace {

void validate(const IndexedMesh& moving, const IndexedMesh& fixed, const IcpSettings& s) {
  if (moving.vertex_count() == 0) throw InvalidInput("icp: the moving mesh has no vertices");
  if (fixed.vertex_count() == 0) throw InvalidInput("icp: the fixed mesh has no vertices");
  if (s.max_iterations < 1) throw InvalidInput(fmt::format("icp: max_iterations = {} < 1", s.max_iterations));
  if (!(s.tolerance > 0)) throw InvalidInput(fmt::format("icp: tolerance = {} must be positive", s.tolerance));
  if (!(s.rejection_factor >= 0)) {
    throw InvalidInput(fmt::format("icp: rejection_factor = {} must be ≥ 0", s.rejection_factor));
  }
  if (!(s.max_distance >= 0)) throw InvalidInput(fmt::format("icp: max_distance = {} must be ≥ 0", s.max_distance));
  if (!s.initial.matrix().allFinite()) throw InvalidInput("icp: the initial transform is not finite");
  for (std::size_t v = 0; v < moving.vertex_count(); ++v) {
    if (!moving.positions[v].allFinite()) throw InvalidInput(fmt::format("icp: moving vertex {} is not finite", v));
  }
}

/// What the fixed side of every pairing needs: the search tree, the normals and which vertices are on a boundary.
struct FixedSurface {
  std::span<const Vec3> positions;
  KdTree tree;
  std::vector<Vec3> normals;     ///< empty for point-to-point
  std::vector<bool> on_boundary; ///< empty when boundary rejection is off or the mesh has no faces
  double diagonal = 0;
};

FixedSurface prepare_fixed(const IndexedMesh& fixed, const IcpSettings& settings) {
  FixedSurface surface{fixed.positions, KdTree(fixed.positions), {}, {}, fixed.bounding_box().diagonal()};
  IndexedMesh storage;
  const bool has_faces = fixed.face_count() > 0;
  const IndexedMesh& triangles = has_faces ? as_triangle_mesh(fixed, storage) : fixed;
  if (settings.metric == IcpMetric::point_to_plane) {
    if (has_faces) {
      surface.normals = vertex_normals(triangles, NormalWeight::area);
    } else if (fixed.normals.size() == fixed.vertex_count()) {
      surface.normals = fixed.normals;
      for (Vec3& n : surface.normals) n.normalize();
    } else {
      throw InvalidInput("icp: point-to-plane needs normals: the fixed mesh has neither faces nor vertex normals");
    }
  }
  if (settings.reject_boundary && has_faces) {
    const Connectivity topology(triangles);
    surface.on_boundary.resize(fixed.vertex_count());
    for (Index v = 0; v < fixed.vertex_count(); ++v) surface.on_boundary[v] = topology.is_boundary_vertex(v);
  }
  return surface;
}

struct Pairs {
  std::vector<Vec3> from, to, normals;
  double rms = 0, plane_rms = 0;
};

/// Pairs the moving vertices under `transform` with their nearest fixed vertices and rejects the outliers.
Pairs pair_points(const std::vector<Vec3>& moving, const Eigen::Isometry3d& transform, const FixedSurface& fixed,
                  const IcpSettings& settings) {
  const std::size_t n = moving.size();
  std::vector<Vec3> placed(n);
  std::vector<KdTree::Neighbour> nearest(n);
  const double max_distance = settings.max_distance > 0 ? settings.max_distance * fixed.diagonal
                                                        : std::numeric_limits<double>::infinity();
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    placed[i] = transform * moving[i];
    nearest[i] = fixed.tree.nearest(placed[i], max_distance * max_distance);
  });
  std::vector<double> distances;
  distances.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Index q = nearest[i].index;
    const bool keep = q != kInvalidIndex && (fixed.on_boundary.empty() || !fixed.on_boundary[q]);
    if (!keep) nearest[i].index = kInvalidIndex;
    if (keep) distances.push_back(nearest[i].distance_squared);
  }
  double limit = std::numeric_limits<double>::infinity();
  if (settings.rejection_factor > 0 && !distances.empty()) {
    auto mid = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2);
    std::nth_element(distances.begin(), mid, distances.end());
    // A floor keeps the exact pairs of an aligned, noise-free configuration (median ≈ 0) from being rejected.
    limit = std::max(settings.rejection_factor * std::sqrt(*mid), 1e-9 * fixed.diagonal);
  }
  Pairs pairs;
  double sum = 0, plane_sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Index q = nearest[i].index;
    if (q == kInvalidIndex || std::sqrt(nearest[i].distance_squared) > limit) continue;
    pairs.from.push_back(placed[i]);
    pairs.to.push_back(fixed.positions[q]);
    sum += nearest[i].distance_squared;
    if (!fixed.normals.empty()) {
      pairs.normals.push_back(fixed.normals[q]);
      const double d = (placed[i] - pairs.to.back()).dot(fixed.normals[q]);
      plane_sum += d * d;
    }
  }
  const auto count = static_cast<double>(pairs.from.size());
  pairs.rms = count > 0 ? std::sqrt(sum / count) : 0.0;
  pairs.plane_rms = count > 0 ? std::sqrt(plane_sum / count) : 0.0;
  return pairs;
}

/// The linearized point-to-plane update (Low 2004) in coordinates centred on the moving points and scaled to unit
/// RMS radius, so the rotation and translation columns are balanced. Directions the pairs do not constrain (a
/// plane sliding on itself) are left unchanged by a pseudo-inverse.
std::optional<Eigen::Isometry3d> point_to_plane_step(const Pairs& pairs) {
  const std::size_t n = pairs.from.size();
  Vec3 centre = Vec3::Zero();
  for (const Vec3& p : pairs.from) centre += p;
  centre /= static_cast<double>(n);
  double radius2 = 0;
  for (const Vec3& p : pairs.from) radius2 += (p - centre).squaredNorm();
  const double scale = std::sqrt(radius2 / static_cast<double>(n));
  if (!(scale > 0)) return std::nullopt;
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p = (pairs.from[i] - centre) / scale, q = (pairs.to[i] - centre) / scale;
    const Vec3& normal = pairs.normals[i];
    Eigen::Matrix<double, 6, 1> row;
    row << p.cross(normal), normal;
    ata.selfadjointView<Eigen::Lower>().rankUpdate(row);
    atb += row * (q - p).dot(normal);
  }
  ata = ata.selfadjointView<Eigen::Lower>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eigen(ata);
  const auto& values = eigen.eigenvalues();
  if (!(values(5) > 0)) return std::nullopt;
  Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
  for (int k = 0; k < 6; ++k) {
    if (values(k) > 1e-12 * values(5)) {
      const auto v = eigen.eigenvectors().col(k);
      x += v * (v.dot(atb) / values(k));
    }
  }
  const Vec3 omega = x.head<3>(), t = scale * x.tail<3>();
  const double angle = omega.norm();
  const Eigen::Matrix3d rotation =
      angle > 0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
  // y ↦ R (y − c) + c + t
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.linear() = rotation;
  step.translation() = centre + t - rotation * centre;
  return step;
}

}  // namespace

Eigen::Isometry3d best_rigid_transform(std::span<const Vec3> from, std::span<const Vec3> to) {
  if (from.size() != to.size()) {
    throw InvalidInput(fmt::format("best_rigid_transform: {} and {} points", from.size(), to.size()));
  }
  if (from.size() < 3) throw InvalidInput("best_rigid_transform: needs at least 3 point pairs");
  const auto n = static_cast<double>(from.size());
  Vec3 cf = Vec3::Zero(), ct = Vec3::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) cf += from[i], ct += to[i];
  cf /= n;
  ct /= n;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) covariance += (from[i] - cf) * (to[i] - ct).transpose();
  // covariance = U Σ Vᵀ  →  R = V diag(1, 1, det(V Uᵀ)) Uᵀ: the sign keeps R a rotation when the best orthogonal
  // map would be a reflection (noisy or planar data).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Isometry3d result = Eigen::Isometry3d::Identity();
  result.linear() = svd.matrixV() * d * svd.matrixU().transpose();
  result.translation() = ct - result.linear() * cf;
  return result;
}

IcpResult icp(const IndexedMesh& moving, const IndexedMesh& fixed, const IcpSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  validate(moving, fixed, settings);
  const FixedSurface surface = prepare_fixed(fixed, settings);
  const bool plane = settings.metric == IcpMetric::point_to_plane;
  const std::size_t minimum_pairs = plane ? 6 : 3;

  IcpResult result;
  result.points = moving.vertex_count();
  result.transform = settings.initial;
  Vec3 moving_centre = Vec3::Zero();
  for (const Vec3& p : moving.positions) moving_centre += p;
  moving_centre /= static_cast<double>(moving.vertex_count());

  for (int iteration = 1; iteration <= settings.max_iterations; ++iteration) {
    const Pairs pairs = pair_points(moving.positions, result.transform, surface, settings);
    result.history.push_back({pairs.rms, pairs.from.size()});
    std::optional<Eigen::Isometry3d> step;
    if (pairs.from.size() >= minimum_pairs) {
      step = plane ? point_to_plane_step(pairs) : best_rigid_transform(pairs.from, pairs.to);
    }
    if (!step) {
      result.stop = IcpStop::too_few_pairs;
      break;
    }
    const Vec3 centre = result.transform * moving_centre;
    const double displacement = (*step * centre - centre).norm();
    const double angle = Eigen::AngleAxisd(step->linear()).angle();
    result.transform = *step * result.transform;
    result.iterations = iteration;
    if (angle < settings.tolerance && displacement < settings.tolerance * surface.diagonal) {
      result.stop = IcpStop::converged;
      break;
    }
  }
  const Pairs final_pairs = pair_points(moving.positions, result.transform, surface, settings);
  result.rms = final_pairs.rms;
  result.plane_rms = final_pairs.plane_rms;
  result.inliers = final_pairs.from.size();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace meshlod::geometry
