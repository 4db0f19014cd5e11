#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>

namespace meshlod::io_detail {

/// The whole content of a file. This is the single file-reading primitive of the io module: every reader parses a
/// span of bytes and never opens files itself. Files of 1 MiB and more are memory-mapped with MAP_POPULATE (no copy
/// out of the page cache, pages faulted in one batch: a third of the load time of a large binary PLY); smaller ones,
/// and files mmap refuses, are read with a read() loop into an uninitialised buffer.
/// Caveat of the mapping: a file truncated by another process while it is parsed can raise SIGBUS.
class FileBuffer {
 public:
  FileBuffer() = default;
  FileBuffer(FileBuffer&& other) noexcept;
  FileBuffer& operator=(FileBuffer&& other) noexcept;
  FileBuffer(const FileBuffer&) = delete;
  FileBuffer& operator=(const FileBuffer&) = delete;
  ~FileBuffer();

  [[nodiscard]] std::span<const std::byte> bytes() const { return {data_, size_}; }

  /// Reads `path`. Throws IoError for a missing file, a directory, a non-regular file or a read error.
  static FileBuffer read(const std::filesystem::path& path);

 private:
  std::unique_ptr<std::byte[]> owned_;
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
  void* mapping_ = nullptr;
};

}  // namespace meshlod::io_detail
