// libFuzzer entry point shared by every reader, compiled once per format with MESHLOD_FUZZ_FORMAT set to a
// FileFormat enumerator (obj, ply, off, stl, gltf). fuzz_gltf reads input that starts with "glTF" as GLB, the
// rest as JSON, so one target covers both. A meshlod::Error is an accepted outcome; a crash, a sanitizer report,
// a hang, an out-of-memory or an inconsistent mesh is a bug. fuzz_obj also reads one input in 16 (by size) in 2 to
// 5 pieces, the path of files of 4 MiB and more that fuzz inputs never reach, and traps unless that gives exactly
// the serial result: the same mesh, or the same error. (Only one in 16: the piece threads cost ~40x the parse of a
// small input under ASan.)
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>

#include "io/detail/obj_chunks.hpp"
#include "meshlod/io/mesh_io.hpp"

#ifndef MESHLOD_FUZZ_FORMAT
#error "define MESHLOD_FUZZ_FORMAT"
#endif

namespace {

/// The mesh, or the error's message when reading failed.
struct Outcome {
  meshlod::IndexedMesh mesh;
  std::string error;
};

template <typename Read>
Outcome outcome_of(Read&& read) {
  Outcome out;
  try {
    out.mesh = read();
  } catch (const meshlod::Error& e) {
    out.error = e.what();
  }
  return out;
}

bool same(const Outcome& a, const Outcome& b) {
  const meshlod::IndexedMesh &m = a.mesh, &n = b.mesh;
  return a.error == b.error && m.positions == n.positions && m.indices == n.indices &&
         m.face_offsets == n.face_offsets && m.colors == n.colors && m.corner_uvs.values == n.corner_uvs.values &&
         m.corner_uvs.indices == n.corner_uvs.indices && m.corner_normals.values == n.corner_normals.values &&
         m.corner_normals.indices == n.corner_normals.indices && m.face_materials == n.face_materials &&
         m.material_names == n.material_names;
}

void check_obj_pieces(std::span<const std::byte> bytes, const meshlod::ReadOptions& options) {
  const auto read = [&](std::size_t parts) {
    return outcome_of([&] { return meshlod::io_detail::read_obj_in_parts(bytes, "fuzz", options, parts); });
  };
  if (!same(read(1), read(2 + bytes.size() / 16 % 4))) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  meshlod::FileFormat format = meshlod::FileFormat::MESHLOD_FUZZ_FORMAT;
  if (format == meshlod::FileFormat::gltf && size >= 4 && std::memcmp(data, "glTF", 4) == 0) {
    format = meshlod::FileFormat::glb;
  }
  meshlod::ReadOptions options;
  options.keep_polygons = size % 2 == 1;  // exercise both the polygon and the triangulation paths
  if (format == meshlod::FileFormat::obj && size % 16 == 0) check_obj_pieces(bytes, options);
  meshlod::IndexedMesh mesh;
  try {
    mesh = meshlod::read_mesh_from_memory(bytes, format, "fuzz", options);
  } catch (const meshlod::Error&) {
    return 0;
  }
  try {
    meshlod::check_consistent(mesh);
  } catch (const meshlod::Error&) {
    __builtin_trap();  // read_mesh_from_memory promises a consistent mesh
  }
  return 0;
}
