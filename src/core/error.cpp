#include "meshlod/core/error.hpp"

#include <utility>

namespace meshlod {
namespace {

std::string format_message(const std::string& path, const FileLocation& where, const std::string& reason) {
  std::string message = path;
  if (where.line) {
    message += ":" + std::to_string(*where.line);
  } else if (where.byte_offset) {
    message += ": byte " + std::to_string(*where.byte_offset);
  }
  return message + ": " + reason;
}

}  // namespace

IoError::IoError(std::string path, FileLocation where, std::string reason)
    : Error(format_message(path, where, reason)),
      path_(std::move(path)),
      where_(where),
      reason_(std::move(reason)) {}

}  // namespace meshlod
