#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>

namespace meshlod::io_detail {

/// The whole content of a file. This is the single file-reading primitive of the io module: every reader parses a
/// span of bytes and never opens files itself. The file is read with a read() loop into an uninitialised buffer;
/// from 4 MiB on, the buffer is an anonymous mapping that starts on a 2 MiB boundary and is advised for transparent
/// huge pages. Not a mapping of the file: on this project's virtual machine the first touch of each 4 KiB page of a
/// file mapping costs microseconds even when MAP_POPULATE filled it, so a pass over a mapped 131 MB PLY took ~60 ms;
/// the kernel copies the same bytes into huge pages in ~25 ms and a pass over them then takes ~5 ms. From 32 MiB on,
/// two threads read a half each when TBB may use two.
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
  void* mapping_ = nullptr;  ///< the huge-page buffer's mapping, when the file is read into one
  std::size_t mapping_size_ = 0;
};

}  // namespace meshlod::io_detail
