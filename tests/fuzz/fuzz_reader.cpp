// libFuzzer entry point shared by every reader, compiled once per format with MESHLOD_FUZZ_FORMAT set to a
// FileFormat enumerator (obj, ply, off, stl, gltf). fuzz_gltf reads input that starts with "glTF" as GLB, the
// rest as JSON, so one target covers both. A meshlod::Error is an accepted outcome; a crash, a sanitizer report,
// a hang, an out-of-memory or an inconsistent mesh is a bug.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "meshlod/io/mesh_io.hpp"

#ifndef MESHLOD_FUZZ_FORMAT
#error "define MESHLOD_FUZZ_FORMAT"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  meshlod::FileFormat format = meshlod::FileFormat::MESHLOD_FUZZ_FORMAT;
  if (format == meshlod::FileFormat::gltf && size >= 4 && std::memcmp(data, "glTF", 4) == 0) {
    format = meshlod::FileFormat::glb;
  }
  meshlod::ReadOptions options;
  options.keep_polygons = size % 2 == 1;  // exercise both the polygon and the triangulation paths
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
