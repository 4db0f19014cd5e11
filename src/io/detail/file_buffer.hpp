#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>

namespace meshlod::io_detail {

/// The whole content of a file, read with one read() loop into an uninitialised buffer. This is the single
/// file-reading primitive of the io module: every reader parses a span of bytes and never opens files itself.
class FileBuffer {
 public:
  [[nodiscard]] std::span<const std::byte> bytes() const { return {data_.get(), size_}; }

  /// Reads `path`. Throws IoError for a missing file, a directory, a non-regular file or a read error.
  static FileBuffer read(const std::filesystem::path& path);

 private:
  std::unique_ptr<std::byte[]> data_;
  std::size_t size_ = 0;
};

}  // namespace meshlod::io_detail
