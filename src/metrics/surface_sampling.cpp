// Stratified area-uniform sampling. The random numbers come from a counter-based hash (SplitMix64's finaliser,
// Steele et al. 2014) of (seed, sample index), so a sample does not depend on which thread draws it or on what was
// drawn before.
#include "meshlod/metrics/surface_sampling.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"

namespace meshlod {
namespace {

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Uniform in [0, 1) from the top 53 bits.
double to_unit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

}  // namespace

SurfaceSampler::SurfaceSampler(const IndexedMesh& mesh) : mesh_(mesh) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("SurfaceSampler: the mesh has polygon faces; triangulate it first");
  const std::size_t tri_count = mesh.face_count();
  cdf_.resize(tri_count);
  double sum = 0;
  for (std::size_t t = 0; t < tri_count; ++t) {
    const auto [a, b, c] = mesh.triangle(t);
    const std::size_t vn = mesh.vertex_count();
    if (a >= vn || b >= vn || c >= vn)
      throw InvalidInput(fmt::format("SurfaceSampler: triangle {} uses a vertex beyond {}", t, vn));
    const Vec3& pa = mesh.positions[a];
    const double area = 0.5 * (mesh.positions[b] - pa).cross(mesh.positions[c] - pa).norm();
    if (area > 0) last_face_ = t;
    sum += area;
    cdf_[t] = sum;
  }
  total_area_ = sum;
}

void SurfaceSampler::generate(std::size_t n, std::uint64_t seed, std::size_t first,
                              std::span<SurfaceSample> out) const {
  if (out.empty()) return;
  if (!(total_area_ > 0)) throw InvalidInput("SurfaceSampler: the surface has zero area");
  if (first > n || out.size() > n - first)
    throw InvalidInput(fmt::format("SurfaceSampler: samples {}..{} requested of {}", first, first + out.size(), n));
  const std::uint64_t seed_key = mix(seed);
  const double scale = total_area_ / static_cast<double>(n);
  std::size_t face = 0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const std::uint64_t i = first + k;
    const std::uint64_t key = mix(seed_key ^ mix(i));
    const double u0 = to_unit(mix(key));
    double r1 = to_unit(mix(key + 0x632be59bd9b4e019ULL));
    double r2 = to_unit(mix(key + 0xc6bc279692b5c323ULL));
    // Targets are non-decreasing in i, so after one binary search the face only walks forward.
    const double target = (static_cast<double>(i) + u0) * scale;
    if (k == 0) {
      face = static_cast<std::size_t>(std::upper_bound(cdf_.begin(), cdf_.end(), target) - cdf_.begin());
    } else {
      while (face < cdf_.size() && cdf_[face] <= target) ++face;
    }
    const std::size_t f = std::min(face, last_face_);
    if (r1 + r2 > 1) {
      r1 = 1 - r1;
      r2 = 1 - r2;
    }
    const auto [a, b, c] = mesh_.triangle(f);
    const Vec3& pa = mesh_.positions[a];
    SurfaceSample& s = out[k];
    s.position = pa + r1 * (mesh_.positions[b] - pa) + r2 * (mesh_.positions[c] - pa);
    s.face = static_cast<Index>(f);
    s.barycentric = Vec3(1 - r1 - r2, r1, r2);
  }
}

std::vector<SurfaceSample> sample_surface(const IndexedMesh& mesh, std::size_t n, std::uint64_t seed,
                                          bool include_vertices) {
  const SurfaceSampler sampler(mesh);
  std::vector<SurfaceSample> out(n);
  sampler.generate(n, seed, 0, out);
  if (include_vertices) {
    std::vector<Index> first_face(mesh.vertex_count(), kInvalidIndex);
    std::vector<int> corner(mesh.vertex_count(), 0);
    for (std::size_t t = mesh.face_count(); t-- > 0;) {
      const auto tri = mesh.triangle(t);
      for (int c = 0; c < 3; ++c) {
        first_face[tri[c]] = static_cast<Index>(t);
        corner[tri[c]] = c;
      }
    }
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
      if (first_face[v] == kInvalidIndex) continue;
      SurfaceSample s;
      s.position = mesh.positions[v];
      s.face = first_face[v];
      s.barycentric = Vec3::Zero();
      s.barycentric[corner[v]] = 1;
      out.push_back(s);
    }
  }
  return out;
}

}  // namespace meshlod
