#include "meshlod/metrics/self_intersections.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include "meshlod/geometry/predicates.hpp"

namespace meshlod {
namespace {

int sign(double x) { return (x > 0) - (x < 0); }

/// Exact sign of det[a − d; b − d; c − d].
int orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) { return sign(orient3d(a, b, c, d)); }

/// Whether segments pq and rs of the plane meet (touching and collinear overlap included).
bool segments_meet(const Vec2& p, const Vec2& q, const Vec2& r, const Vec2& s) {
  const int o1 = sign(orient2d(p, q, r)), o2 = sign(orient2d(p, q, s));
  const int o3 = sign(orient2d(r, s, p)), o4 = sign(orient2d(r, s, q));
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  const auto on = [](const Vec2& a, const Vec2& b, const Vec2& x) {  // x, collinear with ab, lies on ab
    return std::min(a[0], b[0]) <= x[0] && x[0] <= std::max(a[0], b[0]) && std::min(a[1], b[1]) <= x[1] &&
           x[1] <= std::max(a[1], b[1]);
  };
  return (o1 == 0 && on(p, q, r)) || (o2 == 0 && on(p, q, s)) || (o3 == 0 && on(r, s, p)) ||
         (o4 == 0 && on(r, s, q));
}

/// x without its coordinate `w`: its shadow on the plane of the other two axes.
Vec2 shadow(const Vec3& x, int w) { return {x[(w + 1) % 3], x[(w + 2) % 3]}; }

/// Twice the signed areas of the shadows of triangle abc along x, y and z (its normal's components): each with an
/// exact sign, and exactly zero only when that shadow is a segment or a point.
Vec3 shadow_areas(const Vec3& a, const Vec3& b, const Vec3& c) {
  Vec3 areas;
  for (int w = 0; w < 3; ++w) areas[w] = orient2d(shadow(a, w), shadow(b, w), shadow(c, w));
  return areas;
}

/// Whether segment pq, in the plane of triangle abc, meets it, seen along axis w (abc's shadow along w has area).
bool coplanar_segment_meets(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c, int w) {
  const Vec2 p2 = shadow(p, w), q2 = shadow(q, w), t[3] = {shadow(a, w), shadow(b, w), shadow(c, w)};
  const int turn = sign(orient2d(t[0], t[1], t[2]));
  bool inside = true;
  for (int e = 0; e < 3 && inside; ++e) inside = sign(orient2d(t[e], t[(e + 1) % 3], p2)) * turn >= 0;
  if (inside) return true;
  for (int e = 0; e < 3; ++e) {
    if (segments_meet(p2, q2, t[e], t[(e + 1) % 3])) return true;
  }
  return false;
}

/// Whether segment pq (possibly a point) meets triangle abc, which has area; its shadow along w has too.
bool segment_meets_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c, int w) {
  const int sp = orientation(a, b, c, p), sq = orientation(a, b, c, q);
  if (sp == sq && sp != 0) return false;
  if (sp == 0 && sq == 0) return coplanar_segment_meets(p, q, a, b, c, w);
  const int s1 = orientation(p, q, a, b), s2 = orientation(p, q, b, c), s3 = orientation(p, q, c, a);
  return !((s1 > 0 || s2 > 0 || s3 > 0) && (s1 < 0 || s2 < 0 || s3 < 0));
}

/// Whether segments pq and rs of space (either possibly a point) meet. Coplanar ones meet iff their shadows along
/// all three axes do: along an axis the plane's normal is not orthogonal to, the shadow is one-to-one on the plane,
/// and some such axis exists; this needs no axis chosen from rounded directions and covers collinear segments.
bool segments_meet(const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& s) {
  if (orientation(p, q, r, s) != 0) return false;
  for (int w = 0; w < 3; ++w) {
    if (!segments_meet(shadow(p, w), shadow(q, w), shadow(r, w), shadow(s, w))) return false;
  }
  return true;
}

struct Box {
  Vec3 lo, hi;
  [[nodiscard]] bool meets(const Box& other) const {
    return (lo.array() <= other.hi.array()).all() && (other.lo.array() <= hi.array()).all();
  }
};

/// Bounding-box hierarchy over triangles: node n holds order[begin, end); a leaf when it has no children.
class BoxTree {
 public:
  explicit BoxTree(const std::vector<Box>& boxes) : boxes_(boxes), order_(boxes.size()) {
    for (Index t = 0; t < order_.size(); ++t) order_[t] = t;
    if (order_.empty()) return;
    nodes_.resize(1);
    build(0, 0, static_cast<Index>(order_.size()));
  }

  /// Calls visit(u) for every triangle u whose box meets `box`. `stack` is the caller's scratch, kept between calls
  /// so that a query allocates nothing once it has grown.
  template <class Visit>
  void query(const Box& box, std::vector<Index>& stack, Visit&& visit) const {
    if (nodes_.empty()) return;
    stack.assign(1, 0);
    while (!stack.empty()) {
      const Node& node = nodes_[stack.back()];
      stack.pop_back();
      if (!node.box.meets(box)) continue;
      if (node.left == kInvalidIndex) {
        for (Index i = node.begin; i < node.end; ++i) {
          if (boxes_[order_[i]].meets(box)) visit(order_[i]);
        }
        continue;
      }
      stack.push_back(node.left);
      stack.push_back(node.left + 1);
    }
  }

