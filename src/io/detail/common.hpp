#pragma once

#include <charconv>
#include <cstring>
#include <utility>
#include <vector>
#include <cstdint>
#include <string>
#include <string_view>

#include "meshlod/core/error.hpp"
#include "meshlod/io/mesh_io.hpp"

/// Helpers shared by the format readers and writers.
namespace meshlod::io_detail {

/// Throws IoError if `count` elements of at least `min_bytes` bytes each cannot fit in `available` bytes, or if
/// `count` exceeds `max_elements`: the guard against headers that claim 10^12 elements, applied before anything is
/// reserved. min_bytes may be 0 (then only max_elements applies).
void check_count(std::uint64_t count, std::uint64_t min_bytes, std::uint64_t available, std::uint64_t max_elements,
                 const char* what, const std::string& name, const FileLocation& where);

/// Asks the kernel to back the untouched pages of a freshly reserved vector with transparent huge pages
/// (madvise(MADV_HUGEPAGE) on the 2 MiB-aligned part of its capacity). Filling a multi-million-element output array
/// then takes hundreds of page faults instead of tens of thousands; on a virtual machine, where a fault is
/// expensive, that is a third of a binary PLY's load time. Harmless when it fails or the vector is small.
void advise_huge_pages(const void* data, std::size_t bytes);
template <typename T>
void advise_huge_pages(const std::vector<T>& v) {
  advise_huge_pages(static_cast<const void*>(v.data()), v.capacity() * sizeof(T));
}
/// Reserves `count` elements in `v` and advises huge pages for them (a vector that had a capacity keeps it).
template <typename T>
void reserve_in_huge_pages(std::vector<T>& v, std::size_t count) {
  v.reserve(count);
  advise_huge_pages(v);
}

/// How many threads a reader may use: the calling task arena's concurrency, or less under a tbb::global_control.
[[nodiscard]] std::size_t allowed_threads();

/// Sends a warning to options.warn when set.
void warn(const ReadOptions& options, const std::string& name, const std::string& message);

/// Triangulates the mesh unless options.keep_polygons, and drops face_offsets when every face is a triangle.
void finish_faces(IndexedMesh& mesh, const ReadOptions& options);

/// Appends a number as text: `precision` significant digits (general format), or the shortest exact form when
/// precision <= 0.
inline void append_number(std::string& out, double value, int precision) {
  char buffer[64];
  const auto result = precision > 0
                          ? std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general,
                                          precision > 17 ? 17 : precision)
                          : std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

inline void append_number(std::string& out, std::uint64_t value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

/// Raw little- or big-endian binary output.
template <typename T>
void append_binary(std::string& out, T value, bool big_endian) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if (big_endian) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  out.append(bytes, sizeof(T));
}

/// Byte-swaps `size` bytes in place.
inline void swap_bytes(unsigned char* bytes, std::size_t size) {
  for (std::size_t i = 0; i < size / 2; ++i) std::swap(bytes[i], bytes[size - 1 - i]);
}

}  // namespace meshlod::io_detail
