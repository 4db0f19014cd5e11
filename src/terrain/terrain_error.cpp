#include "meshlod/terrain/terrain_error.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "meshlod/core/error.hpp"

namespace meshlod {

namespace {

// |n0 z0 + n1 z1 + n2 z2 - area h| / |area|, the error at a sample with barycentric numerators n_i (n0 + n1 + n2 =
// area; exact integers for a mesh on the grid), evaluated accurately: each product is split exactly by fma and the
// eight parts are summed with compensation (Ogita, Rump and Oishi's Sum2), so the sum is the correctly rounded one
// unless it cancels by a factor near 10^16, and an error equal to a tolerance reads as exactly it.
double accurate_error(const double n[3], const double z[3], double area, double h) {
  double sum = 0.0, compensation = 0.0;
  const auto add = [&](double t) {
    const double s = sum + t, v = s - sum;
    compensation += (sum - (s - v)) + (t - v);
    sum = s;
  };
  for (int i = 0; i < 4; ++i) {
    const double a = i < 3 ? n[i] : -area, b = i < 3 ? z[i] : h;
    const double p = a * b;
    add(p);
    add(std::fma(a, b, -p));
  }
  return std::abs(sum + compensation) / std::abs(area);
}

}  // namespace

TerrainErrorReport measure_terrain_error(const IndexedMesh& mesh, const HeightField& field) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("measure_terrain_error: the mesh must be a triangle mesh");
  TerrainErrorReport report;
  if (field.empty()) return report;
  const std::size_t w = field.width(), h = field.height();
  // -1: not covered; otherwise the largest error any covering triangle gives the sample.
  std::vector<float> per_sample(field.size(), -1.0f);
  double max_error = 0.0;
  std::size_t worst = 0;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto tri = mesh.triangle(f);
    double px[3], py[3], pz[3];
    for (int i = 0; i < 3; ++i) {
      const Vec3& p = mesh.positions[tri[i]];
      px[i] = field.geo.column(p.x());
      py[i] = field.geo.row(p.y());
      pz[i] = p.z();
    }
    const double area = (px[1] - px[0]) * (py[2] - py[0]) - (py[1] - py[0]) * (px[2] - px[0]);
    if (area == 0.0 || !std::isfinite(area)) continue;
    const double tol = -1e-9;
    const double xlo = std::max(0.0, std::ceil(std::min({px[0], px[1], px[2]}) - 1e-7));
    const double xhi = std::min(static_cast<double>(w - 1), std::floor(std::max({px[0], px[1], px[2]}) + 1e-7));
    const double ylo = std::max(0.0, std::ceil(std::min({py[0], py[1], py[2]}) - 1e-7));
    const double yhi = std::min(static_cast<double>(h - 1), std::floor(std::max({py[0], py[1], py[2]}) + 1e-7));
    for (double y = ylo; y <= yhi; y += 1.0) {
      for (double x = xlo; x <= xhi; x += 1.0) {
        const double n0 = (px[1] - x) * (py[2] - y) - (py[1] - y) * (px[2] - x);
        const double n1 = (px[2] - x) * (py[0] - y) - (py[2] - y) * (px[0] - x);
        const double l0 = n0 / area, l1 = n1 / area;
        const double l2 = 1.0 - l0 - l1;
        if (l0 < tol || l1 < tol || l2 < tol) continue;
        const auto sx = static_cast<std::size_t>(x), sy = static_cast<std::size_t>(y);
        if (!field.is_valid(sx, sy)) continue;
        const double z = l0 * pz[0] + l1 * pz[1] + l2 * pz[2];
        const auto height = static_cast<double>(field.at(sx, sy));
        const double err = std::abs(height - z);
        const std::size_t i = sy * w + sx;
        per_sample[i] = std::max(per_sample[i], static_cast<float>(err));
        // The maximum is evaluated accurately: the plain barycentric value above is off by rounding (1e-13 of a
        // 1 m error is common), far below this margin, so no sample it leaves out could hold the maximum.
        const double margin = 1e-9 * (1.0 + std::abs(height) + std::abs(z));
        if (err + margin >= max_error) {
          const double n[3] = {n0, n1, area - n0 - n1};
          const double accurate = accurate_error(n, pz, area, height);
          if (accurate > max_error) {
            max_error = accurate;
            worst = i;
          }
        }
      }
    }
  }
  double sum = 0.0, sum_sq = 0.0;
  for (std::size_t i = 0; i < per_sample.size(); ++i) {
    if (!field.is_valid(i % w, i / w)) {
      ++report.nodata_samples;
    } else if (per_sample[i] < 0) {
      ++report.uncovered_samples;
    } else {
      ++report.covered_samples;
      sum += per_sample[i];
      sum_sq += static_cast<double>(per_sample[i]) * per_sample[i];
    }
  }
  report.max_error = max_error;
  if (report.covered_samples) {
    report.mean_error = sum / static_cast<double>(report.covered_samples);
    report.rms_error = std::sqrt(sum_sq / static_cast<double>(report.covered_samples));
  }
  report.worst_column = worst % w;
  report.worst_row = worst / w;
  return report;
}

}  // namespace meshlod
