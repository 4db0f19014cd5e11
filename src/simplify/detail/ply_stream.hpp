#pragma once

/// A binary PLY read in fixed-size chunks with bounded memory: the vertex positions and the face triangles are
/// handed to a sink a chunk at a time, so that a file far larger than memory can be streamed. The header parser is
/// the in-memory reader's (io/detail/ply_header.hpp); every count is checked against the file size before it is
/// used, and every read against the end of the file.

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "io/detail/ply_header.hpp"
#include "meshlod/core/types.hpp"

namespace meshlod::detail {

using Vec3f = std::array<float, 3>;
using Triangle = std::array<Index, 3>;

class PlyStream {
 public:
  /// Opens `path` and parses its header. Throws IoError for a missing file, an ASCII or malformed header, a header
  /// without a vertex element with x, y, z (or with lists in it), without a face element with a vertex_indices
  /// list, or with counts that cannot fit in the file; InvalidInput for more vertices than 32-bit indices reach.
  PlyStream(const std::filesystem::path& path, std::size_t chunk_bytes);
  PlyStream(const PlyStream&) = delete;
  PlyStream& operator=(const PlyStream&) = delete;

  [[nodiscard]] std::uint64_t vertex_count() const { return header_.elements[vertex_].count; }
  /// Face elements declared (polygons count once).
  [[nodiscard]] std::uint64_t face_count() const { return header_.elements[face_].count; }
  [[nodiscard]] std::size_t buffer_bytes() const { return buffer_.capacity(); }

  /// Streams the vertex element, positions converted to float, in file order. Throws IoError on a truncated body
  /// or a non-finite coordinate (with its byte offset).
  void read_vertices(const std::function<void(std::span<const Vec3f>)>& sink);
  /// Streams the face element as triangles (a polygon v0 v1 … vn is fanned to (v0, vk, vk+1)), in file order;
  /// lists of fewer than three indices are skipped (counted by short_faces()). Throws IoError on a truncated body,
  /// a negative list count or a vertex index out of range.
  void read_faces(const std::function<void(std::span<const Triangle>)>& sink);
  [[nodiscard]] std::uint64_t short_faces() const { return short_faces_; }

 private:
  [[noreturn]] void fail(std::uint64_t offset, const std::string& reason) const;
  /// Makes `n` bytes available at the cursor (reading on), or throws a truncation error naming element `index` of `e`.
  void need(std::size_t n, std::uint64_t index, const io_detail::PlyElement& e);
  void seek(std::uint64_t offset);
  /// Reads the count of list property `p` of element `index` of `e` at the cursor; throws if it is negative.
  std::uint64_t list_count(const io_detail::PlyProperty& p, std::uint64_t index, const io_detail::PlyElement& e);
  void skip(std::uint64_t bytes, std::uint64_t index, const io_detail::PlyElement& e);
  [[nodiscard]] std::uint64_t offset() const { return buffer_offset_ + pos_; }
  /// Moves to the start of element `e`, skipping the elements before it.
  void seek_element(std::size_t e);
  void skip_element(std::size_t e);

  /// Closes the file however the constructor or a read ends.
  struct FileDescriptor {
    int fd = -1;
    FileDescriptor() = default;
    FileDescriptor(const FileDescriptor&) = delete;
    FileDescriptor& operator=(const FileDescriptor&) = delete;
    ~FileDescriptor();
  };

  std::string name_;
  FileDescriptor file_;
  std::uint64_t file_size_ = 0;
  io_detail::PlyHeader header_;
  std::size_t vertex_ = 0, face_ = 0;
  std::size_t index_property_ = 0;  // the vertex_indices list in the face element
  std::array<std::size_t, 3> xyz_offset_{};
  std::array<io_detail::PlyType, 3> xyz_type_{};
  bool swap_ = false;
  std::vector<std::uint64_t> element_offset_;  // known starts, element_offset_[i] for i < size()

  std::vector<unsigned char> buffer_;
  std::uint64_t buffer_offset_ = 0;  // file offset of buffer_[0]
  std::size_t pos_ = 0, end_ = 0;
  std::uint64_t short_faces_ = 0;
};

}  // namespace meshlod::detail
