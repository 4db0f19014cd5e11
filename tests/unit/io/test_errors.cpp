// Malformed input: every case throws one IoError naming the file, the place and the problem.
#include <gtest/gtest.h>

#include <cstring>

#include "io_test_util.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/io/ply.hpp"
#include "meshlod/io/stl.hpp"

namespace meshlod::test {
namespace {

const char* kPlyHeader3 =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

TEST(IoErrors, MissingFileAndDirectory) {
  TempDir dir;
  expect_io_error([&] { (void)read_mesh(dir / "nothing.obj"); }, {"nothing.obj", "cannot open file", "No such file"});
  std::filesystem::create_directory(dir / "sub.ply");
  expect_io_error([&] { (void)read_mesh(dir / "sub.ply"); }, {"sub.ply", "is a directory"});
}

TEST(IoErrors, EmptyFileOfEveryFormat) {
  TempDir dir;
  for (const char* ext : {"obj", "ply", "off", "stl", "gltf", "glb", "xyz"}) {
    const auto path = dir / (std::string("empty.") + ext);
    write_text(path, "");
    expect_io_error([&] { (void)read_mesh(path); }, {path.string(), "empty file"});
  }
}

TEST(IoErrors, UnknownFormat) {
  expect_io_error([] { (void)read_mesh_from_memory(bytes_of("hello"), FileFormat::automatic, "what.bin"); },
                  {"what.bin", "unknown file format"});
}

TEST(IoErrors, TruncatedBinaryPly) {
  std::string bytes = write_ply(generate::icosphere(1), {});
  bytes.resize(bytes.size() - 7);
  const std::string message = expect_io_error([&] { (void)parse(bytes, FileFormat::ply); },
                                              {"mem.ply: byte ", "truncated file", "face element"});
  EXPECT_EQ(message.find(":0:"), std::string::npos);
  // Cut inside the vertices.
  bytes.resize(bytes.find("end_header\n") + 11 + 20);
  // Cut inside the vertices: the declared counts no longer fit, which is found before anything is read.
  expect_io_error([&] { (void)parse(bytes, FileFormat::ply); }, {"mem.ply:4:", "bytes remain in the file"});
}

TEST(IoErrors, HeaderClaimingATrillionElementsIsRejectedBeforeAllocating) {
  expect_io_error(
      [] {
        (void)parse("ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n"
                    "property float y\nproperty float z\nend_header\n\1\2\3",
                    FileFormat::ply, {.max_elements = std::uint64_t{1} << 62});
      },
      {"mem.ply:3:", "1000000000000 vertex elements need at least 12 bytes each, but only 3 bytes remain"});
  expect_io_error([] { (void)parse(std::string(kPlyHeader3).replace(30, 1, "9") + "0 0 0", FileFormat::ply); },
                  {"mem.ply:3:"});
  expect_io_error([] { (void)parse("OFF\n1000000000000 1 0\n0 0 0\n", FileFormat::off); },
                  {"mem.off:2:", "exceed the limit"});
  expect_io_error(
      [] { (void)parse("OFF\n100000 1 0\n0 0 0\n", FileFormat::off); },
      {"mem.off:2:", "100000 vertices need at least 6 bytes each"});
  std::string stl(84, '\0');
  const std::uint32_t count = 0xffffffffu;
  std::memcpy(stl.data() + 80, &count, 4);
  expect_io_error([&] { (void)parse(stl, FileFormat::stl); },
                  {"mem.stl: byte 80:", "truncated binary STL", "4294967295 triangles"});
}

TEST(IoErrors, BinaryStlWhoseHeaderLiesAboutItsSize) {
  std::string bytes = write_stl(generate::cube(1), {});
  const std::uint32_t count = 13;  // one more than there is
  std::memcpy(bytes.data() + 80, &count, 4);
  expect_io_error([&] { (void)parse(bytes, FileFormat::stl); }, {"mem.stl: byte 80:", "announces 13 triangles"});
}

TEST(IoErrors, IndexOutOfRange) {
  expect_io_error([] { (void)parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", FileFormat::obj); },
                  {"mem.obj:4:", "vertex index 4 is out of range"});
  expect_io_error([] { (void)parse("v 0 0 0\nf 1 2 -2\n", FileFormat::obj); }, {"mem.obj:2:", "relative vertex"});
  expect_io_error([] { (void)parse("v 0 0 0\nf 0 1 1\n", FileFormat::obj); }, {"mem.obj:2:", "index 0"});
  expect_io_error([] { (void)parse("v 0 0 0\nv 0 0 0\nv 0 0 0\nvt 0 0\nf 1/2 2/1 3/1\n", FileFormat::obj); },
                  {"mem.obj:5:", "texture coordinate index 2"});
  expect_io_error([] { (void)parse(std::string(kPlyHeader3) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", FileFormat::ply); },
                  {"mem.ply:13:", "vertex index 3 is out of range"});
  expect_io_error([] { (void)parse("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", FileFormat::off); },
                  {"mem.off:6:", "vertex index 7"});
  std::string ply = write_ply(generate::cube(1), {});
  ply[ply.size() - 1] = 100;  // last index's high byte (little-endian int) -> a huge index
  expect_io_error([&] { (void)parse(ply, FileFormat::ply); }, {"mem.ply: byte ", "out of range"});
}

TEST(IoErrors, NonFiniteCoordinates) {
  expect_io_error([] { (void)parse("v 0 0 0\nv nan 0 0\n", FileFormat::obj); },
                  {"mem.obj:2:", "non-finite vertex x coordinate"});
  expect_io_error([] { (void)parse("v 0 0 inf\n", FileFormat::obj); }, {"mem.obj:1:", "non-finite"});
  expect_io_error([] { (void)parse("OFF\n3 0 0\n0 0 0\n1 -inf 0\n0 1 0\n", FileFormat::off); },
                  {"mem.off:4:", "non-finite"});
  expect_io_error([] { (void)parse(std::string(kPlyHeader3) + "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", FileFormat::ply); },
                  {"mem.ply:11:", "non-finite"});
  IndexedMesh mesh = generate::cube(1);
  std::string ply = write_ply(mesh, {});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::size_t body = ply.find("end_header\n") + 11;
  std::memcpy(ply.data() + body + 12 * 2 + 4, &nan, 4);  // y of vertex 2
  expect_io_error([&] { (void)parse(ply, FileFormat::ply); },
                  {"mem.ply: byte " + std::to_string(body + 24), "vertex 2 has a non-finite coordinate"});
  std::string stl = write_stl(mesh, {});
  std::memcpy(stl.data() + 84 + 50 + 12 + 12 + 8, &nan, 4);
  expect_io_error([&] { (void)parse(stl, FileFormat::stl); }, {"mem.stl: byte 158:", "triangle 1"});
}

TEST(IoErrors, UnknownPlyTypeAndBadHeaders) {
  expect_io_error(
      [] { (void)parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n", FileFormat::ply); },
      {"mem.ply:4:", "unknown PLY type 'float128'"});
  expect_io_error([] { (void)parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty list float int x\nend_header\n",
                                   FileFormat::ply); },
                  {"mem.ply:4:", "not an integer type"});
  expect_io_error([] { (void)parse("ply\nformat binary_middle_endian 1.0\nend_header\n", FileFormat::ply); },
                  {"mem.ply:2:", "unknown PLY format"});
  expect_io_error([] { (void)parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", FileFormat::ply); },
                  {"mem.ply:5:", "without 'end_header'"});
  expect_io_error([] { (void)parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
                                   FileFormat::ply); },
                  {"mem.ply:3:", "lacks an x, y or z"});
  expect_io_error([] { (void)parse("plx\n", FileFormat::ply); }, {"mem.ply:1:", "not a PLY file"});
}

TEST(IoErrors, TruncatedTextFiles) {
  expect_io_error([] { (void)parse(std::string(kPlyHeader3) + "0 0 0\n1 0", FileFormat::ply); },
                  {"mem.ply:11:", "found the end of the file"});
  expect_io_error([] { (void)parse("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1", FileFormat::off); },
                  {"mem.off:6:", "face with 3 corners is truncated"});
  expect_io_error([] { (void)parse("solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n", FileFormat::stl); },
                  {"mem.stl:5:", "expected 'vertex', found the end of the file"});
  expect_io_error([] { (void)parse("v 1 2\n", FileFormat::obj); }, {"mem.obj:1:", "vertex z coordinate"});
  expect_io_error([] { (void)parse("v 1 2 3\nf 1 x 3\n", FileFormat::obj); }, {"mem.obj:2:", "found 'x'"});
  expect_io_error([] { (void)parse("OFF\n", FileFormat::off); }, {"mem.off:2:", "vertex count"});
  expect_io_error([] { (void)parse("NOPE\n", FileFormat::off); }, {"mem.off:1:", "not an OFF file"});
  expect_io_error([] { (void)parse("OFF BINARY\n", FileFormat::off); }, {"mem.off:1:", "binary OFF"});
}

TEST(IoErrors, MalformedGltf) {
  expect_io_error([] { (void)parse("{\"asset\":", FileFormat::gltf); }, {"mem.gltf: ", "invalid glTF"});
  expect_io_error([] { (void)parse("glTF\2\0\0\0", FileFormat::glb); }, {"mem.glb: ", "invalid glTF"});
  // An accessor larger than its buffer view.
  const std::string bad =
      R"({"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
      "buffers":[{"byteLength":12,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAA"}],
      "bufferViews":[{"buffer":0,"byteLength":12}],
      "accessors":[{"bufferView":0,"componentType":5126,"count":1000,"type":"VEC3"}]})";
  expect_io_error([&] { (void)parse(bad, FileFormat::gltf); }, {"mem.gltf: ", "exceeds its bufferView"});
  // External buffers cannot be read from memory.
  const std::string external =
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"/etc/passwd"}]})";
  expect_io_error([&] { (void)parse(external, FileFormat::gltf); }, {"mem.gltf: ", "invalid glTF"});
}

}  // namespace
}  // namespace meshlod::test