 private:
  struct Node {
    Box box;
    Index begin = 0, end = 0;
    Index left = kInvalidIndex;  ///< children left and left + 1
  };
  static constexpr Index kLeafSize = 4;

  /// Fills node `id` (already allocated) with order[begin, end), appending its children.
  void build(Index id, Index begin, Index end) {
    Box box = boxes_[order_[begin]];
    for (Index i = begin + 1; i < end; ++i) {
      box.lo = box.lo.cwiseMin(boxes_[order_[i]].lo);
      box.hi = box.hi.cwiseMax(boxes_[order_[i]].hi);
    }
    nodes_[id].box = box;
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    if (end - begin <= kLeafSize) return;
    int axis = 0;
    (box.hi - box.lo).maxCoeff(&axis);
    const Index middle = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + middle, order_.begin() + end, [&](Index x, Index y) {
      return boxes_[x].lo[axis] + boxes_[x].hi[axis] < boxes_[y].lo[axis] + boxes_[y].hi[axis];
    });
    const auto left = static_cast<Index>(nodes_.size());
    nodes_.resize(nodes_.size() + 2);
    nodes_[id].left = left;
    build(left, begin, middle);
    build(left + 1, middle, end);
  }

  const std::vector<Box>& boxes_;
  std::vector<Index> order_;
  std::vector<Node> nodes_;
};

}  // namespace

/// Two triangles with area meet iff an edge of one meets the other: the ends of their common part lie on such edges
/// (or, coplanar and nested, every edge of the inner one lies in the outer one). A zero-area triangle lies in every
/// plane through its line, so its own plane says nothing: it is the union of its edges (one of them spans the other
/// two), and is tested as those segments.
bool triangles_meet(const std::array<Vec3, 3>& s, const std::array<Vec3, 3>& t) {
  const Vec3 s_areas = shadow_areas(s[0], s[1], s[2]), t_areas = shadow_areas(t[0], t[1], t[2]);
  int s_axis = 0, t_axis = 0;  // the axis along which the shadow is largest; zero only for a zero-area triangle
  const bool s_flat = s_areas.cwiseAbs().maxCoeff(&s_axis) == 0, t_flat = t_areas.cwiseAbs().maxCoeff(&t_axis) == 0;
  for (int e = 0; e < 3; ++e) {
    const Vec3 &p = s[e], &q = s[(e + 1) % 3], &r = t[e], &u = t[(e + 1) % 3];
    if (s_flat && t_flat) {
      for (int f = 0; f < 3; ++f) {
        if (segments_meet(p, q, t[f], t[(f + 1) % 3])) return true;
      }
      continue;
    }
    if (!t_flat && segment_meets_triangle(p, q, t[0], t[1], t[2], t_axis)) return true;
    if (!s_flat && segment_meets_triangle(r, u, s[0], s[1], s[2], s_axis)) return true;
  }
  return false;
}

SelfIntersections find_self_intersections(const IndexedMesh& mesh, std::size_t max_examples) {
  IndexedMesh storage;
  const IndexedMesh& triangles = as_triangle_mesh(mesh, storage);
  const std::size_t count = triangles.face_count();
  std::vector<Box> boxes(count);
  for (std::size_t t = 0; t < count; ++t) {
    const auto corners = triangles.triangle(t);
    Box& box = boxes[t];
    box.lo = box.hi = triangles.positions[corners[0]];
    for (int k = 1; k < 3; ++k) {
      box.lo = box.lo.cwiseMin(triangles.positions[corners[k]]);
      box.hi = box.hi.cwiseMax(triangles.positions[corners[k]]);
    }
  }
  const BoxTree tree(boxes);
  struct PerThread {
    std::size_t pairs = 0;
    std::vector<std::pair<Index, Index>> examples;
    std::vector<Index> stack;  ///< this thread's scratch for tree.query()
  };
  tbb::combinable<PerThread> found;
  tbb::parallel_for(std::size_t{0}, count, [&](std::size_t t) {
    const auto a = triangles.triangle(t);
    const std::array<Vec3, 3> s{triangles.positions[a[0]], triangles.positions[a[1]], triangles.positions[a[2]]};
    PerThread& mine = found.local();
    tree.query(boxes[t], mine.stack, [&](Index u) {
      if (u <= t) return;
      const auto b = triangles.triangle(u);
      for (Index x : a) {
        if (x == b[0] || x == b[1] || x == b[2]) return;
      }
      if (!triangles_meet(s, {triangles.positions[b[0]], triangles.positions[b[1]], triangles.positions[b[2]]})) {
        return;
      }
      ++mine.pairs;
      mine.examples.emplace_back(static_cast<Index>(t), u);
      if (mine.examples.size() > 2 * max_examples) {  // keeping the smallest: the merged list is thread-independent
        std::sort(mine.examples.begin(), mine.examples.end());
        mine.examples.resize(max_examples);
      }
    });
  });
  SelfIntersections result;
  found.combine_each([&](const PerThread& f) {
    result.pairs += f.pairs;
    result.examples.insert(result.examples.end(), f.examples.begin(), f.examples.end());
  });
  std::sort(result.examples.begin(), result.examples.end());
  if (result.examples.size() > max_examples) result.examples.resize(max_examples);
  return result;
}

}  // namespace meshlod
