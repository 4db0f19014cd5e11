#include "io/detail/file_buffer.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>

#include "meshlod/core/error.hpp"

namespace meshlod::io_detail {
namespace {

struct FdCloser {
  int fd;
  ~FdCloser() {
    if (fd >= 0) ::close(fd);
  }
};

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what, int err) {
  throw IoError(path.string(), {}, what + ": " + std::strerror(err));
}

}  // namespace

FileBuffer::FileBuffer(FileBuffer&& other) noexcept
    : owned_(std::move(other.owned_)),
      data_(other.data_),
      size_(other.size_),
      mapping_(other.mapping_),
      mapping_size_(other.mapping_size_) {
  other.data_ = nullptr;
  other.size_ = 0;
  other.mapping_ = nullptr;
  other.mapping_size_ = 0;
}

FileBuffer& FileBuffer::operator=(FileBuffer&& other) noexcept {
  if (this != &other) {
    if (mapping_ != nullptr) ::munmap(mapping_, mapping_size_);
    owned_ = std::move(other.owned_);
    data_ = other.data_;
    size_ = other.size_;
    mapping_ = other.mapping_;
    mapping_size_ = other.mapping_size_;
    other.data_ = nullptr;
    other.size_ = 0;
    other.mapping_ = nullptr;
    other.mapping_size_ = 0;
  }
  return *this;
}

FileBuffer::~FileBuffer() {
  if (mapping_ != nullptr) ::munmap(mapping_, mapping_size_);
}

FileBuffer FileBuffer::read(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, "cannot open file", errno);
  FdCloser closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(path, "cannot stat file", errno);
  if (S_ISDIR(st.st_mode)) throw IoError(path.string(), {}, "is a directory, not a mesh file");
  if (!S_ISREG(st.st_mode)) throw IoError(path.string(), {}, "is not a regular file");

  FileBuffer buffer;
  const auto size = static_cast<std::size_t>(st.st_size);
  std::byte* target = nullptr;
  constexpr std::size_t kHuge = std::size_t{2} << 20;
  if (size >= 2 * kHuge) {
    // One huge page more than the file needs, so that the buffer can start on a huge-page boundary.
    const std::size_t length = (size + kHuge - 1) / kHuge * kHuge + kHuge;
    void* mapping = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (mapping != MAP_FAILED) {
      buffer.mapping_ = mapping;
      buffer.mapping_size_ = length;
      const auto start = (reinterpret_cast<std::uintptr_t>(mapping) + kHuge - 1) & ~(kHuge - 1);
      target = reinterpret_cast<std::byte*>(start);
      ::madvise(target, length - (start - reinterpret_cast<std::uintptr_t>(mapping)), MADV_HUGEPAGE);
    }
  }
  if (target == nullptr) {
    // new T[n] without () leaves the bytes uninitialised: no wasted memset of a large buffer.
    buffer.owned_.reset(new std::byte[size == 0 ? 1 : size]);
    target = buffer.owned_.get();
  }
  buffer.data_ = target;
  std::size_t done = 0;
  while (done < size) {
    const ssize_t got = ::read(fd, target + done, size - done);
    if (got < 0) {
      if (errno == EINTR) continue;
      fail(path, "cannot read file", errno);
    }
    if (got == 0) break;  // the file shrank while we read it: parse what we got
    done += static_cast<std::size_t>(got);
  }
  buffer.size_ = done;
  return buffer;
}

}  // namespace meshlod::io_detail
