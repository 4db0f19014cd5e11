// Round trips through every writer and reader: positions, indices, attributes, polygons, seams, materials.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "io_test_util.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/io/gltf.hpp"
#include "meshlod/io/obj.hpp"
#include "meshlod/io/off.hpp"
#include "meshlod/io/ply.hpp"
#include "meshlod/io/stl.hpp"
#include "test_meshes.hpp"

namespace meshlod::test {
namespace {

void expect_same_geometry(const IndexedMesh& a, const IndexedMesh& b, double tolerance) {
  ASSERT_EQ(a.positions.size(), b.positions.size());
  ASSERT_EQ(a.indices, b.indices);
  ASSERT_EQ(a.face_offsets, b.face_offsets);
  for (std::size_t v = 0; v < a.positions.size(); ++v) {
    ASSERT_LE((a.positions[v] - b.positions[v]).lpNorm<Eigen::Infinity>(), tolerance) << "vertex " << v;
  }
}

/// A mesh with every per-vertex attribute set to something checkable.
IndexedMesh attributed_mesh() {
  IndexedMesh mesh = generate::icosphere(2);
  const std::size_t nv = mesh.vertex_count();
  NamedChannel quality{"quality", {}};
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3& p = mesh.positions[v];
    mesh.normals.push_back(p.normalized());
    mesh.colors.emplace_back(static_cast<float>(v % 256) / 255.0f, 0.5f, 1.0f, 1.0f);
    mesh.uvs.emplace_back(0.5 + 0.5 * p.x(), 0.25 * p.y());
    quality.values.push_back(static_cast<float>(v) * 0.25f);
  }
  mesh.channels.push_back(quality);
  return mesh;
}

/// A quad, a pentagon and a triangle sharing vertices.
IndexedMesh polygon_mesh() {
  IndexedMesh mesh;
  mesh.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(2, 0, 0),
                    Vec3(2.5, 0.5, 0), Vec3(2, 1, 0)};
  mesh.indices = {0, 1, 2, 3, 1, 4, 5, 6, 2, 2, 6, 3};
  mesh.face_offsets = {0, 4, 9, 12};
  return mesh;
}

struct FormatCase {
  const char* name;
  FileFormat format;
  bool binary;
  bool big_endian;
};

class RoundTrip : public ::testing::TestWithParam<FormatCase> {};

