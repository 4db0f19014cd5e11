#include "meshlod/core/error.hpp"

#include <utility>

#include <fmt/format.h>

namespace meshlod {
namespace {

std::string format_message(const std::string& path, const FileLocation& where, const std::string& reason) {
  if (where.line) return fmt::format("{}:{}: {}", path, *where.line, reason);
  if (where.byte_offset) return fmt::format("{}: byte {}: {}", path, *where.byte_offset, reason);
  return fmt::format("{}: {}", path, reason);
}

}  // namespace

IoError::IoError(std::string path, FileLocation where, std::string reason)
    : Error(format_message(path, where, reason)),
      path_(std::move(path)),
      where_(where),
      reason_(std::move(reason)) {}

}  // namespace meshlod
