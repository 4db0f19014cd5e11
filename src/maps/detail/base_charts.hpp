#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "meshlod/maps/dk_hierarchy.hpp"

/// A chart per base vertex X: X's base 1-ring flattened with z^a (on the boundary a wedge of X's 3D angle but at
/// most 0.8π, not a half disk, which would lay an ear triangle flat; a lone boundary triangle as it is; an even
/// spread when the conformal layout is not star-shaped). Every base triangle around X
/// maps linearly into it, and so does every original vertex mapped into those triangles.
///
/// The extended chart of X adds kOuterRings rings of base triangles around X's star, breadth first, each unfolded
/// flat across the edge it shares with the ring before (a hinge map, keeping its 3D shape). Where base triangles
/// are not much larger than the original triangles (the normal-cone rule keeps them small where the surface
/// bends, CAD meshes have slivers across several of them), an original triangle can reach beyond the star of
/// every base vertex; an extended chart still holds it.
namespace meshlod::maps::detail {

/// Rings of base triangles an extended chart adds around its star. joint.off's slivers span three base triangles
/// past a star's rim (docs/MAPS.md); each ring costs a few dozen triangles per chart.
inline constexpr int kOuterRings = 3;

class BaseCharts {
 public:
  explicit BaseCharts(const Hierarchy& hierarchy);

  /// Chart position of base vertex b in X's chart; nullptr unless b is X or one of its neighbours.
  [[nodiscard]] const Vec2* base_point(Index x, Index b) const;
  /// Chart position of original vertex v in X's chart; false if v maps outside X's star. A vertex on a base edge
  /// or vertex belongs to the charts of all triangles around it, whichever triangle Π names.
  bool original_point(Index x, Index v, Vec2& out) const;
  /// Chart position of domain point d in X's chart (the same rules as original_point); false if outside.
  bool domain_point_in(Index x, const DomainPoint& d, Vec2& out) const;
  /// Appends the base vertices whose charts may hold d (unsorted, with repeats).
  void add_candidates(const DomainPoint& d, std::vector<Index>& out) const;
  /// Chart position of domain point d in X's extended chart up to `rings` rings past the star; false if d lies
  /// neither in X's star nor in those rings.
  bool extended_point(Index x, const DomainPoint& d, Vec2& out, int rings = kOuterRings) const;
  /// Appends the base vertices whose first ring past the star may hold d: those of add_candidates() and the far
  /// corners of the base triangles across d's triangle's edges.
  void add_extended_candidates(const DomainPoint& d, std::vector<Index>& out) const;
  /// Appends every base vertex whose extended chart (all rings) holds d (unsorted, with repeats).
  void add_wide_candidates(const DomainPoint& d, std::vector<Index>& out) const;
  /// The base triangles of X's extended chart: count, and the i-th with its corners' chart positions (in the
  /// order of the base triangle's corners).
  [[nodiscard]] std::size_t extended_face_count(Index x) const;
  Index extended_face(Index x, std::size_t i, std::array<Vec2, 3>& corners) const;
  /// The base vertices whose charts may hold all of `vertices` (original vertices), sorted, into `out`.
  void candidate_charts(std::span<const Index> vertices, std::vector<Index>& out) const;
  /// Chart position of a domain point whose triangle has X as a corner.
  [[nodiscard]] Vec2 domain_point(Index x, const DomainPoint& p) const;
  /// The base triangle around X holding chart point q, with q's barycentrics in it; the smallest barycentric
  /// tells how far inside (negative: outside X's star).
  double locate_in_star(Index x, const Vec2& q, DomainPoint& out) const;
  /// The same over X's extended chart (star and outer rings, the first in breadth-first order on a tie).
  double locate_in_extended(Index x, const Vec2& q, DomainPoint& out) const;

 private:
  const Hierarchy& hierarchy_;
  /// Per base vertex X: (X, origin) and then its ring in rotation order with their chart positions.
  std::vector<std::vector<std::pair<Index, Vec2>>> charts_;
  std::vector<std::uint8_t> is_open_;
  std::vector<std::vector<Index>> star_faces_;               ///< per base vertex: the base triangles around it
  /// A base triangle past the rim of a star, its ring (1: across the rim) and its corners' chart positions.
  struct Outer {
    Index face;
    int ring;
    std::array<Vec2, 3> corners;
  };
  [[nodiscard]] std::array<Vec2, 3> extended_corners(Index x, Index face) const;

  std::vector<std::vector<Outer>> outer_;             ///< per base vertex: the triangles past its star, by ring
  std::vector<std::vector<Index>> face_charts_;       ///< per base triangle: the base vertices whose extended chart holds it
  std::vector<std::array<Index, 3>> across_;          ///< per base triangle: the far corner across each edge
};

/// Barycentric coordinates of q in the counter-clockwise triangle (a, b, c).
[[nodiscard]] Vec3 barycentric_2d(const Vec2& q, const Vec2& a, const Vec2& b, const Vec2& c);

}  // namespace meshlod::maps::detail
