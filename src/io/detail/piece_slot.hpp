#pragma once

// Output arrays that pieces of a file parsed side by side write in place (src/io/obj.cpp).
//
// The array is sized once to the file's counted total and each piece gets its counted part of it, so nothing is
// copied when the pieces are joined and no memory is touched twice: on this project's benchmark machine first
// touches of fresh pages were a fifth of a two-piece load. A count is a line count by statement, which a rare line
// can defeat (a blank before "v", a statement the reader ignores, a face of 4 corners counted as 3): a piece that
// writes fewer values leaves a gap, and values beyond its part go to a vector of its own; joining then copies once.

#include <cstddef>
#include <span>
#include <utility>
#include <vector>

namespace meshlod::io_detail {

template <typename T>
class PieceSlot {
 public:
  /// No part of a shared array: every value goes to the piece's own vector (one piece reading the whole file).
  PieceSlot() = default;
  /// The part [begin, begin + capacity) of a shared array that outlives the slot and is not resized meanwhile.
  PieceSlot(T* begin, std::size_t capacity) : begin_(begin), next_(begin), end_(begin + capacity) {}

  void push_back(const T& value) {
    if (next_ != end_) {
      *next_++ = value;
    } else {
      extra_.push_back(value);
    }
  }
  template <typename... Args>
  void emplace_back(Args&&... args) {
    push_back(T(std::forward<Args>(args)...));
  }
  [[nodiscard]] std::size_t size() const { return static_cast<std::size_t>(next_ - begin_) + extra_.size(); }
  /// Drops the values from `count` on (count <= size()).
  void truncate(std::size_t count) {
    const auto in_place = static_cast<std::size_t>(next_ - begin_);
    if (count <= in_place) {
      next_ = begin_ + count;
      extra_.clear();
    } else {
      extra_.resize(count - in_place);
    }
  }
  /// The vector receiving values beyond the part: reserve it when the piece has no part.
  [[nodiscard]] std::vector<T>& extra() { return extra_; }

  /// True when the part was filled exactly and nothing went beyond it.
  [[nodiscard]] bool exact() const { return next_ == end_ && extra_.empty(); }
  [[nodiscard]] bool has_part() const { return begin_ != end_; }
  [[nodiscard]] std::span<const T> written_in_place() const { return {begin_, next_}; }

 private:
  T* begin_ = nullptr;
  T* next_ = nullptr;
  T* end_ = nullptr;
  std::vector<T> extra_;
};

/// Makes `array` hold the values of every slot in slot order. `array` holds the slots' parts back to back (or is
/// empty when the only slot has no part); it is left as it is when every slot was filled exactly.
template <typename T>
void join_slots(std::vector<T>& array, std::span<PieceSlot<T>> slots) {
  if (slots.size() == 1 && !slots[0].has_part()) {
    array = std::move(slots[0].extra());
    return;
  }
  bool exact = true;
  std::size_t total = 0;
  for (const PieceSlot<T>& slot : slots) {
    exact = exact && slot.exact();
    total += slot.size();
  }
  if (exact) return;
  std::vector<T> joined;
  joined.reserve(total);
  for (PieceSlot<T>& slot : slots) {
    const std::span<const T> part = slot.written_in_place();
    joined.insert(joined.end(), part.begin(), part.end());
    joined.insert(joined.end(), slot.extra().begin(), slot.extra().end());
  }
  array = std::move(joined);
}

}  // namespace meshlod::io_detail
