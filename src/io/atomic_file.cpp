#include "meshlod/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "meshlod/core/error.hpp"

namespace meshlod {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what, int err) {
  throw IoError(path.string(), {}, what + ": " + std::strerror(err));
}

// The mode open(2) would give a new file: 0666 less the umask. The umask is read from /proc because umask(2) can
// only be read by changing it, which races with other threads creating files; without /proc, mkstemp's private
// 0600 is kept (never more permissive than the user asked for).
mode_t new_file_mode() {
  std::FILE* status = std::fopen("/proc/self/status", "r");
  if (status == nullptr) return 0600;
  char line[256];
  mode_t mode = 0600;
  while (std::fgets(line, sizeof line, status) != nullptr) {
    unsigned mask = 0;
    if (std::sscanf(line, "Umask: %o", &mask) == 1) {
      mode = static_cast<mode_t>(0666 & ~mask);
      break;
    }
  }
  std::fclose(status);
  return mode;
}

// Makes the rename itself durable: without syncing the directory, a crash can leave the old name pointing at the
// old file even though the new contents were flushed. Best effort: some file systems refuse fsync on directories.
void sync_directory(const std::filesystem::path& dir) noexcept {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

std::filesystem::path directory_of(const std::filesystem::path& file) {
  std::filesystem::path dir = file.parent_path();
  return dir.empty() ? std::filesystem::path(".") : dir;
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  const std::filesystem::path dir = directory_of(target_);
  // Built with append(): GCC 12 gives a false -Wrestrict on `"." + std::string`.
  std::string leaf(".");
  leaf.append(target_.filename().string()).append(".tmp-XXXXXX");
  std::string pattern = (dir / leaf).string();
  fd_ = ::mkstemp(pattern.data());
  if (fd_ < 0) fail(target_, "cannot create a temporary file in " + dir.string(), errno);
  temp_ = pattern;
  // mkstemp creates the file 0600: give it the target's mode, or what a plain open() would give a new file.
  struct stat st {};
  const mode_t mode = ::stat(target_.c_str(), &st) == 0 ? (st.st_mode & 07777) : new_file_mode();
  ::fchmod(fd_, mode);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  if (!temp_.empty()) {
    ::unlink(temp_.c_str());
    temp_.clear();
  }
}

void AtomicFile::write(std::string_view bytes) {
  if (fd_ < 0) throw IoError(target_.string(), {}, "write after commit or failure");
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      discard();
      fail(target_, "cannot write", err);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

void AtomicFile::commit() {
  if (fd_ < 0) throw IoError(target_.string(), {}, "commit after commit or failure");
  if (::fsync(fd_) != 0) {
    const int err = errno;
    discard();
    fail(target_, "cannot flush to disk", err);
  }
  if (::close(fd_) != 0) {
    fd_ = -1;
    const int err = errno;
    discard();
    fail(target_, "cannot close", err);
  }
  fd_ = -1;
  if (::rename(temp_.c_str(), target_.c_str()) != 0) {
    const int err = errno;
    discard();
    fail(target_, "cannot replace the file", err);
  }
  committed_ = true;
  sync_directory(directory_of(target_));
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
}

}  // namespace meshlod
