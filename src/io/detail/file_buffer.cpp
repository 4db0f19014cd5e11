#include "io/detail/file_buffer.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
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
    : owned_(std::move(other.owned_)), data_(other.data_), size_(other.size_), mapping_(other.mapping_) {
  other.data_ = nullptr;
  other.size_ = 0;
  other.mapping_ = nullptr;
}

FileBuffer& FileBuffer::operator=(FileBuffer&& other) noexcept {
  if (this != &other) {
    if (mapping_ != nullptr) ::munmap(mapping_, size_);
    owned_ = std::move(other.owned_);
    data_ = other.data_;
    size_ = other.size_;
    mapping_ = other.mapping_;
    other.data_ = nullptr;
    other.size_ = 0;
    other.mapping_ = nullptr;
  }
  return *this;
}

FileBuffer::~FileBuffer() {
  if (mapping_ != nullptr) ::munmap(mapping_, size_);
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
  buffer.size_ = static_cast<std::size_t>(st.st_size);
  constexpr std::size_t kMapThreshold = std::size_t{1} << 20;
  if (buffer.size_ >= kMapThreshold) {
    void* mapping = ::mmap(nullptr, buffer.size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (mapping != MAP_FAILED) {
      buffer.mapping_ = mapping;
      buffer.data_ = static_cast<const std::byte*>(mapping);
      return buffer;
    }
  }
  // new T[n] without () leaves the bytes uninitialised: no wasted memset of a large buffer.
  buffer.owned_.reset(new std::byte[buffer.size_ == 0 ? 1 : buffer.size_]);
  buffer.data_ = buffer.owned_.get();
  std::size_t done = 0;
  while (done < buffer.size_) {
    const ssize_t got = ::read(fd, buffer.owned_.get() + done, buffer.size_ - done);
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
