#include "meshlod/geometry/parameterization_distortion.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "meshlod/core/mesh_measures.hpp"
#include "parameterization_steps.hpp"

namespace meshlod::geometry {
namespace {

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Interior angle at `at` of the 2D triangle (at, a, b), in [0, π].
double angle_at(const Vec2& at, const Vec2& a, const Vec2& b) {
  const Vec2 u = a - at, v = b - at;
  return std::atan2(std::abs(cross2(u, v)), u.dot(v));
}

/// Singular values σ1 ≥ σ2 ≥ 0 of a 2×2 matrix, in closed form: with E = (a+d)/2, F = (a−d)/2, G = (c+b)/2,
/// H = (c−b)/2, σ = √(E²+H²) ± √(F²+G²).
std::array<double, 2> singular_values(const Eigen::Matrix2d& m) {
  const double e = 0.5 * (m(0, 0) + m(1, 1)), f = 0.5 * (m(0, 0) - m(1, 1));
  const double g = 0.5 * (m(1, 0) + m(0, 1)), h = 0.5 * (m(1, 0) - m(0, 1));
  const double q = std::hypot(e, h), r = std::hypot(f, g);
  return {q + r, std::abs(q - r)};
}

}  // namespace

ParameterizationDistortion measure_distortion(const IndexedMesh& mesh, std::span<const Vec2> uvs) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("measure_distortion: needs a triangle mesh");
  if (uvs.size() != mesh.vertex_count()) {
    throw InvalidInput(fmt::format("measure_distortion: {} UVs for {} vertices", uvs.size(), mesh.vertex_count()));
  }
  const std::size_t nf = mesh.face_count();
  double area_3d = 0, signed_area_uv = 0, abs_area_uv = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto [a, b, c] = mesh.triangle(f);
    area_3d += triangle_area(mesh.positions[a], mesh.positions[b], mesh.positions[c]);
    const double s = 0.5 * cross2(uvs[b] - uvs[a], uvs[c] - uvs[a]);
    signed_area_uv += s;
    abs_area_uv += std::abs(s);
  }
  if (!(area_3d > 0)) throw InvalidInput("measure_distortion: the surface has zero area");
  if (!(abs_area_uv > 0)) throw InvalidInput("measure_distortion: the UV image has zero area");
  const double orientation = signed_area_uv < 0 ? -1.0 : 1.0;
  // Linear scale that makes the total UV area equal the surface area.
  const double scale = std::sqrt(area_3d / abs_area_uv);

  ParameterizationDistortion d;
  double weight = 0, mips_weight = 0, angle_sum = 0;
  std::size_t corners = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto [a, b, c] = mesh.triangle(f);
    const double area = triangle_area(mesh.positions[a], mesh.positions[b], mesh.positions[c]);
    if (!(area > 0)) continue;
    const std::array<Vec2, 3> x = detail::flatten_triangle(mesh.positions[a], mesh.positions[b], mesh.positions[c]);
    // Mirror the UVs of a clockwise parameterization so that "flipped" means "against the majority".
    std::array<Vec2, 3> u = {uvs[a], uvs[b], uvs[c]};
    for (Vec2& p : u) p = scale * Vec2(p.x(), orientation * p.y());
    Eigen::Matrix2d dx, du;
    dx << x[1] - x[0], x[2] - x[0];
    du << u[1] - u[0], u[2] - u[0];
    const Eigen::Matrix2d jacobian = du * dx.inverse();
    if (!(jacobian.determinant() > 0)) ++d.flipped_triangles;
    const auto [s1, s2] = singular_values(jacobian);

    for (int k = 0; k < 3; ++k) {
      const double error = std::abs(angle_at(u[k], u[(k + 1) % 3], u[(k + 2) % 3]) -
                                    angle_at(x[k], x[(k + 1) % 3], x[(k + 2) % 3]));
      angle_sum += error;
      d.angle_max = std::max(d.angle_max, error);
      ++corners;
    }
    const double area_error = s1 * s2 > 0 ? std::abs(std::log(s1 * s2)) : std::numeric_limits<double>::infinity();
    if (std::isfinite(area_error)) {
      d.area_mean += area * area_error;
      d.area_max = std::max(d.area_max, area_error);
    }
    d.conformal_energy += area * 0.5 * (s1 - s2) * (s1 - s2);
    d.arap_energy += area * ((s1 - 1) * (s1 - 1) + (s2 - 1) * (s2 - 1));
    if (s2 > 0) {
      d.mips_energy += area * (s1 / s2 + s2 / s1);
      mips_weight += area;
    }
    weight += area;
  }
  d.angle_mean = corners > 0 ? angle_sum / static_cast<double>(corners) : 0.0;
  d.area_mean /= weight;
  d.conformal_energy /= weight;
  d.arap_energy /= weight;
  d.mips_energy = mips_weight > 0 ? d.mips_energy / mips_weight : 0.0;
  return d;
}

}  // namespace meshlod::geometry