TEST_P(RoundTrip, PositionsAndIndicesOfTheManifoldSuite) {
  const FormatCase& fc = GetParam();
  WriteOptions wo{.format = fc.format, .binary = fc.binary, .big_endian = fc.big_endian, .precision = 17};
  for (const KnownMesh& known : manifold_suite()) {
    SCOPED_TRACE(known.name);
    const std::string bytes = write_mesh_to_memory(known.mesh, fc.format, wo);
    const IndexedMesh back = read_mesh_from_memory(bytes_of(bytes), fc.format, known.name);
    // glTF and binary STL store float32; the text formats were asked for 17 digits.
    const bool float32 = fc.format == FileFormat::gltf || fc.format == FileFormat::glb ||
                         (fc.format == FileFormat::stl && fc.binary);
    if (fc.format == FileFormat::stl) {
      // STL has no indices: compare triangle by triangle after welding.
      ASSERT_EQ(back.face_count(), known.mesh.face_count());
      for (std::size_t t = 0; t < back.face_count(); ++t) {
        for (int k = 0; k < 3; ++k) {
          const Vec3 a = known.mesh.positions[known.mesh.triangle(t)[k]];
          const Vec3 b = back.positions[back.triangle(t)[k]];
          ASSERT_LE((a - b).lpNorm<Eigen::Infinity>(), 1e-6) << "triangle " << t;
        }
      }
      EXPECT_LE(back.vertex_count(), known.mesh.vertex_count());
    } else {
      expect_same_geometry(known.mesh, back, float32 ? 1e-6 : 0.0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllWriters, RoundTrip,
                         ::testing::Values(FormatCase{"obj", FileFormat::obj, false, false},
                                           FormatCase{"ply_ascii", FileFormat::ply, false, false},
                                           FormatCase{"ply_le", FileFormat::ply, true, false},
                                           FormatCase{"ply_be", FileFormat::ply, true, true},
                                           FormatCase{"off", FileFormat::off, false, false},
                                           FormatCase{"stl_binary", FileFormat::stl, true, false},
                                           FormatCase{"stl_ascii", FileFormat::stl, false, false},
                                           FormatCase{"gltf", FileFormat::gltf, false, false},
                                           FormatCase{"glb", FileFormat::glb, false, false}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

class PlyAttributes : public ::testing::TestWithParam<FormatCase> {};

TEST_P(PlyAttributes, NormalsColorsUvsAndChannelsSurvive) {
  const IndexedMesh mesh = attributed_mesh();
  const WriteOptions wo{.format = FileFormat::ply, .binary = GetParam().binary, .big_endian = GetParam().big_endian};
  const IndexedMesh back = parse(write_ply(mesh, wo), FileFormat::ply);
  expect_same_geometry(mesh, back, 1e-6);
  ASSERT_EQ(back.normals.size(), mesh.normals.size());
  ASSERT_EQ(back.colors.size(), mesh.colors.size());
  ASSERT_EQ(back.uvs.size(), mesh.uvs.size());
  ASSERT_EQ(back.channels.size(), 1u);
  EXPECT_EQ(back.channels[0].name, "quality");
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    EXPECT_LE((back.normals[v] - mesh.normals[v]).norm(), 1e-6);
    EXPECT_LE((back.colors[v] - mesh.colors[v]).norm(), 0.5f / 255.0f + 1e-6f);  // stored as uchar
    EXPECT_LE((back.uvs[v] - mesh.uvs[v]).norm(), 1e-6);
    EXPECT_EQ(back.channels[0].values[v], mesh.channels[0].values[v]);
  }
}

INSTANTIATE_TEST_SUITE_P(Encodings, PlyAttributes,
                         ::testing::Values(FormatCase{"ascii", FileFormat::ply, false, false},
                                           FormatCase{"le", FileFormat::ply, true, false},
                                           FormatCase{"be", FileFormat::ply, true, true}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(PlyRoundTrip, DoublePositionsAreKeptWhenFloatWouldLoseThem) {
  IndexedMesh mesh = generate::grid(2, 2);
  for (Vec3& p : mesh.positions) p += Vec3(4.0e6 + 0.123456789, 5.0e6, 0.0);  // georeferenced coordinates
  const std::string bytes = write_ply(mesh, {});
  EXPECT_NE(bytes.find("property double x"), std::string::npos);
  expect_same_geometry(mesh, parse(bytes, FileFormat::ply), 0.0);
}

/// Positions decode alike in every binary layout: x, y, z alone (one copy), followed by other properties, in float
/// or double, in either byte order (the big-endian ones take the property-by-property path).
TEST(PlyRoundTrip, BinaryPositionsOfEveryLayoutAreExact) {
  IndexedMesh doubles = generate::icosphere(2);
  for (Vec3& p : doubles.positions) p *= 1.0 + 1e-12;  // not float-exact: written as double
  IndexedMesh floats = generate::icosphere(2);
  // Multiples of 2^-10 in [-1, 1] are float-exact. (GCC 12 at -O2 drops a double -> float -> double round trip
  // written into a Vec3, so the rounding is not done with casts.)
  const auto to_float = [](double x) { return std::ldexp(std::round(std::ldexp(x, 10)), -10); };
  for (Vec3& p : floats.positions) p = Vec3(to_float(p.x()), to_float(p.y()), to_float(p.z()));
  for (IndexedMesh* mesh : {&doubles, &floats}) {
    for (bool normals : {false, true}) {
      IndexedMesh m = *mesh;
      if (normals) m.normals.assign(m.vertex_count(), Vec3(0, 0, 1));
      for (bool big_endian : {false, true}) {
        const std::string bytes = write_ply(m, {.big_endian = big_endian});
        EXPECT_NE(bytes.find(mesh == &doubles ? "property double x" : "property float x"), std::string::npos);
        const IndexedMesh back = parse(bytes, FileFormat::ply);
        EXPECT_EQ(back.positions, m.positions) << normals << big_endian;
        EXPECT_EQ(back.indices, m.indices);
        EXPECT_EQ(back.normals, m.normals);
      }
    }
  }
}

TEST(GltfRoundTrip, NormalsUvsAndColorsSurvive) {
  const IndexedMesh mesh = attributed_mesh();
  for (bool binary : {false, true}) {
    const IndexedMesh back = parse(write_gltf(mesh, binary), binary ? FileFormat::glb : FileFormat::gltf);
    expect_same_geometry(mesh, back, 1e-6);
    ASSERT_EQ(back.normals.size(), mesh.normals.size());
    ASSERT_EQ(back.uvs.size(), mesh.uvs.size());
    ASSERT_EQ(back.colors.size(), mesh.colors.size());
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
      EXPECT_LE((back.normals[v] - mesh.normals[v]).norm(), 1e-6);
      EXPECT_LE((back.uvs[v] - mesh.uvs[v]).norm(), 1e-6);
      EXPECT_LE((back.colors[v] - mesh.colors[v]).norm(), 1e-6f);
    }
  }
}

TEST(OffRoundTrip, ColorsAndPolygonsSurvive) {
  IndexedMesh mesh = polygon_mesh();
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) mesh.colors.emplace_back(0.1f * v, 0.2f, 0.3f, 0.5f);
  const std::string text = write_off(mesh, {});
  EXPECT_TRUE(text.starts_with("COFF\n"));
  const IndexedMesh back = parse(text, FileFormat::off, {.keep_polygons = true});
  expect_same_geometry(mesh, back, 0.0);
  ASSERT_EQ(back.colors.size(), mesh.colors.size());
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) EXPECT_LE((back.colors[v] - mesh.colors[v]).norm(), 1e-6f);
}

TEST(PolygonRoundTrip, ObjPlyOffKeepPolygonsWhenAsked) {
  const IndexedMesh mesh = polygon_mesh();
  for (FileFormat format : {FileFormat::obj, FileFormat::ply, FileFormat::off}) {
    SCOPED_TRACE(format_name(format));
    const std::string bytes = write_mesh_to_memory(mesh, format, {.binary = false});
    expect_same_geometry(mesh, parse(bytes, format, {.keep_polygons = true}), 0.0);
    const IndexedMesh triangulated = parse(bytes, format);
    EXPECT_TRUE(triangulated.is_triangle_mesh());
    EXPECT_EQ(triangulated.face_count(), 2u + 3u + 1u);
  }
}

TEST(ObjRoundTrip, UvAndNormalSeamsSurviveAsCornerAttributes) {
  // Two quads sharing the edge 1-2; the shared vertices have different UVs on each side (a seam), and the normals
  // are per face (a crease).
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0\nvt 0.6 0\nvt 0.6 1\nvt 0.5 1\n"
      "vn 0 0 1\nvn 0 1 0\n"
      "f 1/1/1 2/2/1 3/3/1 4/4/1\nf 2/5/2 5/6/2 6/7/2 3/8/2\n";
  const IndexedMesh mesh = parse(text, FileFormat::obj, {.keep_polygons = true});
  ASSERT_EQ(mesh.face_count(), 2u);
  ASSERT_EQ(mesh.corner_uvs.values.size(), 8u);
  ASSERT_EQ(mesh.corner_uvs.indices.size(), 8u);
  ASSERT_EQ(mesh.corner_normals.values.size(), 2u);
  // Vertex 1 (index 1) is corner 1 of face 0 and corner 4 of face 1, with different UVs: the seam.
  EXPECT_EQ(mesh.indices[1], mesh.indices[4]);
  EXPECT_NE(mesh.corner_uvs.at_corner(1), mesh.corner_uvs.at_corner(4));
  EXPECT_EQ(mesh.corner_uvs.at_corner(4), Vec2(0.5, 0));
  EXPECT_EQ(mesh.corner_normals.at_corner(4), Vec3(0, 1, 0));

  const IndexedMesh back = parse(write_obj(mesh, {}), FileFormat::obj, {.keep_polygons = true});
  expect_same_geometry(mesh, back, 0.0);
  for (std::size_t c = 0; c < mesh.indices.size(); ++c) {
    EXPECT_EQ(back.corner_uvs.at_corner(c), mesh.corner_uvs.at_corner(c));
    EXPECT_EQ(back.corner_normals.at_corner(c), mesh.corner_normals.at_corner(c));
  }
  // PLY keeps the UV seam as MeshLab's per-face texcoord list, in both encodings.
  for (const bool binary : {true, false}) {
    const IndexedMesh ply = parse(write_ply(mesh, {.binary = binary}), FileFormat::ply, {.keep_polygons = true});
    expect_same_geometry(mesh, ply, 1e-6);
    ASSERT_EQ(ply.corner_uvs.indices.size(), mesh.indices.size());
    for (std::size_t c = 0; c < mesh.indices.size(); ++c) {
      EXPECT_LE((ply.corner_uvs.at_corner(c) - mesh.corner_uvs.at_corner(c)).norm(), 1e-7) << "corner " << c;
    }
  }

  // Triangulated on load, the corner attributes follow their corners.
  const IndexedMesh tri = parse(text, FileFormat::obj);
  ASSERT_EQ(tri.face_count(), 4u);
  ASSERT_EQ(tri.corner_uvs.indices.size(), 12u);
  for (std::size_t c = 0; c < 12; ++c) {
    const Index v = tri.indices[c];
    const bool right_quad = c >= 6;
    if (v == 1) {
      EXPECT_EQ(tri.corner_uvs.at_corner(c), right_quad ? Vec2(0.5, 0) : Vec2(1, 0));
    }
  }

  // glTF has per-vertex attributes only: the seam's two vertices are written twice, once per side.
  for (const bool binary : {false, true}) {
    const IndexedMesh gltf = parse(write_gltf(tri, binary), binary ? FileFormat::glb : FileFormat::gltf);
    ASSERT_EQ(gltf.indices.size(), tri.indices.size());
    EXPECT_EQ(gltf.vertex_count(), 8u);
    for (std::size_t c = 0; c < tri.indices.size(); ++c) {
      const Index v = gltf.indices[c];
      EXPECT_LE((gltf.positions[v] - tri.positions[tri.indices[c]]).norm(), 1e-6) << "corner " << c;
      EXPECT_LE((gltf.uvs[v] - tri.corner_uvs.at_corner(c)).norm(), 1e-6) << "corner " << c;
      EXPECT_LE((gltf.normals[v] - tri.corner_normals.at_corner(c)).norm(), 1e-6) << "corner " << c;
    }
  }
}

TEST(ObjRoundTrip, MaterialsColorsAndVertexUvs) {
  IndexedMesh mesh = generate::cube(1);
  mesh.material_names = {"red", "blue"};
  for (std::size_t f = 0; f < mesh.face_count(); ++f) mesh.face_materials.push_back(f < 4 ? 0 : 1);
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    mesh.colors.emplace_back(0.25f, 0.5f, 0.75f, 1.0f);
    mesh.uvs.emplace_back(0.1 * v, 0.2);
  }
  const IndexedMesh back = parse(write_obj(mesh, {}), FileFormat::obj);
  expect_same_geometry(mesh, back, 1e-9);
  EXPECT_EQ(back.material_names, mesh.material_names);
  EXPECT_EQ(back.face_materials, mesh.face_materials);
  ASSERT_EQ(back.colors.size(), mesh.colors.size());
  EXPECT_EQ(back.colors[3], mesh.colors[3]);
  // Per-vertex UVs come back as corner UVs (OBJ's model), equal at every corner.
  ASSERT_EQ(back.corner_uvs.indices.size(), mesh.indices.size());
  for (std::size_t c = 0; c < mesh.indices.size(); ++c) {
    EXPECT_LE((back.corner_uvs.at_corner(c) - mesh.uvs[mesh.indices[c]]).norm(), 1e-9);
  }
}

TEST(GltfRoundTrip, MaterialIdsNamesAndConnectivitySurvive) {
  // Faces grouped by material come back identical: one primitive per material on shared vertices. The unused third
  // material keeps its name and place.
  IndexedMesh mesh = generate::cube(1);
  mesh.material_names = {"red", "blue", "unused"};
  for (std::size_t f = 0; f < mesh.face_count(); ++f) mesh.face_materials.push_back(f < 4 ? 0 : 1);
  for (const bool binary : {false, true}) {
    const std::string bytes = write_gltf(mesh, binary);
    const IndexedMesh back = parse(bytes, binary ? FileFormat::glb : FileFormat::gltf);
    expect_same_geometry(mesh, back, 1e-6);
    EXPECT_EQ(back.material_names, mesh.material_names);
    EXPECT_EQ(back.face_materials, mesh.face_materials);
  }
}

TEST(GltfRoundTrip, InterleavedMaterialsWithUvSeamsKeepEveryFace) {
  // Alternating materials and per-corner UVs (a seam on every face): faces come back grouped by material, each
  // with its corners' positions, UVs and material.
  IndexedMesh mesh = generate::icosphere(1);
  mesh.material_names = {"even", "odd"};
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    mesh.face_materials.push_back(static_cast<std::int32_t>(f % 2));
    for (int k = 0; k < 3; ++k) {
      mesh.corner_uvs.indices.push_back(static_cast<Index>(mesh.corner_uvs.values.size()));
      mesh.corner_uvs.values.emplace_back(0.01 * static_cast<double>(f), 0.25 * k);
    }
  }
  ASSERT_NO_THROW(check_consistent(mesh));
  // key: material, then the corners' positions and UVs, rounded to float precision
  using FaceKey = std::vector<double>;
  const auto keys = [](const IndexedMesh& m, auto uv_of_corner) {
    std::multiset<FaceKey> out;
    for (std::size_t f = 0; f < m.face_count(); ++f) {
      FaceKey key{static_cast<double>(m.face_materials[f])};
      for (std::size_t c = 3 * f; c < 3 * f + 3; ++c) {
        const Vec3& p = m.positions[m.indices[c]];
        const Vec2 uv = uv_of_corner(m, c);
        for (const double x : {p.x(), p.y(), p.z(), uv.x(), uv.y()}) key.push_back(std::round(x * 1e5) / 1e5);
      }
      out.insert(key);
    }
    return out;
  };
  const auto expected = keys(mesh, [](const IndexedMesh& m, std::size_t c) { return m.corner_uvs.at_corner(c); });
  for (const bool binary : {false, true}) {
    const IndexedMesh back = parse(write_gltf(mesh, binary), binary ? FileFormat::glb : FileFormat::gltf);
    ASSERT_EQ(back.face_count(), mesh.face_count());
    EXPECT_EQ(back.material_names, mesh.material_names);
    EXPECT_TRUE(std::is_sorted(back.face_materials.begin(), back.face_materials.end()));
    EXPECT_EQ(back.vertex_count(), mesh.indices.size());  // every corner has a UV of its own
    EXPECT_EQ(keys(back, [](const IndexedMesh& m, std::size_t c) { return m.uvs[m.indices[c]]; }), expected);
  }
}

TEST(GltfRoundTrip, LodLevelsShareMaterialsByName) {
  IndexedMesh fine = generate::cube(1), coarse = generate::cube(1);
  fine.material_names = {"a", "b"};
  coarse.material_names = {"b"};
  for (std::size_t f = 0; f < fine.face_count(); ++f) fine.face_materials.push_back(f < 6 ? 0 : 1);
  coarse.face_materials.assign(coarse.face_count(), 0);
  const std::vector<IndexedMesh> levels{fine, coarse};
  const std::string bytes = write_gltf_lod(levels, std::vector<double>{1.0, 0.5}, false);
  const GltfLod lod = read_gltf_lod(bytes_of(bytes), false, "lod.gltf", {});
  ASSERT_EQ(lod.levels.size(), 2u);
  EXPECT_EQ(lod.levels[0].face_materials, fine.face_materials);
  EXPECT_EQ(lod.levels[1].material_names, fine.material_names);  // the file's materials, "b" once
  EXPECT_EQ(lod.levels[1].face_materials, std::vector<std::int32_t>(coarse.face_count(), 1));
}

TEST(FileRoundTrip, WriteMeshAndReadMeshByExtension) {
  TempDir dir;
  const IndexedMesh mesh = generate::torus(12, 6);
  for (const char* ext : {"obj", "ply", "off", "stl", "gltf", "glb", "PLY"}) {
    SCOPED_TRACE(ext);
    const auto path = dir / (std::string("torus.") + ext);
    write_mesh(mesh, path);
    const IndexedMesh back = read_mesh(path);
    EXPECT_EQ(back.face_count(), mesh.face_count());
    EXPECT_EQ(back.vertex_count(), mesh.vertex_count());
  }
  // No temporary files are left behind.
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos);
    ++files;
  }
  EXPECT_EQ(files, 7u);
}

