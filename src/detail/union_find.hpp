#pragma once

#include <numeric>
#include <vector>

#include "meshlod/core/types.hpp"

namespace meshlod::detail {

/// Disjoint sets with path halving and union by size.
class UnionFind {
 public:
  UnionFind() = default;
  explicit UnionFind(std::size_t n) { reset(n); }

  void reset(std::size_t n) {
    parent_.resize(n);
    std::iota(parent_.begin(), parent_.end(), Index{0});
    size_.assign(n, 1);
    sets_ = static_cast<Index>(n);
  }
  Index find(Index x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  /// Joins the sets of a and b; returns false if they were already one.
  bool unite(Index a, Index b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    --sets_;
    return true;
  }
  [[nodiscard]] Index set_count() const { return sets_; }

 private:
  std::vector<Index> parent_;
  std::vector<Index> size_;
  Index sets_ = 0;
};

}  // namespace meshlod::detail
