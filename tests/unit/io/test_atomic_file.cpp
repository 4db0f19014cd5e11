// Atomic writes: the target is replaced only by a complete file; any failure leaves it untouched.
#include "meshlod/io/atomic_file.hpp"

#include <sys/stat.h>

#include <gtest/gtest.h>

#include "io_test_util.hpp"
#include "meshlod/core/generators.hpp"

namespace meshlod::test {
namespace {

std::size_t count_entries(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, CommitReplacesTheTargetAndKeepsItsMode) {
  TempDir dir;
  const auto path = dir / "out.txt";
  write_text(path, "old");
  std::filesystem::permissions(path, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write |
                                         std::filesystem::perms::group_read);
  {
    AtomicFile file(path);
    EXPECT_EQ(file.temp_path().parent_path(), path.parent_path());
    file.write("new ");
    file.write("content");
    EXPECT_EQ(read_text(path), "old");  // not yet
    file.commit();
  }
  EXPECT_EQ(read_text(path), "new content");
  EXPECT_EQ(std::filesystem::status(path).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write |
                std::filesystem::perms::group_read);
  EXPECT_EQ(count_entries(dir.path()), 1u);
}

// A new file gets what open(2) would give it, 0666 less the umask, like every other tool's output.
TEST(AtomicFile, ANewFileFollowsTheUmask) {
  TempDir dir;
  const mode_t previous = ::umask(027);
  const auto path = dir / "new.txt";
  write_file_atomically(path, "x");
  ::umask(previous);
  EXPECT_EQ(static_cast<unsigned>(std::filesystem::status(path).permissions() & std::filesystem::perms::all), 0640u);
}

TEST(AtomicFile, AnExceptionWhileWritingLeavesTheExistingFileUntouched) {
  TempDir dir;
  const auto path = dir / "mesh.obj";
  write_text(path, "precious");
  std::filesystem::path temp;
  try {
    AtomicFile file(path);
    temp = file.temp_path();
    file.write("half of a new fi");
    throw std::runtime_error("encoder failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read_text(path), "precious");
  EXPECT_FALSE(std::filesystem::exists(temp));
  EXPECT_EQ(count_entries(dir.path()), 1u);
}

TEST(AtomicFile, WriteMeshOfAnInvalidMeshLeavesTheExistingFileUntouched) {
  TempDir dir;
  const auto path = dir / "mesh.ply";
  write_text(path, "precious");
  IndexedMesh broken = generate::cube(1);
  broken.indices[5] = 1000;
  EXPECT_THROW(write_mesh(broken, path), InvalidInput);
  EXPECT_EQ(read_text(path), "precious");
  EXPECT_EQ(count_entries(dir.path()), 1u);
}

TEST(AtomicFile, AFailedRenameRemovesTheTemporary) {
  TempDir dir;
  // The target is a non-empty directory: rename() fails, the directory and its content stay.
  const auto target = dir / "taken.stl";
  std::filesystem::create_directory(target);
  write_text(target / "inside", "x");
  expect_io_error([&] { write_mesh(generate::cube(1), target); }, {"taken.stl", "cannot replace the file"});
  EXPECT_TRUE(std::filesystem::is_directory(target));
  EXPECT_EQ(read_text(target / "inside"), "x");
  EXPECT_EQ(count_entries(dir.path()), 1u);
}

TEST(AtomicFile, MissingDirectoryAndUnknownExtension) {
  TempDir dir;
  expect_io_error([&] { write_mesh(generate::cube(1), dir / "no" / "such" / "dir.obj"); },
                  {"dir.obj", "cannot create a temporary file"});
  expect_io_error([&] { write_mesh(generate::cube(1), dir / "mesh.xyz"); }, {"mesh.xyz", "extension '.xyz'"});
}

}  // namespace
}  // namespace meshlod::test