TEST(FormatDetection, ByExtensionAndByContent) {
  EXPECT_EQ(format_from_path("a/b.OBJ"), FileFormat::obj);
  EXPECT_EQ(format_from_path("x.glb"), FileFormat::glb);
  EXPECT_EQ(format_from_path("x.mesh"), FileFormat::automatic);
  EXPECT_EQ(format_from_content(bytes_of("ply\nformat ascii 1.0\n")), FileFormat::ply);
  EXPECT_EQ(format_from_content(bytes_of("# comment\nCOFF\n")), FileFormat::off);
  EXPECT_EQ(format_from_content(bytes_of("solid x\nfacet")), FileFormat::stl);
  EXPECT_EQ(format_from_content(bytes_of("# made by hand\nv 1 2 3\n")), FileFormat::obj);
  EXPECT_EQ(format_from_content(bytes_of("  {\"asset\":{}}")), FileFormat::gltf);
  EXPECT_EQ(format_from_content(bytes_of("glTF\x02")), FileFormat::glb);
  EXPECT_EQ(format_from_content(bytes_of("hello world")), FileFormat::automatic);
  const std::string stl = write_stl(generate::cube(1), {});
  EXPECT_EQ(format_from_content(bytes_of(stl)), FileFormat::stl);

  // An unknown extension falls back to the content.
  TempDir dir;
  write_text(dir / "cube.mesh", write_off(generate::cube(1), {}));
  EXPECT_EQ(read_mesh(dir / "cube.mesh").face_count(), 12u);
}

}  // namespace
}  // namespace meshlod::test
