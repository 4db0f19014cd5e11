// Out-of-core clustering and simplification from a binary PLY: equal to the in-core cluster method on the same grid,
// independent of the chunk size and the byte order, polygons fanned, and clear errors for bad files.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/io/mesh_io.hpp"
#include "meshlod/simplify/out_of_core.hpp"
#include "meshlod/simplify/simplify.hpp"

namespace meshlod {
namespace {

namespace fs = std::filesystem;

// A file in the temporary directory, removed at the end of the test.
struct TempFile {
  fs::path path;
  explicit TempFile(const std::string& name)
      : path(fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()) + ".ply")) {}  // runs may overlap
  ~TempFile() { fs::remove(path); }
  void write(const std::string& bytes) const { std::ofstream(path, std::ios::binary) << bytes; }
};

// The bumpy trefoil with its positions rounded to float, so that the file (float x, y, z) holds them exactly.
IndexedMesh float_mesh() {
  IndexedMesh mesh = generate::trefoil();
  for (Vec3& p : mesh.positions) p = p.cast<float>().cast<double>();
  return mesh;
}

std::string ply_bytes(const IndexedMesh& mesh, bool big_endian) {
  return write_mesh_to_memory(mesh, FileFormat::ply, {.binary = true, .big_endian = big_endian});
}

// A mesh's triangles by corner positions, each rotated to start at its smallest corner (orientation kept), sorted:
// equal for two meshes that differ only in vertex and face order.
using PositionTriangle = std::array<std::array<double, 3>, 3>;
std::vector<PositionTriangle> triangles_by_position(const IndexedMesh& mesh) {
  std::vector<PositionTriangle> out;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    PositionTriangle t;
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = mesh.positions[mesh.indices[3 * f + k]];
      t[k] = {p.x(), p.y(), p.z()};
    }
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(OutOfCore, ClusteringEqualsInCoreClusterOnTheSameGridForAnyChunkSize) {
  const IndexedMesh input = float_mesh();
  const TempFile file("ooc_equal");
  file.write(ply_bytes(input, false));

  // In core: the error-bound grid (cell = max_error / √3, origin at the box corner); target 1 so the bound rules.
  const double max_error = 0.02 * input.bounding_box().diagonal();
  IndexedMesh in_core = input;
  const SimplifyResult r = simplify(in_core, {.method = SimplifyMethod::cluster, .target_faces = 1,
                                              .max_error = max_error, .error_is_absolute = true});
  ASSERT_EQ(r.stop_reason, StopReason::max_error);
  ASSERT_GT(in_core.face_count(), 500u);
  const auto expected = triangles_by_position(in_core);

  // 64 bytes is below one face's 13: every element straddles a chunk boundary somewhere.
  for (const std::size_t chunk : {std::size_t{64}, std::size_t{4} << 20}) {
    IndexedMesh streamed;
    const OutOfCoreResult s =
        cluster_out_of_core(file.path, streamed, {.cell_size = max_error / std::sqrt(3.0), .chunk_bytes = chunk});
    EXPECT_EQ(s.input_vertices, input.vertex_count());
    EXPECT_EQ(s.input_faces, input.face_count());
    EXPECT_EQ(streamed.vertex_count(), in_core.vertex_count()) << "chunk " << chunk;
    EXPECT_EQ(triangles_by_position(streamed), expected) << "chunk " << chunk;
    EXPECT_NEAR(s.error_absolute, max_error, 1e-12 * max_error);
  }
}

TEST(OutOfCore, BigEndianFileGivesTheSameMesh) {
  const IndexedMesh input = float_mesh();
  const TempFile little("ooc_little"), big("ooc_big");
  little.write(ply_bytes(input, false));
  big.write(ply_bytes(input, true));
  IndexedMesh a, b;
  const OutOfCoreSettings settings{.cluster_faces = 2000, .chunk_bytes = 777};
  const OutOfCoreResult ra = cluster_out_of_core(little.path, a, settings);
  const OutOfCoreResult rb = cluster_out_of_core(big.path, b, settings);
  EXPECT_EQ(ra.cell_size, rb.cell_size);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.indices, b.indices);
  // The grid search aims at cluster_faces; a closed surface gives about two faces per occupied cell.
  EXPECT_NEAR(static_cast<double>(a.face_count()), 2000.0, 400.0);
}

TEST(OutOfCore, SimplifiesToTheTargetWithPairContraction) {
  const IndexedMesh input = float_mesh();
  const TempFile file("ooc_pair");
  file.write(ply_bytes(input, false));
  IndexedMesh out;
  const OutOfCoreResult r = simplify_out_of_core(file.path, out, {.simplify = {.target_faces = 1000}});
  EXPECT_GT(r.clustered_faces, 1000u);
  EXPECT_LE(out.face_count(), 1001u);
  EXPECT_GE(out.face_count(), 1000u);
  EXPECT_EQ(r.output_faces, out.face_count());
  EXPECT_EQ(r.stop_reason, StopReason::target_faces);
  EXPECT_GT(r.in_core.collapses, 0u);
  // The error is the clustering bound plus the in-core stage's, both relative to the input's diagonal.
  EXPECT_NEAR(r.error * r.diagonal, std::sqrt(3.0) * r.cell_size + r.in_core.error_absolute, 1e-12);
  EXPECT_GT(r.triangles_per_second, 0.0);
  EXPECT_GT(r.peak_rss_bytes, 0u);
}

