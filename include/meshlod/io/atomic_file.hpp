#pragma once

#include <filesystem>
#include <string_view>

/// Crash-safe file replacement: write to a temporary file in the target's directory, then rename it into place.
/// The rename is atomic on POSIX file systems, so readers see either the old file or the complete new one.
namespace meshlod {

/// A file being written. The bytes go to a temporary file beside the target; commit() moves it into place.
/// Destroying an AtomicFile that was not committed (an exception while encoding, a failed write) removes the
/// temporary and leaves any existing target untouched.
class AtomicFile {
 public:
  /// Creates the temporary file. Throws IoError (naming `target`) if it cannot be created.
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Appends bytes. Throws IoError on a short write (disk full); the target stays untouched.
  void write(std::string_view bytes);
  /// Flushes to disk, closes and renames onto the target. Throws IoError on failure, after removing the temporary.
  void commit();

  [[nodiscard]] const std::filesystem::path& target() const { return target_; }
  [[nodiscard]] const std::filesystem::path& temp_path() const { return temp_; }

 private:
  void discard() noexcept;

  std::filesystem::path target_;
  std::filesystem::path temp_;
  int fd_ = -1;
  bool committed_ = false;
};

/// Writes `bytes` to `path` through an AtomicFile. Throws IoError; on failure an existing file is untouched.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace meshlod
