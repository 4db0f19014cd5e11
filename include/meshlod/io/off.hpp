#pragma once

#include <span>
#include <string>

#include "meshlod/io/mesh_io.hpp"

/// Object File Format (Geomview). Headers OFF, COFF, NOFF, CNOFF, STOFF, 4OFF and their combinations
/// ([ST][C][N][4]OFF); `#` comments; vertex colors (0..1 floats or 0..255 integers, 3 or 4 components);
/// polygon faces (a trailing face color is skipped). Binary OFF is rejected with a clear error.
namespace meshlod {

/// Parses OFF text. Throws IoError with the 1-based line. O(size).
[[nodiscard]] IndexedMesh read_off(std::span<const std::byte> data, const std::string& name,
                                   const ReadOptions& options = {});

/// Encodes a mesh as OFF, or COFF when it has colors (floats 0..1 with alpha). Polygons are kept.
/// Precondition: check_consistent(mesh).
[[nodiscard]] std::string write_off(const IndexedMesh& mesh, const WriteOptions& options = {});

}  // namespace meshlod
