#pragma once

// Fresh buffers populated in one call. On the virtual machines measured a first touch of a 4 KiB page costs
// ~14 µs (docs/GEOMETRY.md), which for the quadtree's per-sample arrays on a 513² tile was most of its build time;
// one madvise(MADV_POPULATE_WRITE) (Linux >= 5.14; older kernels refuse it and pages fault in as before) backs them
// at once, and transparent huge pages where the buffer spans whole ones. Both are hints: contents are unaffected.
#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace meshlod::terrain_detail {

template <typename T>
void assign_populated(std::vector<T>& v, std::size_t n, const T& value) {
  if (v.capacity() < n) {
    std::vector<T> fresh;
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
  v.assign(n, value);
}

}  // namespace meshlod::terrain_detail
