#include "io/detail/common.hpp"

#include <fmt/format.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>
#include <sys/mman.h>

#include <algorithm>
#include <cstdint>

namespace meshlod::io_detail {

void check_count(std::uint64_t count, std::uint64_t min_bytes, std::uint64_t available, std::uint64_t max_elements,
                 const char* what, const std::string& name, const FileLocation& where) {
  if (count > max_elements) {
    throw IoError(name, where, fmt::format("{} {} exceed the limit of {} (ReadOptions::max_elements)", count, what,
                                           max_elements));
  }
  if (min_bytes != 0 && count > available / min_bytes) {
    throw IoError(name, where,
                  fmt::format("{} {} need at least {} bytes each, but only {} bytes remain in the file", count, what,
                              min_bytes, available));
  }
}

void advise_huge_pages(const void* data, std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (data == nullptr || bytes < 2 * kHuge) return;
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

std::size_t allowed_threads() {
  return std::min(static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()),
                  tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
}

void warn(const ReadOptions& options, const std::string& name, const std::string& message) {
  if (options.warn) options.warn(name + ": " + message);
}

void finish_faces(IndexedMesh& mesh, const ReadOptions& options) {
  if (mesh.face_offsets.empty()) return;
  if (!options.keep_polygons) {
    triangulate(mesh);
    return;
  }
  bool all_triangles = true;
  for (std::size_t f = 0; f + 1 < mesh.face_offsets.size() && all_triangles; ++f) {
    all_triangles = mesh.face_offsets[f + 1] - mesh.face_offsets[f] == 3;
  }
  if (all_triangles) mesh.face_offsets.clear();
}

}  // namespace meshlod::io_detail
