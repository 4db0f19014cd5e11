#pragma once

#include <span>
#include <vector>

#include "meshlod/core/types.hpp"

/// Conformal flattening of a vertex's 1-ring with the map z^a (Eck et al. 1995; Lee et al., "MAPS", 1998, §3.2).
///
///   θ_j <- angle at the centre between ring[j] and ring[j+1] (3D)        Θ <- Σ θ_j
///   a   <- 2π / Θ for a closed ring (interior vertex), π / Θ for an open one (boundary vertex: a half disk)
///   ring[j] -> |ring[j] - centre|^a · (cos φ_j, sin φ_j), φ_j = a · Σ_{i<j} θ_i;   centre -> origin
///
/// The angles at the centre are scaled to fill the full (half) disk, so the flattened ring is star-shaped around
/// the origin whenever every scaled angle a·θ_j is below π, and the map is continuous around the ring.
namespace meshlod::geometry {

/// A flattened 1-ring: the centre sits at the origin.
struct FlattenedRing {
  std::vector<Vec2> points;  ///< one per ring vertex, in ring order (counter-clockwise for a consistent ring)
  double exponent = 1;       ///< a of z^a: 2π / Θ or π / Θ
};

/// Flattens `ring` (the neighbours of `centre` in rotation order) with z^a. `is_open`: centre is a boundary
/// vertex, ring.front() and ring.back() are its boundary neighbours and the ring maps onto the upper half disk
/// (ring.front() on the positive x axis, ring.back() on the negative one); otherwise the ring closes
/// (ring.back() -> ring.front()) and maps onto the full disk.
/// Throws InvalidInput when the ring is too short (fewer than 3 vertices closed, 2 open), a ring vertex
/// coincides with the centre, or the angles at the centre sum to zero. O(ring size).
[[nodiscard]] FlattenedRing flatten_one_ring(const Vec3& centre, std::span<const Vec3> ring, bool is_open);

/// True when every fan triangle (origin, points[j], points[j+1]) of a flattened ring (the closing one too unless
/// `is_open`) turns strictly counter-clockwise (exact orient2d): the ring is then a simple polygon star-shaped
/// around the origin, and the fan is a valid triangulation of it.
[[nodiscard]] bool is_star_shaped_fan(std::span<const Vec2> points, bool is_open);

}  // namespace meshlod::geometry
