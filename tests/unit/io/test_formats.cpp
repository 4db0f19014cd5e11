// Every header variant and syntax form each reader accepts.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>

#include "io_test_util.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/io/ply.hpp"
#include "meshlod/io/stl.hpp"

namespace meshlod::test {
namespace {

// ---- OBJ -------------------------------------------------------------------------------------------------------

TEST(ObjReader, NegativeIndicesCornerFormsAndComments) {
  const IndexedMesh m = parse(
      "# a comment\n"
      "o thing\ng group\ns off\n"
      "v 0 0 0\nv 1 0 0\nv +1 1 0   # trailing comment\r\n"
      "vt 0 0\nvt 1 0\nvt 1 1\n"
      "vn 0 0 1\n"
      "f -3/-3/-1 -2/-2/-1 -1/-1/-1\n"
      "f 1//1 2//1 3//1\n"
      "f 1/1 2/2 3/3\n"
      "f 1 2 3\n"
      "l 1 2\n",
      FileFormat::obj);
  ASSERT_EQ(m.vertex_count(), 3u);
  ASSERT_EQ(m.face_count(), 4u);
  for (std::size_t f = 0; f < 4; ++f) EXPECT_EQ(m.triangle(f), (std::array<Index, 3>{0, 1, 2}));
  EXPECT_EQ(m.positions[2], Vec3(1, 1, 0));
  // Corners without vt/vn point at an appended default value.
  ASSERT_EQ(m.corner_uvs.indices.size(), 12u);
  EXPECT_EQ(m.corner_uvs.at_corner(2), Vec2(1, 1));
  EXPECT_EQ(m.corner_uvs.at_corner(3), Vec2(0, 0));
  EXPECT_EQ(m.corner_normals.at_corner(4), Vec3(0, 0, 1));
  EXPECT_EQ(m.corner_normals.at_corner(7), Vec3(0, 0, 0));
}

TEST(ObjReader, MtllibIsIgnoredWithAWarningAndFacesBeforeUsemtlGetADefault) {
  std::vector<std::string> warnings;
  ReadOptions options;
  options.warn = [&](const std::string& w) { warnings.push_back(w); };
  const IndexedMesh m = parse("mtllib scene.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nusemtl wood\nf 1 3 2\n",
                              FileFormat::obj, options);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("mtllib 'scene.mtl' ignored"), std::string::npos);
  EXPECT_NE(warnings[0].find("mem.obj"), std::string::npos);
  EXPECT_EQ(m.material_names, (std::vector<std::string>{"wood", "default"}));
  EXPECT_EQ(m.face_materials, (std::vector<std::int32_t>{1, 0}));
}

TEST(ObjReader, VertexColorsAndShortFaces) {
  std::vector<std::string> warnings;
  ReadOptions options;
  options.warn = [&](const std::string& w) { warnings.push_back(w); };
  const IndexedMesh m =
      parse("v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0 0 0 1\nf 1 2\nf 1 2 3\n", FileFormat::obj, options);
  ASSERT_EQ(m.colors.size(), 3u);
  EXPECT_EQ(m.colors[0], Color(1, 0, 0, 1));
  EXPECT_EQ(m.colors[1], Color(1, 1, 1, 1));
  EXPECT_EQ(m.colors[2], Color(0, 0, 1, 1));
  EXPECT_EQ(m.face_count(), 1u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("fewer than 3"), std::string::npos);
}

TEST(ObjReader, PolygonsAreTriangulatedUnlessKept) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nf 1 2 5\nf 1 2 3 4\n";
  EXPECT_EQ(parse(text, FileFormat::obj).face_count(), 3u);
  const IndexedMesh kept = parse(text, FileFormat::obj, {.keep_polygons = true});
  EXPECT_EQ(kept.face_offsets, (std::vector<Index>{0, 3, 7}));
}

