#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <span>
#include <string>
#include <string_view>

#include "meshlod/io/mesh_io.hpp"

namespace meshlod::test {

inline std::span<const std::byte> bytes_of(std::string_view s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

/// Parses in-memory file content; the name in errors is "mem.<format>".
inline IndexedMesh parse(std::string_view content, FileFormat format, const ReadOptions& options = {}) {
  return read_mesh_from_memory(bytes_of(content), format, std::string("mem.") + format_name(format), options);
}

/// Runs `f`, expects an IoError whose message contains every given fragment; returns the message.
template <typename F>
std::string expect_io_error(F&& f, std::initializer_list<std::string_view> fragments) {
  try {
    f();
  } catch (const IoError& e) {
    const std::string message = e.what();
    for (std::string_view fragment : fragments) {
      EXPECT_NE(message.find(fragment), std::string::npos) << "message: " << message << "\nmissing: " << fragment;
    }
    return message;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected IoError, got another exception: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected IoError, nothing was thrown";
  return {};
}

/// A scratch directory removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string leaf = "meshlod_io_" + std::to_string(::getpid()) + "_" + (info ? std::string(info->name()) : "x");
    for (char& c : leaf) {
      if (c == '<' || c == '>' || c == ',' || c == ' ' || c == '/') c = '_';
    }
    path_ = std::filesystem::temp_directory_path() / leaf;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::filesystem::path& path, std::string_view content) {
  std::ofstream out(path, std::ios::binary);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace meshlod::test
