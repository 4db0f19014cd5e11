#pragma once

// An indexed binary max-heap of triangle ids keyed by their error: O(log n) push, update and pop, O(1) top.
// Positions are kept per id so that a rescanned triangle is moved in place instead of being pushed again.
#include <cstdint>
#include <vector>

#include "meshlod/core/types.hpp"

namespace meshlod::terrain_detail {

class TriangleHeap {
 public:
  explicit TriangleHeap(const std::vector<double>& keys) : keys_(keys) {}

  [[nodiscard]] bool empty() const { return heap_.empty(); }
  [[nodiscard]] Index top() const { return heap_.front(); }
  [[nodiscard]] std::size_t size() const { return heap_.size(); }

  /// Inserts id or restores the order after its key changed.
  void update(Index id) {
    if (id >= position_.size()) position_.resize(static_cast<std::size_t>(id) + 1, kInvalidIndex);
    if (position_[id] == kInvalidIndex) {
      position_[id] = static_cast<Index>(heap_.size());
      heap_.push_back(id);
      up(position_[id]);
    } else {
      const Index p = position_[id];
      up(p);
      down(position_[id]);
    }
  }

 private:
  [[nodiscard]] bool before(Index a, Index b) const {
    return keys_[a] > keys_[b] || (keys_[a] == keys_[b] && a < b);
  }
  void place(Index p, Index id) {
    heap_[p] = id;
    position_[id] = p;
  }
  void up(Index p) {
    const Index id = heap_[p];
    while (p > 0) {
      const Index parent = (p - 1) / 2;
      if (!before(id, heap_[parent])) break;
      place(p, heap_[parent]);
      p = parent;
    }
    place(p, id);
  }
  void down(Index p) {
    const Index id = heap_[p];
    const auto n = static_cast<Index>(heap_.size());
    while (true) {
      Index child = 2 * p + 1;
      if (child >= n) break;
      if (child + 1 < n && before(heap_[child + 1], heap_[child])) ++child;
      if (!before(heap_[child], id)) break;
      place(p, heap_[child]);
      p = child;
    }
    place(p, id);
  }

  const std::vector<double>& keys_;
  std::vector<Index> heap_;
  std::vector<Index> position_;
};

}  // namespace meshlod::terrain_detail
