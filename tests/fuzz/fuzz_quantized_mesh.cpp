// libFuzzer entry point for the quantized-mesh-1.0 decoder (terrain tiles come from servers, so from anywhere).
// A meshlod::Error is an accepted outcome; a crash, a sanitizer report, a hang, an out-of-memory, or a decoded
// tile that breaks the decoder's promises (indices and edge lists in range, one normal per vertex) is a bug.
#include <cstddef>
#include <cstdint>
#include <span>

#include "meshlod/core/error.hpp"
#include "meshlod/terrain/quantized_mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data), size);
  meshlod::QuantizedMesh tile;
  try {
    tile = meshlod::decode_quantized_mesh(bytes, "fuzz");
  } catch (const meshlod::Error&) {
    return 0;
  }
  const std::size_t n = tile.u.size();
  if (tile.v.size() != n || tile.height.size() != n || tile.indices.size() % 3 != 0) __builtin_trap();
  if (!tile.oct_normals.empty() && tile.oct_normals.size() != 2 * n) __builtin_trap();
  for (const auto* list : {&tile.indices, &tile.west, &tile.south, &tile.east, &tile.north}) {
    for (const std::uint32_t i : *list) {
      if (i >= n) __builtin_trap();
    }
  }
  try {
    meshlod::check_consistent(meshlod::quantized_mesh_to_mesh(tile, {}));
  } catch (const meshlod::Error&) {
    __builtin_trap();  // a decoded tile must give a consistent mesh
  }
  return 0;
}
