// A large binary PLY's vertices are decoded on a thread of their own beside its faces: the mesh, the warnings and
// the first error must be exactly those of the serial read (one thread under a tbb::global_control).
#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "io_test_util.hpp"

namespace meshlod::test {
namespace {

// 24 bytes per vertex: 400,000 vertices are 9.6 MB, above the 8 MiB from which the vertices get their own thread.
constexpr std::uint32_t kVertices = 400000;

template <typename T>
void append(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

struct PlyFile {
  std::vector<double> xyz;                        // 3 per vertex
  std::vector<std::vector<std::int32_t>> faces;  // corner lists

  std::string bytes() const {
    std::string out = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(xyz.size() / 3) +
                      "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
                      std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
    for (double v : xyz) append(out, v);
    for (const auto& f : faces) {
      append(out, static_cast<std::uint8_t>(f.size()));
      for (std::int32_t i : f) append(out, i);
    }
    return out;
  }
};

PlyFile strip_of_triangles() {
  PlyFile file;
  for (std::uint32_t v = 0; v < kVertices; ++v) {
    file.xyz.insert(file.xyz.end(), {0.5 * v, (v % 2) * 1.0, 1e-3 * (v % 7)});
  }
  for (std::int32_t v = 0; v + 2 < static_cast<std::int32_t>(kVertices); ++v) file.faces.push_back({v, v + 1, v + 2});
  return file;
}

struct Outcome {
  IndexedMesh mesh;
  std::string error, warnings;
};

Outcome read(const std::string& content, bool one_thread, bool keep_polygons = false) {
  std::optional<tbb::global_control> limit;
  if (one_thread) limit.emplace(tbb::global_control::max_allowed_parallelism, 1);
  Outcome outcome;
  ReadOptions options;
  options.keep_polygons = keep_polygons;
  options.warn = [&](const std::string& w) { outcome.warnings += w + "\n"; };
  try {
    outcome.mesh = parse(content, FileFormat::ply, options);
  } catch (const IoError& e) {
    outcome.error = e.what();
  }
  return outcome;
}

void expect_same_as_serial(const std::string& content, bool keep_polygons = false) {
  const Outcome serial = read(content, true, keep_polygons), halves = read(content, false, keep_polygons);
  EXPECT_EQ(halves.error, serial.error);
  EXPECT_EQ(halves.warnings, serial.warnings);
  EXPECT_EQ(halves.mesh.positions, serial.mesh.positions);
  EXPECT_EQ(halves.mesh.indices, serial.mesh.indices);
  EXPECT_EQ(halves.mesh.face_offsets, serial.mesh.face_offsets);
}

TEST(PlyHalves, TrianglesPolygonsAndShortFacesEqualTheSerialRead) {
  PlyFile file = strip_of_triangles();
  file.faces[1000] = {1, 2, 3, 4};
  file.faces[2000] = {5, 6};  // skipped with a warning
  std::string content = file.bytes();
  content += "xy";  // trailing bytes: a warning
  const Outcome serial = read(content, true, true);
  ASSERT_EQ(serial.error, "");
  EXPECT_EQ(serial.mesh.face_count(), file.faces.size() - 1);
  EXPECT_NE(serial.warnings.find("fewer than 3 corners"), std::string::npos);
  EXPECT_NE(serial.warnings.find("bytes after the last element"), std::string::npos);
  expect_same_as_serial(content, true);
  expect_same_as_serial(content, false);
}

TEST(PlyHalves, AVertexErrorWinsOverALaterFaceError) {
  PlyFile file = strip_of_triangles();
  file.xyz[3 * (kVertices - 5) + 1] = std::numeric_limits<double>::quiet_NaN();
  file.faces[7] = {0, 1, static_cast<std::int32_t>(kVertices)};
  const std::string content = file.bytes();
  const Outcome halves = read(content, false);
  EXPECT_NE(halves.error.find("vertex 399995 has a non-finite coordinate"), std::string::npos) << halves.error;
  expect_same_as_serial(content);
}

TEST(PlyHalves, FaceErrorsNameTheSerialReadsPlace) {
  PlyFile file = strip_of_triangles();
  file.faces[kVertices - 10] = {0, -3, 1};
  const std::string bad_index = file.bytes();
  EXPECT_NE(read(bad_index, false).error.find("vertex index -3 is out of range"), std::string::npos);
  expect_same_as_serial(bad_index);

  const std::string truncated = strip_of_triangles().bytes().substr(0, bad_index.size() - 5);
  EXPECT_NE(read(truncated, false).error.find("truncated file: face element"), std::string::npos);
  expect_same_as_serial(truncated);
}

}  // namespace
}  // namespace meshlod::test
