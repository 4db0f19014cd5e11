#pragma once

// A heap high-water mark for benchmarks: heap_high_water.cpp replaces the global operator new and delete of the
// executable that links it and counts the bytes live through them (malloc_usable_size of each block). The standard
// containers of meshlod, meshoptimizer (its default allocator is operator new), CGAL and OpenMesh all allocate
// this way; memory taken with malloc directly (Eigen's dynamic temporaries, C libraries) or mmap is not counted.

#include <cstddef>

namespace meshlod::bench {

/// Bytes live through operator new now.
[[nodiscard]] std::size_t heap_live_bytes();
/// Starts a new measurement: the high-water mark is set to the bytes live now.
void heap_reset_peak();
/// The largest heap_live_bytes() since the last heap_reset_peak().
[[nodiscard]] std::size_t heap_peak_bytes();

}  // namespace meshlod::bench
