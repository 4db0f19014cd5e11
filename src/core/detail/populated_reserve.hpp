#pragma once

// Fresh buffers populated in one call. On the virtual machines measured, a first touch of a 4 KiB page costs ~14 µs
// (~5.5 µs once populated; docs/GEOMETRY.md): most of the time of a Loop subdivision step, and of the terrain
// quadtree's per-sample arrays on a 513² tile. A fresh buffer is asked to be backed by transparent huge pages where
// it spans whole ones, and all its pages are populated by one madvise(MADV_POPULATE_WRITE) (Linux >= 5.14; older
// kernels refuse the advice and the pages fault in as before). Both are hints: the contents are unaffected.
#include <sys/mman.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <iterator>

namespace meshlod::detail {

/// Gives `v` room for n elements. If it has less, it becomes an empty vector on a fresh populated buffer: its elements
/// are dropped, so this is for buffers about to be overwritten (then resize or assign them). Otherwise it is unchanged.
template <typename Vector>
void reserve_populated(Vector& v, std::size_t n) {
  using T = typename Vector::value_type;
  if (v.capacity() >= n) return;
  Vector fresh;
  fresh.reserve(n);
  const auto data = reinterpret_cast<std::uintptr_t>(fresh.data());
  auto advise = [&](std::uintptr_t unit, int advice) {
    const std::uintptr_t begin = (data + unit - 1) & ~(unit - 1), end = (data + n * sizeof(T)) & ~(unit - 1);
    if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, advice);
  };
  advise(std::uintptr_t{2} << 20, MADV_HUGEPAGE);
#ifdef MADV_POPULATE_WRITE
  advise(std::uintptr_t{4} << 10, MADV_POPULATE_WRITE);
#endif
  v.swap(fresh);
}

/// Gives `v` room for n elements, keeping them: one that must grow moves to a fresh populated buffer of at least
/// twice its capacity (geometric growth like push_back's, for tables that grow element by element to sizes that are
/// not known beforehand).
template <typename Vector>
void grow_populated(Vector& v, std::size_t n) {
  if (v.capacity() >= n) return;
  Vector fresh;
  reserve_populated(fresh, std::max(n, 2 * v.capacity()));
  fresh.insert(fresh.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
  v.swap(fresh);
}

}  // namespace meshlod::detail