TEST(ObjReader, BackslashContinuesALineAndErrorsCountPhysicalLines) {
  const IndexedMesh m = parse("v 0 0 \\\n0\nv 1 0 0\nv 1 1 0\\\r\n\nf 1 2\\\n 3\n", FileFormat::obj);
  ASSERT_EQ(m.vertex_count(), 3u);
  EXPECT_EQ(m.positions[0], Vec3(0, 0, 0));
  ASSERT_EQ(m.face_count(), 1u);
  EXPECT_EQ(m.triangle(0), (std::array<Index, 3>{0, 1, 2}));
  // A backslash that does not end the line is no continuation.
  expect_io_error([] { (void)parse("v 0 0 \\\n0\nv 1 \\ 0 0\n", FileFormat::obj); }, {"mem.obj:3:"});
}

// ---- PLY -------------------------------------------------------------------------------------------------------

TEST(PlyReader, EveryScalarTypeNameAndListCountType) {
  const char* types[] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double",
                         "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  for (const char* t : types) {
    for (const char* count : {"uchar", "uint8", "ushort", "int", "uint32", "char"}) {
      SCOPED_TRACE(std::string(t) + " / " + count);
      const std::string text = std::string("ply\nformat ascii 1.0\nelement vertex 3\nproperty ") + t +
                               " x\nproperty " + t + " y\nproperty " + t +
                               " z\nelement face 1\nproperty list " + count +
                               " int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
      const IndexedMesh m = parse(text, FileFormat::ply);
      ASSERT_EQ(m.vertex_count(), 3u);
      EXPECT_EQ(m.positions[1], Vec3(1, 0, 0));
      EXPECT_EQ(m.triangle(0), (std::array<Index, 3>{0, 1, 2}));
    }
  }
}

/// Builds a binary PLY body value by value.
struct BinaryBuilder {
  bool big;
  std::string bytes;
  template <typename T>
  BinaryBuilder& put(T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big) std::reverse(b, b + sizeof(T));
    bytes.append(b, sizeof(T));
    return *this;
  }
};

TEST(PlyReader, BinaryBothEndiansWithMixedTypesAndSkippedElements) {
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big" : "little");
    std::string text = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                       " 1.0\ncomment mixed\nobj_info test\n"
                       "element material 1\nproperty list uchar float coefficients\nproperty int id\n"
                       "element vertex 3\nproperty double x\nproperty float y\nproperty int16 z\n"
                       "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float s\n"
                       "property float t\nproperty float confidence\nproperty list uchar int junk\n"
                       "element face 1\nproperty uchar flags\nproperty list ushort uint vertex_index\n"
                       "property float quality\n"
                       "end_header\n";
    BinaryBuilder b{big, {}};
    b.put<std::uint8_t>(2).put(1.0f).put(2.0f).put<std::int32_t>(7);
    for (int v = 0; v < 3; ++v) {
      b.put(double(v)).put(float(v) * 2).put<std::int16_t>(static_cast<std::int16_t>(-v));
      b.put<std::uint8_t>(255).put<std::uint8_t>(0).put<std::uint8_t>(51);
      b.put(0.5f).put(float(v)).put(float(v) + 0.5f);
      b.put<std::uint8_t>(1).put<std::int32_t>(99);
    }
    b.put<std::uint8_t>(9).put<std::uint16_t>(3).put<std::uint32_t>(2).put<std::uint32_t>(1).put<std::uint32_t>(0);
    b.put(1.0f);
    const IndexedMesh m = parse(text + b.bytes, FileFormat::ply);
    ASSERT_EQ(m.vertex_count(), 3u);
    EXPECT_EQ(m.positions[2], Vec3(2, 4, -2));
    EXPECT_EQ(m.triangle(0), (std::array<Index, 3>{2, 1, 0}));
    ASSERT_EQ(m.colors.size(), 3u);
    EXPECT_FLOAT_EQ(m.colors[1][0], 1.0f);
    EXPECT_FLOAT_EQ(m.colors[1][2], 0.2f);
    EXPECT_FLOAT_EQ(m.colors[1][3], 1.0f);
    ASSERT_EQ(m.uvs.size(), 3u);
    EXPECT_EQ(m.uvs[2], Vec2(0.5, 2));
    ASSERT_EQ(m.channels.size(), 1u);
    EXPECT_EQ(m.channels[0].name, "confidence");
    EXPECT_EQ(m.channels[0].values[2], 2.5f);
  }
}

