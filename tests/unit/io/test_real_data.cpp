// Every mesh of the real-world data sets (scripts/fetch-data.sh: CGAL's OFF meshes, assimp's test models) either
// loads into a consistent mesh or fails with a clear IoError: no crash, no other exception, no hang (ctest's
// timeout). Skipped when the cache is absent. ctest label: integration.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>

#include "io_test_util.hpp"

namespace meshlod::test {
namespace {

namespace fs = std::filesystem;

fs::path cache_dir() {
  if (const char* env = std::getenv("MESHLOD_DATA_CACHE")) return env;
  if (const char* home = std::getenv("HOME")) return fs::path(home) / ".cache" / "meshlod";
  return {};
}

std::vector<fs::path> files_under(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return files;
  for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

struct Tally {
  int loaded = 0, rejected = 0;
};

/// Reads one file; returns false (after a test failure) for anything but success or IoError.
void check_file(const fs::path& path, const ReadOptions& options, Tally& tally, bool verbose) {
  const auto start = std::chrono::steady_clock::now();
  try {
    const IndexedMesh mesh = read_mesh(path, options);
    check_consistent(mesh);
    ++tally.loaded;
    if (verbose) std::printf("  ok   %s: %zu vertices, %zu faces\n", path.c_str(), mesh.vertex_count(), mesh.face_count());
  } catch (const IoError& e) {
    ++tally.rejected;
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    if (verbose) std::printf("  err  %s\n", e.what());
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": unexpected exception: " << e.what();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 20.0) << path << " took " << seconds << " s";
}

bool has_mesh_extension(const fs::path& p) { return format_from_path(p) != FileFormat::automatic; }

TEST(RealData, CgalMeshesLoad) {
  const auto files = files_under(cache_dir() / "cgal");
  if (files.empty()) GTEST_SKIP() << "no data: run scripts/fetch-data.sh";
  Tally tally;
  for (const auto& f : files) check_file(f, {}, tally, false);
  std::printf("CGAL: %d loaded, %d rejected with IoError, of %zu\n", tally.loaded, tally.rejected, files.size());
  // The CGAL set is curated OFF: nearly everything must load.
  EXPECT_GE(tally.loaded, static_cast<int>(files.size()) * 9 / 10);
}

TEST(RealData, AssimpModelsOfOurFormatsLoadOrFailClearly) {
  const auto files = files_under(cache_dir() / "assimp");
  if (files.empty()) GTEST_SKIP() << "no data: run scripts/fetch-data.sh";
  Tally tally;
  for (const auto& f : files) {
    if (has_mesh_extension(f)) check_file(f, {}, tally, true);
  }
  std::printf("assimp (our extensions): %d loaded, %d rejected with IoError\n", tally.loaded, tally.rejected);
  EXPECT_GT(tally.loaded, 0);
}

TEST(RealData, EveryAssimpFileThroughContentDetection) {
  // Images, scene formats we do not read, binaries: content detection must reject them cleanly, and whatever it
  // recognises must parse or fail with an IoError.
  const auto files = files_under(cache_dir() / "assimp");
  if (files.empty()) GTEST_SKIP() << "no data: run scripts/fetch-data.sh";
  Tally tally;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    try {
      const IndexedMesh mesh = read_mesh_from_memory(bytes_of(bytes), FileFormat::automatic, f.string());
      check_consistent(mesh);
      ++tally.loaded;
    } catch (const IoError&) {
      ++tally.rejected;
    } catch (const std::exception& e) {
      ADD_FAILURE() << f << ": unexpected exception: " << e.what();
    }
  }
  std::printf("assimp (all files, detected by content): %d loaded, %d rejected\n", tally.loaded, tally.rejected);
}

TEST(RealData, CgalMeshesKeepPolygons) {
  const auto files = files_under(cache_dir() / "cgal");
  if (files.empty()) GTEST_SKIP() << "no data: run scripts/fetch-data.sh";
  Tally tally;
  for (const auto& f : files) check_file(f, {.keep_polygons = true}, tally, false);
  EXPECT_GE(tally.loaded, static_cast<int>(files.size()) * 9 / 10);
}

}  // namespace
}  // namespace meshlod::test
