// Certified Hausdorff bound by best-first branch and bound over both sides' triangles (see the header).
#include "multires/detail/hausdorff_bound.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <numbers>
#include <vector>

#include "meshlod/metrics/point_triangle_distance.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"

namespace meshlod::detail {
namespace {

constexpr double kSlack = 0.05;         // a cell is split while its bound exceeds the level to reach by this much
constexpr int kMaxDepth = 7;            // 4^7 cells per triangle at most
constexpr double kOnSurface = 1e-6;     // a corner this near the other side (relative to the cell) may tie
constexpr double kNudge = 1e-3;         // how far inside the cell (towards its centroid) a tied corner looks
constexpr int kCutSteps = 3;            // regula falsi steps placing a partition_bound cut
constexpr double kFlatFraction = 1e-3;  // of the surfaces' diagonal: below it a cell is not split (flat parts, where
                                        // every distance is about 0 and rounding alone would split to kMaxDepth)

struct Cell {
  std::array<Vec3, 3> p;
  std::array<Index, 3> face;  // closest triangle of the other side to each corner
  std::array<double, 3> d;    // and its distance
  Index extra = kInvalidIndex;  // one more candidate: the closest triangle to the centroid of the first cell
  double upper = 0.0;
  int depth = 0;
  int side = 0;  // the cell lies on mesh side; distances are to mesh 1 - side
};

bool lower_upper(const Cell& x, const Cell& y) { return x.upper < y.upper; }

class BestFirst {
 public:
  BestFirst(const IndexedMesh& a, const IndexedMesh& b) : mesh_{&a, &b}, bvh_{TriangleBvh(a), TriangleBvh(b)} {
    BoundingBox box = a.bounding_box();
    const BoundingBox other = b.bounding_box();
    box.add(other.min);
    box.add(other.max);
    floor_ = kFlatFraction * box.diagonal();
  }

  double run(HausdorffBoundStats* stats) {
    // Every vertex's distance first, so that the first cells are judged against the level they must reach.
    std::array<std::vector<Index>, 2> vertex_face;
    std::array<std::vector<double>, 2> vertex_distance;
    for (int side = 0; side < 2; ++side) {
      const IndexedMesh& from = *mesh_[side];
      vertex_face[side].assign(from.vertex_count(), kInvalidIndex);
      vertex_distance[side].assign(from.vertex_count(), 0.0);
      Index hint = kInvalidIndex;
      for (const Index v : from.indices) {
        if (vertex_face[side][v] != kInvalidIndex) continue;
        const ClosestPoint cp = query(side, from.positions[v], hint);
        hint = cp.face;
        vertex_face[side][v] = cp.face;
        vertex_distance[side][v] = cp.distance;
        seen_ = std::max(seen_, cp.distance);
      }
    }
    for (int side = 0; side < 2; ++side) {
      const IndexedMesh& from = *mesh_[side];
      for (std::size_t t = 0; t < from.face_count(); ++t) {
        Cell cell;
        cell.side = side;
        for (int k = 0; k < 3; ++k) {
          const Index v = from.indices[3 * t + k];
          cell.p[k] = from.positions[v];
          cell.face[k] = vertex_face[side][v];
          cell.d[k] = vertex_distance[side][v];
        }
        add(cell);
      }
    }
    while (!heap_.empty() && heap_.front().upper > level()) {
      std::pop_heap(heap_.begin(), heap_.end(), lower_upper);
      const Cell cell = heap_.back();
      heap_.pop_back();
      if (cell.depth == kMaxDepth) {
        stopped_ = std::max(stopped_, cell.upper);
        continue;
      }
      split(cell);
    }
    if (stats != nullptr) {
      stats->queries += queries_;
      stats->splits += splits_;
    }
    const double left = heap_.empty() ? 0.0 : heap_.front().upper;
    return std::max({seen_, stopped_, settled_, left});
  }

 private:
  // The level a cell's bound must reach: a little above the largest distance attained or a cell that cannot be
  // split further (the result is at least that), and never below the flat floor.
  [[nodiscard]] double level() const { return std::max(std::max(seen_, stopped_) * (1.0 + kSlack), floor_); }

  ClosestPoint query(int side, const Vec3& p, Index hint) {
    ++queries_;
    return bvh_[1 - side].closest_point(p, std::numeric_limits<double>::infinity(), hint);
  }