TEST(PlyReader, FloatColorsTextureUAndCrlfHeader) {
  const IndexedMesh m = parse(
      "ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\n"
      "property float red\r\nproperty float green\r\nproperty float blue\r\nproperty float alpha\r\n"
      "property float texture_u\r\nproperty float texture_v\r\n"
      "element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
      "0 0 0 0.5 0.25 1 0.5 0.1 0.2\r\n1 0 0 0 0 0 1 0 0\r\n0 1 0 0 0 0 1 0 0\r\n3 0 1 2\r\n",
      FileFormat::ply);
  EXPECT_EQ(m.colors[0], Color(0.5f, 0.25f, 1.0f, 0.5f));
  EXPECT_LE((m.uvs[0] - Vec2(0.1, 0.2)).norm(), 1e-6);
}

TEST(PlyReader, TristripsWithRestartsAndAlternatingWinding) {
  // A strip 0 1 2 3 gives (0,1,2) and (2,1,3); after -1 a new strip 4 5 6 gives (4,5,6).
  const IndexedMesh m = parse(
      "ply\nformat ascii 1.0\nelement vertex 7\nproperty float x\nproperty float y\nproperty float z\n"
      "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 0 0\n3 0 0\n2 1 0\n"
      "8 0 1 2 3 -1 4 5 6\n",
      FileFormat::ply);
  ASSERT_EQ(m.face_count(), 3u);
  EXPECT_EQ(m.triangle(0), (std::array<Index, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangle(1), (std::array<Index, 3>{2, 1, 3}));
  EXPECT_EQ(m.triangle(2), (std::array<Index, 3>{4, 5, 6}));
}

TEST(PlyReader, MeshLabTexcoordListBecomesCornerUvs) {
  const IndexedMesh m = parse(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 6 0 0 1 0 0 1\n",
      FileFormat::ply);
  ASSERT_EQ(m.corner_uvs.indices.size(), 3u);
  EXPECT_EQ(m.corner_uvs.at_corner(1), Vec2(1, 0));
}

// ---- OFF -------------------------------------------------------------------------------------------------------

TEST(OffReader, HeaderVariants) {
  // OFF with comments and counts on the header line.
  IndexedMesh m = parse("# leading comment\nOFF 3 1 0\n# between\n0 0 0\n1 0 0 # trailing\n0 1 0\n3 0 1 2\n",
                        FileFormat::off);
  EXPECT_EQ(m.vertex_count(), 3u);
  EXPECT_EQ(m.face_count(), 1u);

  // COFF with 0..255 integer colors and RGBA floats; a face color is skipped.
  m = parse("COFF\n3 1 3\n0 0 0 255 0 0 255\n1 0 0 0.0 1.0 0.0 0.5\n0 1 0 0 0 255\n3 0 1 2 0.1 0.2 0.3\n",
            FileFormat::off);
  ASSERT_EQ(m.colors.size(), 3u);
  EXPECT_EQ(m.colors[0], Color(1, 0, 0, 1));
  EXPECT_EQ(m.colors[1], Color(0, 1, 0, 0.5f));
  EXPECT_EQ(m.colors[2], Color(0, 0, 1, 1));

  // NOFF: normals after positions.
  m = parse("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 -1\n3 0 1 2\n", FileFormat::off);
  ASSERT_EQ(m.normals.size(), 3u);
  EXPECT_EQ(m.normals[2], Vec3(0, 0, -1));

  // CNOFF: normals, then colors.
  m = parse("CNOFF\n3 1 0\n0 0 0 0 0 1 1 0 0 1\n1 0 0 0 0 1 0 1 0 1\n0 1 0 0 0 1 0 0 1 1\n3 0 1 2\n",
            FileFormat::off);
  EXPECT_EQ(m.normals[0], Vec3(0, 0, 1));
  EXPECT_EQ(m.colors[1], Color(0, 1, 0, 1));

  // STOFF: texture coordinates.
  m = parse("STOFF\n3 1 0\n0 0 0 0.25 0.5\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n", FileFormat::off);
  ASSERT_EQ(m.uvs.size(), 3u);
  EXPECT_EQ(m.uvs[0], Vec2(0.25, 0.5));

  // 4OFF: homogeneous coordinates.
  m = parse("4OFF\n3 1 0\n0 0 0 1\n2 0 0 2\n0 3 0 3\n3 0 1 2\n", FileFormat::off);
  EXPECT_EQ(m.positions[1], Vec3(1, 0, 0));
  EXPECT_EQ(m.positions[2], Vec3(0, 1, 0));

  // Polygons.
  m = parse("OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 0\n4 0 1 2 3\n3 1 4 2\n", FileFormat::off,
            {.keep_polygons = true});
  EXPECT_EQ(m.face_offsets, (std::vector<Index>{0, 4, 7}));
}

TEST(OffReader, LinesAtTheEdgesOfTheFastPathsReadAsTheGeneralParserReads) {
  // Plain "x y z" and "3 a b c" lines take a fast path; each neighbouring form must read as the general parser
  // reads it (values here, errors below, with their lines).
  const IndexedMesh m = parse(
      "OFF\n4 3 0\n"
      "0.5 -1.25 3\r\n"                // fast, CRLF
      "+1 2e1 -0\n"                    // a sign
      "1 2 3 # c\n"                    // a comment
      "1e300 0.1 7\n"                  // a long exponent
      "3 0 1 2\n"                      // fast
      "3 003 1 000000002 255 0 0\n"    // leading zeros, a 9-digit index, a face colour
      "3 1 2 3",                       // no final newline
      FileFormat::off);
  EXPECT_EQ(m.positions, (std::vector<Vec3>{{0.5, -1.25, 3}, {1, 20, 0}, {1, 2, 3}, {1e300, 0.1, 7}}));
  EXPECT_TRUE(std::signbit(m.positions[1].z()));
  EXPECT_EQ(m.indices, (std::vector<Index>{0, 1, 2, 3, 1, 2, 1, 2, 3}));

  const auto error_of = [](const std::string& text, const ReadOptions& options) -> std::string {
    try {
      parse(text, FileFormat::off, options);
    } catch (const IoError& e) {
      return e.what();
    }
    return "";
  };
  const std::string triangle = "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n";
  EXPECT_NE(error_of(triangle + "3 0 1 2\n3 0 1 3\n", {}).find("mem.off:7: vertex index 3 is out of range"),
            std::string::npos);
  EXPECT_NE(error_of("OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n", {}).find("mem.off:4: non-finite"),
            std::string::npos);
  EXPECT_NE(error_of("OFF\n3 1 0\n0 0 0\n1 0\n0\n0 1 0\n3 0 1 2\n", {})
                .find("mem.off:4: expected vertex z coordinate, found the end of the line"),
            std::string::npos);
  EXPECT_NE(error_of(triangle + "3 0 1 2\n3 0 2 1\n", {.max_elements = 5}).find("mem.off:7: too many face corners"),
            std::string::npos);
}

// ---- STL -------------------------------------------------------------------------------------------------------

TEST(StlReader, BinaryThatStartsWithSolidIsReadAsBinary) {
  std::string bytes = write_stl(generate::cube(1), {});
  std::memcpy(bytes.data(), "solid cube facet endsolid", 25);  // an exporter's misleading header
  const IndexedMesh m = parse(bytes, FileFormat::stl);
  EXPECT_EQ(m.face_count(), 12u);
  EXPECT_EQ(m.vertex_count(), 8u);  // welded
}

TEST(StlReader, BinaryIsWeldedByExactPositionWithMinusZeroAsZero) {
  // Corners as float triples, three per triangle; a binary STL of them (normals 0, attribute bytes 0).
  std::vector<std::array<float, 3>> corners = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, -0.0f}};
  const float above_one = std::nextafter(1.0f, 2.0f);  // a distinct float next to 1: a vertex of its own
  corners.insert(corners.end(), {{above_one, 0, 0}, {1, 1, 0}, {0, 1, 0}});
  // A soup of 300 triangles of fresh corners: more vertices than the table was sized for (half the triangles).
  for (int k = 0; k < 900; ++k) corners.push_back({static_cast<float>(k), 2, 3});
  const auto triangles = static_cast<std::uint32_t>(corners.size() / 3);
  std::string bytes(84 + 50 * std::size_t{triangles}, '\0');
  std::memcpy(bytes.data() + 80, &triangles, 4);  // little-endian machine, as write_stl assumes
  for (std::size_t c = 0; c < corners.size(); ++c) {
    std::memcpy(bytes.data() + 84 + 50 * (c / 3) + 12 + 12 * (c % 3), corners[c].data(), 12);
  }
  const IndexedMesh m = parse(bytes, FileFormat::stl);
  ASSERT_EQ(m.face_count(), triangles);
  EXPECT_EQ(m.vertex_count(), 5u + 900u);
  EXPECT_EQ(m.triangle(1), (std::array<Index, 3>{1, 3, 2}));
  EXPECT_EQ(m.triangle(2), (std::array<Index, 3>{4, 3, 2}));
  EXPECT_EQ(m.positions[4], Vec3(static_cast<double>(above_one), 0, 0));
  EXPECT_FALSE(std::signbit(m.positions[2].z()));  // the first corner seen is kept
  EXPECT_EQ(m.triangle(3), (std::array<Index, 3>{5, 6, 7}));
}

