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

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  std::filesystem::path dir = target_.parent_path();
  if (dir.empty()) dir = ".";
  // Built with append(): GCC 12 gives a false -Wrestrict on `"." + std::string`.
  std::string leaf(".");
  leaf.append(target_.filename().string()).append(".tmp-XXXXXX");
  std::string pattern = (dir / leaf).string();
  fd_ = ::mkstemp(pattern.data());
  if (fd_ < 0) fail(target_, "cannot create a temporary file in " + dir.string(), errno);
  temp_ = pattern;
  // mkstemp creates the file 0600: give it the target's mode, or the usual 0644 for a new file.
  struct stat st {};
  const mode_t mode = ::stat(target_.c_str(), &st) == 0 ? (st.st_mode & 07777) : 0644;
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
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
}

}  // namespace meshlod