TEST(OutOfCore, AMaximumErrorAloneGovernsTheStop) {
  const IndexedMesh input = float_mesh();
  const TempFile file("ooc_error");
  file.write(ply_bytes(input, false));
  IndexedMesh out;
  const double max_error = 0.02;
  const OutOfCoreResult r = simplify_out_of_core(file.path, out, {.simplify = {.max_error = max_error}});
  // No face target: not stopped at half the faces (the default when nothing is asked), and within the budget.
  EXPECT_LT(out.face_count(), input.face_count() / 4);
  EXPECT_LE(r.error, max_error * (1 + 1e-9));
  EXPECT_NE(r.stop_reason, StopReason::target_ratio);
}

// A header and body written by hand: double positions, int list counts, a quad and a triangle.
std::string polygon_file() {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty double x\nproperty double y\n"
      "property double z\nproperty uchar flag\nelement face 2\nproperty int flags\nproperty list int uint "
      "vertex_indices\nend_header\n";
  const auto put = [&](const auto& value) { s.append(reinterpret_cast<const char*>(&value), sizeof value); };
  const double xyz[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 1}};
  for (const auto& p : xyz) put(p[0]), put(p[1]), put(p[2]), put(std::uint8_t{7});
  put(std::int32_t{0}), put(std::int32_t{4});
  for (const std::uint32_t i : {0u, 1u, 2u, 3u}) put(i);
  put(std::int32_t{0}), put(std::int32_t{3});
  for (const std::uint32_t i : {1u, 4u, 2u}) put(i);
  return s;
}

TEST(OutOfCore, PolygonsAreFannedAndExtraPropertiesSkipped) {
  const TempFile file("ooc_polygons");
  file.write(polygon_file());
  IndexedMesh out;
  const OutOfCoreResult r = cluster_out_of_core(file.path, out, {.cell_size = 0.1, .chunk_bytes = 64});
  EXPECT_EQ(r.input_faces, 3u);
  ASSERT_EQ(out.face_count(), 3u);
  // Each vertex is alone in its cell: the representative of a cell with one vertex clamps to that cell.
  IndexedMesh expected;
  expected.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 1}};
  expected.indices = {0, 1, 2, 0, 2, 3, 1, 4, 2};
  const auto got = triangles_by_position(out);
  const auto want = triangles_by_position(expected);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t t = 0; t < got.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(got[t][k][a], want[t][k][a], std::sqrt(3.0) * 0.1);
    }
  }
}

// The IoError of cluster_out_of_core on `bytes`, or "" when none was thrown.
std::string error_of(const std::string& bytes, const std::string& name) {
  const TempFile file(name);
  file.write(bytes);
  IndexedMesh out;
  try {
    (void)cluster_out_of_core(file.path, out, {.cell_size = 0.1, .chunk_bytes = 64});
  } catch (const IoError& e) {
    EXPECT_EQ(e.path(), file.path.string());
    return e.what();
  }
  return "";
}

TEST(OutOfCore, TruncatedFilesAreReportedWithTheirByteOffset) {
  const std::string good = ply_bytes(float_mesh(), false);
  const std::size_t header = good.find("end_header\n") + 11;
  // Cut inside the vertex block: the declared counts no longer fit, found from the header (line of the element).
  const std::string early = error_of(good.substr(0, header + 100), "ooc_truncated_vertices");
  EXPECT_NE(early.find("vertex elements need at least 12 bytes each"), std::string::npos) << early;
  // Cut inside the face block (faces are variable-sized): found while reading, at the face's byte offset.
  const std::string late = error_of(good.substr(0, good.size() - 5), "ooc_truncated_faces");
  EXPECT_NE(late.find("byte "), std::string::npos) << late;
  EXPECT_NE(late.find("truncated file: face element"), std::string::npos) << late;
}

TEST(OutOfCore, LyingHeaderCountsAreRefusedBeforeAnyAllocation) {
  std::string file = polygon_file();
  const std::string faces = "element face 2\n";
  file.replace(file.find(faces), faces.size(), "element face 900000000000\n");
  const std::string message = error_of(file, "ooc_lying_faces");
  EXPECT_NE(message.find("face elements"), std::string::npos) << message;

  std::string vertices = polygon_file();
  const std::string five = "element vertex 5\n";
  vertices.replace(vertices.find(five), five.size(), "element vertex 4000000000\n");
  EXPECT_NE(error_of(vertices, "ooc_lying_vertices").find("vertex elements"), std::string::npos);

  // An index past the vertex count, and a list count past the end of the file.
  std::string index = polygon_file();
  index[index.size() - 4] = 9;
  EXPECT_NE(error_of(index, "ooc_bad_index").find("vertex index 9 is out of range"), std::string::npos);
  std::string count = polygon_file();
  count[count.size() - 16] = 0x7f;
  EXPECT_NE(error_of(count, "ooc_bad_count").find("truncated"), std::string::npos);
}

TEST(OutOfCore, AsciiAndMissingFilesAreClearErrors) {
  const std::string ascii = write_mesh_to_memory(float_mesh(), FileFormat::ply, {.binary = false});
  EXPECT_NE(error_of(ascii, "ooc_ascii").find("binary PLY only"), std::string::npos);
  IndexedMesh out;
  EXPECT_THROW((void)cluster_out_of_core("/nonexistent/mesh.ply", out), IoError);
}

}  // namespace
}  // namespace meshlod
