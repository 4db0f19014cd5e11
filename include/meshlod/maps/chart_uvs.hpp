#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "meshlod/maps/dk_hierarchy.hpp"

/// The MAPS parameterization Π as texture coordinates: every base triangle is a chart with a fixed place in the
/// unit square (an atlas), and every corner of the original mesh gets the UV of its vertex in the chart of its
/// triangle, so a texture painted over the base domain maps onto the original surface.
///
///   atlas: base triangle t -> right triangle (A_t, B_t, C_t) inside its region R_t, two regions per square cell of
///          a ⌈√(F/2)⌉² grid; R_t is the triangle of points whose barycentrics in (A_t, B_t, C_t) are ≥ −r (the
///          gutter r), and the regions are disjoint
///   chart of an original triangle: the base triangle of Π of its corners in which they lie nearest to it (every
///          corner in it when the triangle lies in one base triangle); a corner outside it is expressed in its
///          barycentrics (negative ones) by a canonical unfolding of the chart's neighbourhood:
///            a point of a base triangle across an edge of t: the hinge map (that triangle unfolded into t's plane
///                                                          across the shared edge, keeping its 3D shape)
///            a point around one corner X of t only:         X's base 1-ring flattened with z^a (the chart of
///                                                          the surface locator)
///            farther:                                       the extended chart of a corner of t (hinge maps
///                                                          ring after ring)
///   a triangle positive in none of these but in the z^a chart of a base vertex X: all corners from X's chart
///   r: the largest such reach over all triangles, capped at kMaxChartReach; a texture's gutter of chart t holds
///      t's neighbourhood unfolded the same way.
///
/// A vertex keeps one UV per chart it is used in (OBJ vt / glTF wedges: a seam where its triangles use
/// different charts; a corner outside the chart's triangle laid out by X's chart has one of its own). The UV of a corner whose vertex Π maps into the chart's base triangle is exactly
/// b0·A_t + b1·B_t + b2·C_t for Π's barycentrics (b0, b1, b2): inside the atlas triangle. The affine maps keep
/// orientation, so a triangle positive in its chart layout has a positive UV triangle.
namespace meshlod::maps {

/// The largest gutter, in barycentric units of a chart's base triangle (each atlas triangle then has a quarter of
/// its region's side). A triangle reaching farther out of its chart has corners outside the region.
inline constexpr double kMaxChartReach = 1.0;

/// Where the charts lie in the unit square.
class ChartAtlas {
 public:
  /// `charts` base triangles with a gutter of `reach` (in [0, kMaxChartReach]) barycentric units.
  ChartAtlas(std::size_t charts, double reach);

  /// The atlas triangle (A, B, C) of base triangle t: its corners in the order of the base triangle's corners,
  /// counter-clockwise. Precondition: t < charts.
  [[nodiscard]] std::array<Vec2, 3> triangle(Index t) const;
  /// The UV of barycentrics b of base triangle t: b0·A + b1·B + b2·C.
  [[nodiscard]] Vec2 uv(Index t, const Vec3& b) const;
  /// The barycentrics of UV point q in t's atlas triangle (uv()'s inverse).
  [[nodiscard]] Vec3 barycentric(Index t, const Vec2& q) const;
  [[nodiscard]] double reach() const { return reach_; }

 private:
  std::size_t side_ = 1;  ///< grid cells per axis
  double reach_ = 0;
};

/// The original mesh with corner UVs in the atlas, and how its triangles were placed.
struct ChartUvs {
  IndexedMesh mesh;                 ///< the original, with corner_uvs set (per-vertex uvs cleared)
  std::vector<Index> face_chart;    ///< per original triangle: the base triangle whose chart holds its corners
  ChartAtlas atlas{0, 0};
  std::size_t straddling_faces = 0;   ///< original triangles with a corner outside their chart's base triangle
  std::size_t overreaching_faces = 0; ///< triangles reaching farther than kMaxChartReach out of their chart
  std::size_t unplaced_faces = 0;     ///< triangles no unfolding holds (each corner in its own chart instead)
  std::size_t flipped_faces = 0;      ///< UV triangles of zero or negative area
};

/// Π of `hierarchy` (built from `original`) as corner UVs in the atlas of its base triangles. Throws InvalidInput
/// for an inconsistent mesh or a hierarchy that does not map every vertex of it (one built from another mesh).
/// O(original size · the valence of the base).
[[nodiscard]] ChartUvs chart_uvs(const IndexedMesh& original, const Hierarchy& hierarchy);

}  // namespace meshlod::maps
