#pragma once

// An indexed binary max-heap of triangle ids and their errors: O(log n) update and erase, O(1) top. Positions are
// kept per id so that a rescanned triangle is moved in place instead of being pushed again; each entry carries its
// key, so sifting compares neighbouring entries without a lookup elsewhere in memory (the heap of a large DEM does
// not fit in cache). Equal keys are ordered by id, so the order is deterministic.
#include <cstdint>
#include <vector>

#include "core/detail/populated_reserve.hpp"
#include "meshlod/core/types.hpp"

namespace meshlod::terrain_detail {

class TriangleHeap {
 public:
  [[nodiscard]] bool empty() const { return heap_.empty(); }
  [[nodiscard]] Index top() const { return heap_.front().id; }
  [[nodiscard]] double top_key() const { return heap_.front().key; }
  [[nodiscard]] std::size_t size() const { return heap_.size(); }

  /// Inserts id with `key`, or moves it to its place after its key changed to `key`.
  void update(Index id, double key) {
    if (id >= position_.size()) {
      detail::grow_populated(position_, static_cast<std::size_t>(id) + 1);
      position_.resize(static_cast<std::size_t>(id) + 1, kInvalidIndex);
    }
    const Index p = position_[id];
    if (p == kInvalidIndex) {
      detail::grow_populated(heap_, heap_.size() + 1);
      heap_.push_back({key, id});
      up(static_cast<Index>(heap_.size() - 1));
      return;
    }
    const Entry old = heap_[p];
    heap_[p].key = key;
    if (before(heap_[p], old)) {
      up(p);
    } else {
      down(p);
    }
  }

  /// Removes id if it is in the heap.
  void erase(Index id) {
    if (id >= position_.size() || position_[id] == kInvalidIndex) return;
    const Index p = position_[id];
    position_[id] = kInvalidIndex;
    const Entry last = heap_.back();
    heap_.pop_back();
    if (p == heap_.size()) return;
    const Entry removed = heap_[p];
    heap_[p] = last;
    position_[last.id] = p;
    if (before(last, removed)) {
      up(p);
    } else {
      down(p);
    }
  }

 private:
  struct Entry {
    double key;
    Index id;
  };
  [[nodiscard]] static bool before(const Entry& a, const Entry& b) {
    return a.key > b.key || (a.key == b.key && a.id < b.id);
  }
  void place(Index p, const Entry& e) {
    heap_[p] = e;
    position_[e.id] = p;
  }
  void up(Index p) {
    const Entry e = heap_[p];
    while (p > 0) {
      const Index parent = (p - 1) / 2;
      if (!before(e, heap_[parent])) break;
      place(p, heap_[parent]);
      p = parent;
    }
    place(p, e);
  }
  void down(Index p) {
    const Entry e = heap_[p];
    const auto n = static_cast<Index>(heap_.size());
    while (true) {
      Index child = 2 * p + 1;
      if (child >= n) break;
      if (child + 1 < n && before(heap_[child + 1], heap_[child])) ++child;
      if (!before(heap_[child], e)) break;
      place(p, heap_[child]);
      p = child;
    }
    place(p, e);
  }

  std::vector<Entry> heap_;
  std::vector<Index> position_;
};

}  // namespace meshlod::terrain_detail