TEST(StlReader, AsciiIsWeldedByExactPositionAndMultipleSolidsAreRead) {
  const std::string facet =
      "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\n"
      "facet normal 0 0 1\n outer loop\n  vertex 1 0 0\n  vertex 1 1 0\n  vertex 0 1 -0\n endloop\nendfacet\n";
  const IndexedMesh m = parse("solid a\n" + facet + "endsolid a\nsolid b\n" + facet + "endsolid b\n", FileFormat::stl);
  EXPECT_EQ(m.face_count(), 4u);
  EXPECT_EQ(m.vertex_count(), 4u);
  EXPECT_EQ(m.triangle(1), (std::array<Index, 3>{1, 3, 2}));
}

TEST(StlWriter, AsciiAndBinaryWithFacetNormals) {
  const IndexedMesh cube = generate::cube(1);
  const std::string ascii = write_stl(cube, {.binary = false});
  EXPECT_TRUE(ascii.starts_with("solid meshlod\n"));
  EXPECT_EQ(parse(ascii, FileFormat::stl).vertex_count(), 8u);
  EXPECT_EQ(write_stl(cube, {}).size(), 84u + 50u * 12u);
}

// ---- glTF ------------------------------------------------------------------------------------------------------

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const auto n = (std::uint32_t(std::uint8_t(in[i])) << 16) | (std::uint32_t(std::uint8_t(in[i + 1])) << 8) |
                   std::uint8_t(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(n >> s) & 63];
  }
  if (i + 1 == in.size()) {
    const auto n = std::uint32_t(std::uint8_t(in[i])) << 16;
    out += k[(n >> 18) & 63];
    out += k[(n >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const auto n = (std::uint32_t(std::uint8_t(in[i])) << 16) | (std::uint32_t(std::uint8_t(in[i + 1])) << 8);
    out += k[(n >> 18) & 63];
    out += k[(n >> 12) & 63];
    out += k[(n >> 6) & 63];
    out += '=';
  }
  return out;
}

/// One triangle (9 floats) + ubyte indices, in a scene with a translated parent and a scaled child.
std::string small_gltf(const std::string& extra_primitive_fields, const std::string& index_accessor_count = "3") {
  BinaryBuilder b{false, {}};
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) b.put(f);
  b.put<std::uint8_t>(0).put<std::uint8_t>(1).put<std::uint8_t>(2).put<std::uint8_t>(0);
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
  "nodes":[{"translation":[10,0,0],"children":[1]},{"mesh":0,"scale":[2,2,2]}],
  "meshes":[{"primitives":[{"attributes":{"POSITION":0})" + extra_primitive_fields + R"(}]}],
  "buffers":[{"byteLength":40,"uri":"data:application/octet-stream;base64,)" + base64(b.bytes) + R"("}],
  "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":4}],
  "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","max":[1,1,0],"min":[0,0,0]},
               {"bufferView":1,"componentType":5121,"count":)" + index_accessor_count + R"(,"type":"SCALAR"}]})";
}

