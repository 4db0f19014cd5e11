#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace meshlod {

/// Root of every exception meshlod throws across its API.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Where in a file a problem was found: a 1-based line for text formats, a byte offset for binary ones.
struct FileLocation {
  std::optional<std::uint64_t> line;
  std::optional<std::uint64_t> byte_offset;
};

/// A file could not be read or written: names the file, the place and the problem.
/// what() reads "PATH:LINE: REASON" or "PATH: byte OFFSET: REASON".
class IoError : public Error {
 public:
  IoError(std::string path, FileLocation where, std::string reason);

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const FileLocation& where() const { return where_; }
  [[nodiscard]] const std::string& reason() const { return reason_; }

 private:
  std::string path_;
  FileLocation where_;
  std::string reason_;
};

/// Arguments that violate a documented precondition (an index out of range, a non-triangle face where triangles
/// are required, a negative tolerance).
class InvalidInput : public Error {
 public:
  using Error::Error;
};

/// The mesh's topology does not allow the operation (a non-manifold mesh given to an algorithm that needs a
/// manifold).
class TopologyError : public Error {
 public:
  using Error::Error;
};

/// The caller's progress callback asked to stop.
class Cancelled : public Error {
 public:
  Cancelled() : Error("cancelled") {}
};

}  // namespace meshlod
