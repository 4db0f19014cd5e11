#pragma once

#include <limits>
#include <span>
#include <vector>

#include "meshlod/core/types.hpp"

/// A static kd-tree over 3D points for nearest-neighbour queries (ICP's correspondence search).
///
///   build:  split the widest axis of the node's bounding box at the median (nth_element), recurse until a node
///           holds at most `leaf_size` points; nodes in pre-order (left child = node + 1), points copied in leaf
///           order so a leaf scan reads contiguous memory
///   query:  descend to the query's leaf, then visit the far sides whose cell is nearer than the best distance
///           found so far: the cell distance is kept per axis and updated incrementally (Arya & Mount), with each
///           child's cell shrunk to its points' extent along the split axis; an explicit stack, no recursion
namespace meshlod::geometry {

class KdTree {
 public:
  struct Neighbour {
    Index index = kInvalidIndex;  ///< into the points given to the constructor
    double distance_squared = std::numeric_limits<double>::infinity();
  };

  /// Builds the tree over a copy of `points`. Throws InvalidInput for a non-finite point or leaf_size < 1.
  /// O(n log n) time, O(n) memory.
  explicit KdTree(std::span<const Vec3> points, int leaf_size = 8);

  [[nodiscard]] std::size_t size() const { return points_.size(); }

  /// The point nearest to `query` among those closer than √max_distance_squared (index kInvalidIndex when there is
  /// none, or the tree is empty). Ties go to the point found first. Thread-safe. O(log n) expected.
  [[nodiscard]] Neighbour nearest(const Vec3& query,
                                  double max_distance_squared = std::numeric_limits<double>::infinity()) const;

 private:
  struct Node {
    double split = 0;     ///< points_[begin .. mid) have coordinate ≤ split on `axis`, the rest ≥ split
    double left_max = 0;  ///< the largest coordinate of the left half on `axis`
    Index begin = 0, end = 0;  ///< points of the subtree: points_[begin .. end)
    Index right = 0;           ///< right child; 0 for a leaf (the root is never a child)
    int axis = 0;
  };

  Index build(Index begin, Index end);

  std::vector<Vec3> points_;
  std::vector<Index> ids_;
  std::vector<Node> nodes_;
  Index leaf_size_ = 8;
};

}  // namespace meshlod::geometry
