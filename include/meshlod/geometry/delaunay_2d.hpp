#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "meshlod/core/types.hpp"

/// Incremental Delaunay triangulation of points in the plane (Lawson's flip algorithm with exact predicates).
///
///   insert(p, hint):
///     walk from `hint` towards p (orient2d tests, stochastic edge order) to the triangle, edge or vertex at p
///     inside a triangle       -> split it into 3        on an edge -> split its 1 or 2 triangles into 2 each
///     outside the convex hull -> fan triangles from p to every hull edge that sees it
///     legalize: flip every edge opposite p whose neighbour lies inside p's circumcircle (incircle > 0),
///               never a constrained edge, until none is left
///
/// Storage: flat arrays of half-edges, three per triangle. Half-edge e = 3t + i runs from corner i of triangle t
/// to corner (i + 1) % 3; opposite(e) is its twin in the neighbouring triangle or kInvalidIndex on the hull.
/// Triangles are counter-clockwise and are never deleted: a split or a flip rewrites triangles in place and
/// appends new ones, so a triangle id stays meaningful for callers that cache per-triangle data (greedy
/// insertion re-evaluates exactly the ids listed by changed_triangles()).
///
/// Constrained edges (for a later constrained triangulation) are a per-half-edge flag already honoured by the
/// legalization; set_constrained() marks an existing edge.
///
/// Complexity: expected O(log n) per insertion in random order (plus the walk, O(sqrt n) from a poor hint, O(1)
/// from the containing triangle). Memory: 2 Index per half-edge plus one Vec2 per vertex.
namespace meshlod {

/// Where a point lies relative to the triangulation.
enum class PointLocation {
  none,      ///< no triangle yet (fewer than three non-collinear points inserted)
  inside,    ///< strictly inside triangle `triangle`
  on_edge,   ///< on half-edge `halfedge` (strictly between its ends)
  on_vertex, ///< coincides with vertex `vertex`
  outside,   ///< outside the convex hull; `halfedge` is a hull half-edge that sees the point
};

/// The result of Delaunay2D::locate().
struct LocateResult {
  PointLocation location = PointLocation::none;
  Index triangle = kInvalidIndex;
  Index halfedge = kInvalidIndex;
  Index vertex = kInvalidIndex;
};

class Delaunay2D {
 public:
  Delaunay2D() = default;

  /// The Delaunay triangulation of `points`: vertex i is points[i]; a duplicate of an earlier point keeps its id
  /// but no triangle uses it. Points are inserted in a spatially coherent (Morton) order.
  /// Precondition: finite coordinates. O(n log n) expected.
  [[nodiscard]] static Delaunay2D from_points(std::span<const Vec2> points);

  /// Reserves room for `vertices` vertices (and about twice as many triangles).
  void reserve(std::size_t vertices);

  /// Inserts p and restores the Delaunay property. `hint` is a triangle near p (kInvalidIndex: the last one
  /// created). Returns the new vertex's id, or the id of an existing vertex at exactly p. Before three
  /// non-collinear points exist, points are kept pending (they have ids but no triangles).
  /// Precondition: finite p. Throws InvalidInput for a non-finite point.
  Index insert(const Vec2& p, Index hint = kInvalidIndex);

  /// Finds where p lies, walking from `hint` (kInvalidIndex: the last triangle created). O(walk length).
  [[nodiscard]] LocateResult locate(const Vec2& p, Index hint = kInvalidIndex) const;

  /// Triangles created or rewritten by the last insert() (each once). Empty after a duplicate insert.
  [[nodiscard]] std::span<const Index> changed_triangles() const { return changed_; }

  [[nodiscard]] std::size_t vertex_count() const { return points_.size(); }
  [[nodiscard]] std::size_t triangle_count() const { return corners_.size() / 3; }
  [[nodiscard]] const Vec2& point(Index v) const { return points_[v]; }
  [[nodiscard]] std::span<const Vec2> points() const { return points_; }
  /// Corner vertices of triangle t, counter-clockwise. Precondition: t < triangle_count().
  [[nodiscard]] std::array<Index, 3> triangle(Index t) const {
    return {corners_[3 * t], corners_[3 * t + 1], corners_[3 * t + 2]};
  }
  /// Flat corner array (3 per triangle): what an IndexedMesh's indices need.
  [[nodiscard]] std::span<const Index> corners() const { return corners_; }
  /// Twin of half-edge e, or kInvalidIndex on the convex hull.
  [[nodiscard]] Index opposite(Index e) const { return twins_[e]; }
  /// Start vertex of half-edge e.
  [[nodiscard]] Index origin(Index e) const { return corners_[e]; }
  [[nodiscard]] static Index next(Index e) { return e % 3 == 2 ? e - 2 : e + 1; }
  [[nodiscard]] static Index prev(Index e) { return e % 3 == 0 ? e + 2 : e - 1; }

  /// Marks the existing edge from vertex a to vertex b (either direction) as constrained: never flipped.
  /// Returns false if there is no such edge. O(triangles) (a later CDT will keep a vertex -> half-edge map).
  bool set_constrained(Index a, Index b);
  [[nodiscard]] bool is_constrained(Index e) const { return constrained_[e] != 0; }

  /// Checks the invariants: twins consistent, every triangle counter-clockwise (orient2d > 0), and (if
  /// `check_delaunay`) every interior edge locally Delaunay (incircle <= 0). Returns the number of violations.
  /// O(triangles).
  [[nodiscard]] std::size_t count_violations(bool check_delaunay = true) const;

 private:
  Index add_triangle(Index a, Index b, Index c, Index ab, Index bc, Index ca);
  void reserve_triangles(std::size_t triangles);
  void link(Index e, Index f) {
    twins_[e] = f;
    if (f != kInvalidIndex) twins_[f] = e;
  }
  void legalize(Index e);
  void mark_changed(Index t);
  void start_from_pending();
  void insert_outside(Index v, Index hull_edge);
  // Inserts the already stored point v; returns v or the id of an existing vertex at the same place.
  Index insert_vertex(Index v, Index hint);

  std::vector<Vec2> points_;
  std::vector<Index> corners_;
  std::vector<Index> twins_;
  std::vector<std::uint8_t> constrained_;
  std::vector<Index> pending_;  // vertices inserted before the first triangle
  std::vector<Index> changed_;
  std::vector<std::uint32_t> changed_stamp_;
  std::vector<Index> stack_;
  std::uint32_t stamp_ = 0;
  mutable std::uint32_t rng_ = 0x9e3779b9u;
};

}  // namespace meshlod