  void add(Cell& cell) {
    cell.upper = upper_bound(cell, level());
    if (cell.upper > level() && cell.depth == 0) {
      // A corner on the other side's surface (a vertex both sides share) has any of the triangles there as its
      // closest one: take the one closest to a point a little inside the cell, the triangle the cell enters. The
      // centroid's closest triangle is one more candidate: the one the cell lies over when it lies over one.
      const IndexedMesh& to = *mesh_[1 - cell.side];
      const Vec3 centroid = (cell.p[0] + cell.p[1] + cell.p[2]) / 3.0;
      for (int k = 0; k < 3; ++k) {
        if (cell.d[k] > kOnSurface * (centroid - cell.p[k]).norm()) continue;
        const ClosestPoint cp = query(cell.side, cell.p[k] + kNudge * (centroid - cell.p[k]), cell.face[k]);
        if (cp.face == cell.face[k] || cp.face == kInvalidIndex) continue;
        cell.face[k] = cp.face;
        cell.d[k] = distance(cell.p[k], to, cp.face);
      }
      const ClosestPoint cp = query(cell.side, centroid, cell.face[0]);
      seen_ = std::max(seen_, cp.distance);
      cell.extra = cp.face;
      cell.upper = upper_bound(cell, level());
    }
    if (cell.upper <= level()) {
      settled_ = std::max(settled_, cell.upper);
      return;
    }
    heap_.push_back(cell);
    std::push_heap(heap_.begin(), heap_.end(), lower_upper);
  }

  // The smaller of the two bounds, computed only until it is at most `enough` (the cheaper first).
  [[nodiscard]] double upper_bound(const Cell& s, double enough) const {
    const IndexedMesh& to = *mesh_[1 - s.side];
    double longest = 0.0;
    for (int k = 0; k < 3; ++k) longest = std::max(longest, (s.p[k] - s.p[(k + 1) % 3]).norm());
    double bound = std::max({s.d[0], s.d[1], s.d[2]}) + longest / std::numbers::sqrt3;
    for (int i = 0; i < 4 && bound > enough; ++i) {
      const Index f = i < 3 ? s.face[i] : s.extra;
      if (f == kInvalidIndex || (i > 0 && f == s.face[0]) || (i > 1 && f == s.face[1]) || (i > 2 && f == s.face[2])) {
        continue;
      }
      const Vec3& a = to.positions[to.indices[3 * f]];
      const Vec3& b = to.positions[to.indices[3 * f + 1]];
      const Vec3& c = to.positions[to.indices[3 * f + 2]];
      double over_triangle = i < 3 ? s.d[i] : 0.0;
      for (int j = 0; j < 3 && over_triangle < bound; ++j) {
        if (j != i) over_triangle = std::max(over_triangle, point_triangle_distance(s.p[j], a, b, c));
      }
      bound = std::min(bound, over_triangle);
    }
    if (bound > enough) bound = std::min(bound, partition_bound(s));
    // The closest-point search and the distance above may round differently by a few ulps.
    return bound * (1.0 + 1e-12);
  }

  [[nodiscard]] double distance(const Vec3& q, const IndexedMesh& to, Index f) const {
    return point_triangle_distance(q, to.positions[to.indices[3 * f]], to.positions[to.indices[3 * f + 1]],
                                   to.positions[to.indices[3 * f + 2]]);
  }