TEST(GltfReader, NodeTransformsUbyteIndicesAndNonIndexedPrimitives) {
  for (const std::string& extra : {std::string(R"(,"indices":1)"), std::string()}) {
    const IndexedMesh m = parse(small_gltf(extra), FileFormat::gltf);
    ASSERT_EQ(m.face_count(), 1u);
    EXPECT_EQ(m.positions[0], Vec3(10, 0, 0));
    EXPECT_EQ(m.positions[1], Vec3(12, 0, 0));
    EXPECT_EQ(m.positions[2], Vec3(10, 2, 0));
    EXPECT_EQ(m.triangle(0), (std::array<Index, 3>{0, 1, 2}));
  }
}

TEST(GltfReader, PrimitiveMaterialsBecomeFaceMaterialIds) {
  // Three one-triangle primitives: two on the same POSITION accessor (they share vertices), materials 1 and 0 (the
  // file's index, not the order of use), and one on a second accessor of the same bytes without a material.
  BinaryBuilder b{false, {}};
  for (float f : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f}) b.put(f);
  b.put<std::uint8_t>(0).put<std::uint8_t>(2).put<std::uint8_t>(1).put<std::uint8_t>(0);
  const std::string text = R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
  "materials":[{"name":"steel"},{}],
  "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"material":1},
                           {"attributes":{"POSITION":0},"material":0},
                           {"attributes":{"POSITION":2}}]}],
  "buffers":[{"byteLength":40,"uri":"data:application/octet-stream;base64,)" + base64(b.bytes) + R"("}],
  "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":4}],
  "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","max":[1,1,0],"min":[0,0,0]},
               {"bufferView":1,"componentType":5121,"count":3,"type":"SCALAR"},
               {"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","max":[1,1,0],"min":[0,0,0]}]})";
  const IndexedMesh m = parse(text, FileFormat::gltf);
  ASSERT_EQ(m.face_count(), 3u);
  EXPECT_EQ(m.vertex_count(), 6u);
  EXPECT_EQ(m.triangle(0), (std::array<Index, 3>{0, 2, 1}));
  EXPECT_EQ(m.triangle(1), (std::array<Index, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangle(2), (std::array<Index, 3>{3, 4, 5}));
  EXPECT_EQ(m.material_names, (std::vector<std::string>{"steel", "material_1", "default"}));
  EXPECT_EQ(m.face_materials, (std::vector<std::int32_t>{1, 0, 2}));
  EXPECT_NO_THROW(check_consistent(m));
}

}  // namespace
}  // namespace meshlod::test
