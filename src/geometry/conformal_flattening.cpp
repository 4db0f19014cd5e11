#include "meshlod/geometry/conformal_flattening.hpp"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "meshlod/geometry/predicates.hpp"

namespace meshlod::geometry {

namespace {

// Angle between u and v through atan2 of |u×v| and u·v: accurate also for angles near 0 and π, where acos is not.
double angle_between(const Vec3& u, const Vec3& v) { return std::atan2(u.cross(v).norm(), u.dot(v)); }

}  // namespace

FlattenedRing flatten_one_ring(const Vec3& centre, std::span<const Vec3> ring, bool is_open) {
  const std::size_t k = ring.size();
  if (k < (is_open ? 2u : 3u)) {
    throw InvalidInput(fmt::format("flatten_one_ring: a {} ring needs at least {} vertices, got {}",
                                   is_open ? "open" : "closed", is_open ? 2 : 3, k));
  }
  std::vector<Vec3> spokes(k);
  std::vector<double> lengths(k);
  for (std::size_t j = 0; j < k; ++j) {
    spokes[j] = ring[j] - centre;
    lengths[j] = spokes[j].norm();
    if (!(lengths[j] > 0)) throw InvalidInput(fmt::format("flatten_one_ring: ring vertex {} is at the centre", j));
  }
  const std::size_t sectors = is_open ? k - 1 : k;
  std::vector<double> angles;
  angles.reserve(k);
  double total = 0;
  for (std::size_t j = 0; j < sectors; ++j) {
    angles.push_back(angle_between(spokes[j], spokes[(j + 1) % k]));
    total += angles.back();
  }
  if (!(total > 0)) throw InvalidInput("flatten_one_ring: the angles at the centre sum to zero");

  FlattenedRing result;
  result.exponent = (is_open ? std::numbers::pi : 2 * std::numbers::pi) / total;
  result.points.resize(k);
  double phi = 0;
  for (std::size_t j = 0; j < k; ++j) {
    const double r = std::pow(lengths[j], result.exponent);
    // The last open ring vertex goes exactly onto the negative x axis (not at cos(π) ± rounding), so the centre
    // lies exactly on the closing edge.
    result.points[j] = is_open && j + 1 == k ? Vec2(-r, 0.0) : Vec2(r * std::cos(phi), r * std::sin(phi));
    if (j < sectors) phi += result.exponent * angles[j];
  }
  return result;
}

bool is_star_shaped_fan(std::span<const Vec2> points, bool is_open) {
  const std::size_t k = points.size();
  const std::size_t sectors = is_open ? (k == 0 ? 0 : k - 1) : k;
  if (k < 2 || (!is_open && k < 3)) return false;
  const Vec2 origin(0, 0);
  for (std::size_t j = 0; j < sectors; ++j) {
    if (!(orient2d(origin, points[j], points[(j + 1) % k]) > 0)) return false;
  }
  return true;
}

}  // namespace meshlod::geometry
