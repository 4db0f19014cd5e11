#include "io/detail/file_buffer.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <system_error>
#include <thread>

#include "io/detail/common.hpp"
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

/// Reads bytes [begin, end) of the file at their offsets into `target`; returns how many were read (fewer when the
/// file shrank meanwhile) and sets `error` to the errno of a failed read.
std::size_t read_range(int fd, std::byte* target, std::size_t begin, std::size_t end, int& error) {
  std::size_t done = begin;
  while (done < end) {
    const ssize_t got = ::pread(fd, target + done, end - done, static_cast<off_t>(done));
    if (got < 0) {
      if (errno == EINTR) continue;
      error = errno;
      break;
    }
    if (got == 0) break;  // the file shrank while we read it
    done += static_cast<std::size_t>(got);
  }
  return done - begin;
}

/// Reads the first `size` bytes of the file into `target`; returns how many there were (the file may have shrunk:
/// then what was read is parsed). A large file is read in two halves side by side when TBB may use two threads
/// (a task_arena or global_control limits it): the copy out of the page cache and the first touch of the buffer's
/// fresh pages are most of the read's time, and they go twice as fast on two cores.
std::size_t read_into(int fd, std::byte* target, std::size_t size, const std::filesystem::path& path) {
  constexpr std::size_t kHuge = std::size_t{2} << 20, kSplitFrom = std::size_t{32} << 20;
  std::size_t half = 0;  // where the second thread's part starts (0: no second thread)
  if (size >= kSplitFrom && allowed_threads() >= 2) half = size / 2 / kHuge * kHuge;
  int error = 0, error_second = 0;
  std::size_t got_second = 0;
  std::jthread second;
  if (half != 0) {
    try {
      second = std::jthread([&] { got_second = read_range(fd, target, half, size, error_second); });
    } catch (const std::system_error&) {
      half = 0;  // no thread to be had: read it all here
    }
  }
  const std::size_t first_end = half != 0 ? half : size;
  const std::size_t got = read_range(fd, target, 0, first_end, error);
  if (second.joinable()) second.join();
  if (error == 0 && got == first_end) error = error_second;
  if (error != 0) fail(path, "cannot read file", error);
  return got == first_end && half != 0 ? half + got_second : got;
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
  buffer.size_ = read_into(fd, target, size, path);
  return buffer;
}

}  // namespace meshlod::io_detail
