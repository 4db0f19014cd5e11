#include "meshlod/geometry/kd_tree.hpp"

#include <algorithm>
#include <array>
#include <numeric>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"

namespace meshlod::geometry {

KdTree::KdTree(std::span<const Vec3> points, int leaf_size) : points_(points.begin(), points.end()) {
  if (leaf_size < 1) throw InvalidInput(fmt::format("KdTree: leaf_size = {} < 1", leaf_size));
  leaf_size_ = static_cast<Index>(leaf_size);
  for (std::size_t i = 0; i < points_.size(); ++i) {
    if (!points_[i].allFinite()) throw InvalidInput(fmt::format("KdTree: point {} is not finite", i));
  }
  ids_.resize(points_.size());
  std::iota(ids_.begin(), ids_.end(), Index{0});
  if (points_.empty()) return;
  nodes_.reserve(2 * points_.size() / leaf_size_ + 1);
  // The build permutes ids_ (reading the points in input order); the points then follow in leaf order.
  build(0, static_cast<Index>(points_.size()));
  std::vector<Vec3> ordered(points_.size());
  for (std::size_t i = 0; i < ids_.size(); ++i) ordered[i] = points_[ids_[i]];
  points_ = std::move(ordered);
}

Index KdTree::build(Index begin, Index end) {
  const auto node = static_cast<Index>(nodes_.size());
  nodes_.push_back({.begin = begin, .end = end});
  if (end - begin <= leaf_size_) return node;
  Vec3 lo = points_[ids_[begin]], hi = lo;
  for (Index i = begin + 1; i < end; ++i) {
    lo = lo.cwiseMin(points_[ids_[i]]);
    hi = hi.cwiseMax(points_[ids_[i]]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  if (hi[axis] == lo[axis]) return node;  // all points equal: a leaf, however many
  // A median split halves the count, so the depth stays below 33 for 32-bit indices.
  const Index mid = begin + (end - begin) / 2;
  std::nth_element(ids_.begin() + begin, ids_.begin() + mid, ids_.begin() + end,
                   [&](Index a, Index b) { return points_[a][axis] < points_[b][axis]; });
  nodes_[node].axis = axis;
  nodes_[node].split = points_[ids_[mid]][axis];  // the smallest coordinate of the right half
  double left_max = points_[ids_[begin]][axis];
  for (Index i = begin + 1; i < mid; ++i) left_max = std::max(left_max, points_[ids_[i]][axis]);
  nodes_[node].left_max = left_max;
  build(begin, mid);
  const Index right = build(mid, end);
  nodes_[node].right = right;
  return node;
}

KdTree::Neighbour KdTree::nearest(const Vec3& query, double max_distance_squared) const {
  Neighbour best{kInvalidIndex, max_distance_squared};
  if (nodes_.empty()) return best;
  // Each entry: a subtree and its cell's squared distance from the query, per axis and summed (Arya & Mount's
  // incremental distance: the far child differs from its parent's cell on the split axis only). The summed
  // distance prunes far better than the distance to the last splitting plane when the query is off the surface.
  struct Pending {
    Index node;
    double bound;
    std::array<double, 3> axis_distance;
  };
  constexpr std::size_t kStack = 64;  // one pending far side per level: the depth is below 33
  std::array<Pending, kStack> stack;
  std::size_t top = 0;
  stack[top++] = {0, 0.0, {0.0, 0.0, 0.0}};
  while (top > 0) {
    Pending p = stack[--top];
    if (p.bound >= best.distance_squared) continue;
    Index n = p.node;
    while (nodes_[n].right != 0) {
      const Node& node = nodes_[n];
      const double q = query[node.axis];
      const bool go_left = q - node.split < 0;
      const Index near = go_left ? n + 1 : node.right;
      const Index far = go_left ? node.right : n + 1;
      // The gap to the far child's own points along the split axis (the right half starts at `split`, the left
      // half ends at `left_max`), which is at least the distance to the splitting plane.
      const double gap = go_left ? node.split - q : std::max(0.0, q - node.left_max);
      Pending far_side = p;
      far_side.node = far;
      far_side.bound = p.bound - p.axis_distance[node.axis] + gap * gap;
      far_side.axis_distance[node.axis] = gap * gap;
      if (far_side.bound < best.distance_squared) stack[top++] = far_side;
      n = near;
    }
    for (Index i = nodes_[n].begin; i < nodes_[n].end; ++i) {
      const double d = (points_[i] - query).squaredNorm();
      if (d < best.distance_squared) best = {ids_[i], d};
    }
  }
  return best;
}

}  // namespace meshlod::geometry
