// FileBuffer returns a file's bytes exactly on each of its paths: a heap buffer below 4 MiB, a huge-page buffer from
// 4 MiB, and from 32 MiB two halves read side by side (or one, when TBB may use one thread).
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <cstdint>
#include <cstring>
#include <string>

#include "io/detail/file_buffer.hpp"
#include "io_test_util.hpp"

namespace meshlod::test {
namespace {

using io_detail::FileBuffer;

/// Bytes that differ from those at any other offset of a different 2 MiB block and page: a piece read to the wrong
/// place shows.
std::string patterned(std::size_t size) {
  std::string s(size, '\0');
  std::uint64_t x = 0x9e3779b97f4a7c15;
  for (std::size_t i = 0; i < size; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    s[i] = static_cast<char>(x);
  }
  return s;
}

void expect_read_exactly(const std::filesystem::path& path, const std::string& content) {
  const FileBuffer buffer = FileBuffer::read(path);
  const auto bytes = buffer.bytes();
  ASSERT_EQ(bytes.size(), content.size());
  EXPECT_EQ(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), content);
}

TEST(FileBuffer, ReadsEverySizeExactly) {
  TempDir dir;
  // Empty, heap buffer, huge-page buffer read by one thread, by two (with an odd end).
  for (const std::size_t size : {std::size_t{0}, std::size_t{1000}, (std::size_t{5} << 20) + 3,
                                 (std::size_t{40} << 20) + 12345}) {
    const std::string content = patterned(size);
    const auto path = dir / ("f" + std::to_string(size));
    write_text(path, content);
    expect_read_exactly(path, content);
  }
}

TEST(FileBuffer, ReadsALargeFileInOnePieceUnderAOneThreadLimit) {
  TempDir dir;
  const std::string content = patterned((std::size_t{33} << 20) + 7);
  const auto path = dir / "large";
  write_text(path, content);
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  expect_read_exactly(path, content);
}

TEST(FileBuffer, MovedBufferKeepsItsBytes) {
  TempDir dir;
  const std::string content = patterned(std::size_t{6} << 20);
  const auto path = dir / "moved";
  write_text(path, content);
  FileBuffer a = FileBuffer::read(path);
  FileBuffer b = std::move(a);
  EXPECT_TRUE(a.bytes().empty());
  ASSERT_EQ(b.bytes().size(), content.size());
  EXPECT_EQ(std::memcmp(b.bytes().data(), content.data(), content.size()), 0);
  a = std::move(b);
  ASSERT_EQ(a.bytes().size(), content.size());
  EXPECT_EQ(std::memcmp(a.bytes().data(), content.data(), content.size()), 0);
}

}  // namespace
}  // namespace meshlod::test
