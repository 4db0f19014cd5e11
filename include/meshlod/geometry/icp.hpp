#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

/// Rigid registration by the iterative closest point method (Besl & McKay 1992; Chen & Medioni 1992).
///
///   T ← initial
///   repeat
///     pair every moving vertex T·p with its nearest fixed vertex q (kd-tree)
///     reject pairs: q on the fixed mesh's boundary (the moving part may overhang it, Turk & Levoy 1994), then
///                   |T·p − q| > rejection_factor × median pair distance, or > max_distance
///     point-to-point:  ΔT = argmin Σ |ΔT·(T·p) − q|²          SVD of the cross-covariance (Kabsch 1976, Horn 1987)
///     point-to-plane:  ΔT = argmin Σ ((ΔT·(T·p) − q)·n_q)²    linearized rotation, a 6×6 solve (Low 2004)
///     T ← ΔT·T
///   until ΔT rotates by less than `tolerance` radians and moves by less than tolerance × the fixed diagonal
///
/// Point-to-plane lets the surfaces slide along each other and converges in far fewer iterations when the meshes
/// sample the same surface differently; point-to-point needs no normals.
namespace meshlod::geometry {

enum class IcpMetric { point_to_point, point_to_plane };

struct IcpSettings {
  IcpMetric metric = IcpMetric::point_to_plane;
  int max_iterations = 100;  ///< ≥ 1
  double tolerance = 1e-9;   ///< > 0; see the stop rule above
  /// Pairs farther apart than this multiple of the median pair distance are outliers; 0 keeps them all.
  double rejection_factor = 3.0;
  /// Pairs farther apart than this (relative to the fixed mesh's bounding-box diagonal) are outliers; 0: no limit.
  double max_distance = 0;
  /// Reject pairs whose fixed vertex lies on the fixed mesh's boundary (needs faces on the fixed mesh).
  bool reject_boundary = true;
  /// Start transform (moving → fixed).
  Eigen::Isometry3d initial = Eigen::Isometry3d::Identity();
};

/// One iteration's pairing, before its update.
struct IcpIteration {
  double rms = 0;           ///< RMS distance of the inlier pairs, mesh units
  std::size_t inliers = 0;
};

enum class IcpStop {
  converged,       ///< the update fell below the tolerance
  max_iterations,  ///< max_iterations reached first
  too_few_pairs,   ///< fewer than 3 (point-to-point) or 6 (point-to-plane) inliers, or a degenerate configuration
};

struct IcpResult {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  ///< maps moving onto fixed
  int iterations = 0;
  IcpStop stop = IcpStop::max_iterations;
  double rms = 0;          ///< RMS point-to-point distance of the final inlier pairs, mesh units
  double plane_rms = 0;    ///< point-to-plane only: RMS point-to-plane distance of the same pairs (else 0)
  std::size_t points = 0;  ///< moving vertices used
  std::size_t inliers = 0; ///< final pairs kept
  std::vector<IcpIteration> history;
  double seconds = 0;
};

/// The rigid transform minimizing Σ |R·from_i + t − to_i|² (the SVD solution, with the reflection case turned into
/// the best rotation). Throws InvalidInput for sizes that differ or fewer than 3 points. O(n).
[[nodiscard]] Eigen::Isometry3d best_rigid_transform(std::span<const Vec3> from, std::span<const Vec3> to);

/// Registers `moving` onto `fixed`. Uses every vertex of `moving` (its faces are ignored, so a point cloud works)
/// and every vertex of `fixed`; point-to-plane uses the fixed mesh's area-weighted vertex normals, or its stored
/// normals when it has no faces. Throws InvalidInput for an empty mesh, point-to-plane on a fixed mesh without faces
/// or normals, or settings out of range. The outcome (converged or not) is in the result, never an exception.
/// Complexity: O(n log m) per iteration for n moving and m fixed vertices, parallel over the moving vertices; the
/// result does not depend on the thread count.
[[nodiscard]] IcpResult icp(const IndexedMesh& moving, const IndexedMesh& fixed, const IcpSettings& settings = {});

}  // namespace meshlod::geometry