  // The cell cut into a corner triangle per corner, (p_k, x_k, x_k-1), and the middle one, (x_0, x_1, x_2), with x_k
  // on edge (p_k, p_k+1) where the distances to the two corners' triangles about balance (regula falsi); each piece
  // is bounded by one triangle's distance at its corners (convex), a corner's piece by its corner's triangle and the
  // middle one by the best of the three. Where a cell straddles an edge of the other side this is tight up to
  // second order, where the single-triangle bound above is off by the distance of a corner to that edge.
  [[nodiscard]] double partition_bound(const Cell& s) const {
    const IndexedMesh& to = *mesh_[1 - s.side];
    if (s.face[0] == kInvalidIndex || s.face[1] == kInvalidIndex || s.face[2] == kInvalidIndex) {
      return std::numeric_limits<double>::infinity();
    }
    std::array<Vec3, 3> x;
    std::array<std::array<double, 2>, 3> at_x;  // at x_k: distance to face k and to face k+1
    double bound = std::max({s.d[0], s.d[1], s.d[2]});
    for (int k = 0; k < 3; ++k) {
      const int next = (k + 1) % 3;
      const Index fk = s.face[k], fn = s.face[next];
      if (fk == fn) {
        x[k] = 0.5 * (s.p[k] + s.p[next]);
        at_x[k][0] = at_x[k][1] = distance(x[k], to, fk);
        continue;
      }
      // g(t) = d(x(t), face k) - d(x(t), face k+1): <= 0 at p_k, >= 0 at p_k+1.
      double ta = 0.0, tb = 1.0, ga = s.d[k] - distance(s.p[k], to, fn), gb = distance(s.p[next], to, fk) - s.d[next];
      if (ga >= 0.0 || gb <= 0.0) {  // an end is as near the other face (a vertex both faces hold): cut there
        const bool at_start = ga >= 0.0;
        x[k] = at_start ? s.p[k] : s.p[next];
        at_x[k] = at_start ? std::array<double, 2>{s.d[k], s.d[k] - ga} : std::array<double, 2>{s.d[next] + gb, s.d[next]};
        continue;
      }
      double t = 0.5;
      for (int it = 0; it < kCutSteps; ++it) {
        t = ga < 0.0 && gb > 0.0 ? ta + (tb - ta) * ga / (ga - gb) : 0.5 * (ta + tb);
        x[k] = s.p[k] + t * (s.p[next] - s.p[k]);
        at_x[k] = {distance(x[k], to, fk), distance(x[k], to, fn)};
        const double g = at_x[k][0] - at_x[k][1];
        (g <= 0.0 ? ta : tb) = t;
        (g <= 0.0 ? ga : gb) = g;
      }
    }
    for (int k = 0; k < 3; ++k) {
      const int before = (k + 2) % 3;
      bound = std::max({bound, at_x[k][0], at_x[before][1]});  // corner k's piece, against face k
    }
    double middle = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 4; ++k) {
      const Index f = k < 3 ? s.face[k] : s.extra;
      if (f == kInvalidIndex) continue;
      double over = 0.0;
      for (int j = 0; j < 3 && over < middle; ++j) {
        const int next = (j + 1) % 3;
        over = std::max(over, f == s.face[j] ? at_x[j][0] : f == s.face[next] ? at_x[j][1] : distance(x[j], to, f));
      }
      middle = std::min(middle, over);
    }
    return std::max(bound, middle);
  }

  void split(const Cell& s) {
    ++splits_;
    Cell mid;
    mid.side = s.side;
    mid.depth = s.depth + 1;
    mid.extra = s.extra;
    for (int k = 0; k < 3; ++k) {
      mid.p[k] = 0.5 * (s.p[k] + s.p[(k + 1) % 3]);
      const ClosestPoint cp = query(s.side, mid.p[k], s.face[k]);
      mid.face[k] = cp.face;
      mid.d[k] = cp.distance;
      seen_ = std::max(seen_, cp.distance);
    }
    // Corner k of s with the midpoints of its two edges: mid k (edge k, k+1) and mid k+2 (edge k+2, k).
    for (int k = 0; k < 3; ++k) {
      const int before = (k + 2) % 3;
      Cell child;
      child.side = s.side;
      child.depth = s.depth + 1;
      child.p = {s.p[k], mid.p[k], mid.p[before]};
      child.face = {s.face[k], mid.face[k], mid.face[before]};
      child.d = {s.d[k], mid.d[k], mid.d[before]};
      child.extra = s.extra;
      add(child);
    }
    add(mid);
  }

  std::array<const IndexedMesh*, 2> mesh_;
  std::array<TriangleBvh, 2> bvh_;
  double floor_ = 0.0;
  double seen_ = 0.0;     // the largest distance attained at a point queried: a lower bound of the result
  double stopped_ = 0.0;  // the largest bound of a cell at kMaxDepth
  double settled_ = 0.0;  // the largest bound of a cell that was below the level when it was made
  std::vector<Cell> heap_;
  std::size_t queries_ = 0, splits_ = 0;
};

}  // namespace

double hausdorff_bound(const IndexedMesh& a, const IndexedMesh& b, HausdorffBoundStats* stats) {
  return BestFirst(a, b).run(stats);
}

}  // namespace meshlod::detail
