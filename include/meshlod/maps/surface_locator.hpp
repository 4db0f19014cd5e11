#pragma once

#include <memory>
#include <vector>

#include "meshlod/maps/dk_hierarchy.hpp"

/// Π⁻¹: from a point of the base domain back to the original surface (Lee et al. 1998, §4.1).
///
///   chart(X) for every base vertex X: its base 1-ring flattened with z^a (half disk on the boundary); every base
///            triangle around X maps linearly into it, and so does every original vertex mapped into those
///            triangles (Π gives its barycentrics)
///   star(X): the original triangles whose three vertices all map into triangles around X, laid out in chart(X)
///            and binned in a uniform grid
///   locate(T, b): for the corners X of T in decreasing b: the original triangle of star(X) containing b's chart
///                 point; its barycentrics give the surface point
///
/// An original triangle straddling base triangles lies in the star of a corner they share, unless it reaches
/// beyond the star of every base vertex (base triangles hardly larger than it, where the hierarchy stopped early),
/// and the charts of neighbouring corners lay a straddling triangle out differently, which leaves thin gaps along
/// chart rims. So a point that no star holds is looked up in the extended charts (BaseCharts: the base triangles
/// across a star's rim unfolded onto it), which hold the triangles leaving the star, of T's corners and of the
/// far corners across T's edges. A point in none of them goes to the triangle nearest to it in a chart (chart
/// distances scaled to 3D by T's area ratio) and is reported as approximate.
/// Memory: O(original triangles) (each in a few stars). locate() is const and thread-safe.
namespace meshlod::maps {

namespace detail {
class BaseCharts;
}

/// A point on the original surface.
struct SurfacePoint {
  Index face = kInvalidIndex;      ///< original triangle
  Vec3 barycentric = Vec3::Zero();  ///< in that triangle, clamped to [0, 1]
  Vec3 position = Vec3::Zero();
  bool is_exact = true;  ///< false when no chart held the point and the nearest triangle was taken
};

class SurfaceLocator {
 public:
  /// Precondition: `hierarchy` was built from `original`; both must outlive the locator.
  /// O(original triangles) time and memory.
  SurfaceLocator(const IndexedMesh& original, const Hierarchy& hierarchy);

  /// Π⁻¹(p) for a base-domain point p (face < base face count, barycentrics summing to 1).
  [[nodiscard]] SurfacePoint locate(const DomainPoint& p) const;

  /// Original triangles held by some chart (all three vertices in it) and positively oriented in none: the flips
  /// of the piecewise-linear parameterization. 0 for a one-to-one Π.
  [[nodiscard]] std::size_t folded_triangles() const { return folded_triangles_; }

 ~SurfaceLocator();
  SurfaceLocator(const SurfaceLocator&) = delete;
  SurfaceLocator& operator=(const SurfaceLocator&) = delete;

 private:
  struct Star {
    std::vector<Index> faces;   ///< original triangles in the star
    std::vector<Vec2> corners;  ///< their chart corners, three per face
    Vec2 min = Vec2::Zero();
    Vec2 cell = Vec2::Ones();   ///< grid cell size
    int side = 1;               ///< grid cells per axis
    std::vector<Index> cell_offsets;  ///< CSR over cells: indices into faces
    std::vector<Index> cell_faces;
  };

  void build_grid(Star& star) const;
  /// Best triangle of the star at q: returns the smallest barycentric (−inf if none) and fills `out`.
  double search(const Star& star, const Vec2& q, SurfacePoint& out) const;
  /// The point of the star's triangles nearest to q; returns the squared distance (inf if none).
  double nearest(const Star& star, const Vec2& q, SurfacePoint& out) const;
  /// Fills `out` with the nearest original triangle over the extended charts of p's candidates.
  void locate_nearest(const DomainPoint& p, const std::vector<Index>& charts, SurfacePoint& out) const;

  const IndexedMesh& original_;
  const Hierarchy& hierarchy_;
  std::unique_ptr<detail::BaseCharts> charts_;
  std::vector<Star> stars_;
  std::vector<Star> extensions_;  ///< per base vertex: the triangles leaving its star, in its extended chart
  std::vector<std::vector<Index>> covering_;  ///< per base triangle: base vertices whose extension may cover it
  std::size_t folded_triangles_ = 0;
};

}  // namespace meshlod::maps
