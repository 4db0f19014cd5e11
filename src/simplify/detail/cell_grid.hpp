#pragma once

/// The uniform grid of vertex clustering and its quadric-optimal cell representatives (Lindstrom 2000), shared by
/// the in-core cluster method (vertex_clustering.cpp) and the out-of-core path (out_of_core.cpp), so that both give
/// the same cells and the same representatives for the same grid.

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "meshlod/core/types.hpp"
#include "meshlod/simplify/quadric.hpp"

namespace meshlod::detail {

// A cell key packs the three cell coordinates in 21 bits each (the top bit stays free for the caller).
constexpr int kAxisBits = 21;
constexpr std::uint64_t kAxisMax = (std::uint64_t{1} << kAxisBits) - 1;
constexpr std::uint64_t kEmptyKey = ~std::uint64_t{0};

/// Cubic cells [origin + i·h, origin + (i+1)·h) per axis; coordinates below the origin go to cell 0, above the
/// 21-bit range to the last cell.
struct Grid {
  Vec3 origin = Vec3::Zero();
  double cell = 1;  // edge length of a cubic cell
  double inv = 1;

  /// The grid whose origin lies `shift` cells below box.min.
  Grid(const BoundingBox& box, double h, double shift)
      : origin(box.min - Vec3::Constant(shift * h)), cell(h), inv(1.0 / h) {}

  [[nodiscard]] std::uint64_t axis(double x, double o) const {
    const double t = std::min((x - o) * inv, static_cast<double>(kAxisMax));
    // Through int64: one instruction on x86-64, where double -> uint64 is a branch and two conversions.
    return t > 0 ? static_cast<std::uint64_t>(static_cast<std::int64_t>(t)) : 0;
  }
  [[nodiscard]] std::uint64_t key(const Vec3& p) const {
    return axis(p.x(), origin.x()) | axis(p.y(), origin.y()) << kAxisBits | axis(p.z(), origin.z()) << 2 * kAxisBits;
  }
  [[nodiscard]] Vec3 cell_min(std::uint64_t key) const {
    return origin + cell * Vec3(static_cast<double>(key & kAxisMax), static_cast<double>(key >> kAxisBits & kAxisMax),
                                static_cast<double>(key >> 2 * kAxisBits & kAxisMax));
  }
};

struct Triple {
  std::uint64_t a = kEmptyKey, b = kEmptyKey, c = kEmptyKey;
  friend bool operator==(const Triple&, const Triple&) = default;
};

/// The unordered set of three keys, so that duplicates in either orientation compare equal.
inline Triple sorted(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return {a, b, c};
}

inline std::uint64_t hash(const Triple& t) {
  const std::uint64_t h = t.a * 0x9E3779B97F4A7C15ull ^ t.b * 0xC2B2AE3D27D4EB4Full ^ t.c * 0x165667B19E3779F9ull;
  return h ^ (h >> 29);
}
inline std::uint64_t hash(std::uint64_t k) {
  k *= 0x9E3779B97F4A7C15ull;
  return k ^ (k >> 31);
}

/// Open-addressing table size (a power of two) for n entries at load factor at most 1/2.
inline std::size_t table_size(std::size_t n) {
  std::size_t size = 16;
  while (size < 2 * n) size *= 2;
  return size;
}

/// The area-weighted plane quadric of triangle (p0, p1, p2), as both clustering paths accumulate it per cell.
/// False (q untouched) for a triangle of zero area.
inline bool triangle_quadric(const Vec3& p0, const Vec3& p1, const Vec3& p2, Quadric& q) {
  const Vec3 n = (p1 - p0).cross(p2 - p0);
  const double len = n.norm();
  if (!(len > 0)) return false;
  // The plane of the unnormalised normal n scaled by area / |n|² = 0.5 / |n|: one division instead of three.
  q = Quadric::plane(n, -n.dot(p0), 0.5 / len, 0.5 * len);
  return true;
}

/// Lindstrom's representative of a cell: the minimiser of `q` by the eigen-truncated pseudo-inverse around the cell
/// mean (directions the quadric does not constrain stay at the mean), clamped to the cell [lo, hi].
Vec3 quadric_representative(const Quadric& q, const Vec3& mean, const Vec3& lo, const Vec3& hi);

}  // namespace meshlod::detail
