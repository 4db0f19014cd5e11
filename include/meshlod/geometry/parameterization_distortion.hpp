#pragma once

#include <cstddef>
#include <span>

#include "meshlod/core/indexed_mesh.hpp"

/// Distortion of a parameterization (a map from a triangle mesh to the plane), measured per triangle from the
/// Jacobian J of the linear map from the triangle (in an orthonormal frame of its plane) to its UV triangle, with
/// singular values σ1 ≥ σ2:
///
///   angle      |θ_uv − θ_3d| per corner                                         0 iff every angle is kept
///   area       |log(σ1·σ2)| per triangle                                       0 iff every area is kept
///   conformal  ½(σ1 − σ2)²      (the energy LSCM minimizes, Lévy et al. 2002)   0 iff conformal
///   mips       σ1/σ2 + σ2/σ1    (Hormann & Greiner 2000)                         2 iff conformal
///   arap       (σ1 − 1)² + (σ2 − 1)²   (Liu et al. 2008)                         0 iff isometric
///
/// The UVs are first scaled uniformly so that the total UV area equals the surface area: a parameterization's scale
/// is arbitrary (texture space is [0,1]²), so the figures measure its shape only and compare across methods and
/// libraries. Means are area-weighted over triangles (angle: a plain mean over corners).
namespace meshlod::geometry {

struct ParameterizationDistortion {
  double angle_mean = 0;  ///< radians
  double angle_max = 0;   ///< radians
  double area_mean = 0;   ///< |log(area ratio)|, area-weighted
  double area_max = 0;
  double conformal_energy = 0;  ///< area-weighted mean of ½(σ1 − σ2)², after the area normalization
  double mips_energy = 0;       ///< area-weighted mean over triangles with σ2 > 0
  double arap_energy = 0;       ///< area-weighted mean of (σ1 − 1)² + (σ2 − 1)²
  /// UV triangles whose orientation is opposite to the majority's or whose UV area is zero: the map is not
  /// bijective there.
  std::size_t flipped_triangles = 0;
};

/// Measures the distortion of `uvs` (one per vertex) over the triangles of `mesh`.
/// Throws InvalidInput for a polygon mesh, a size mismatch, a zero-area surface or a zero-area UV image.
/// Triangles of zero 3D area are skipped. O(F).
[[nodiscard]] ParameterizationDistortion measure_distortion(const IndexedMesh& mesh, std::span<const Vec2> uvs);

}  // namespace meshlod::geometry
