#pragma once

#include <span>
#include <string>

#include "meshlod/io/mesh_io.hpp"

/// Stanford PLY: ascii, binary_little_endian, binary_big_endian; every scalar type under its new (int8 … float64)
/// and old (char … double) name; lists with any integer count type. Vertex x y z, nx ny nz, red green blue [alpha]
/// (uchar 0..255 or float 0..1), u v / s t / texture_u texture_v; other scalar vertex properties become
/// NamedChannels. Face vertex_indices / vertex_index; `tristrips` (-1 restarts strips); other elements skipped.
namespace meshlod {

/// Parses a PLY file. Throws IoError with the line (header, ascii body) or byte offset (binary body). O(size).
[[nodiscard]] IndexedMesh read_ply(std::span<const std::byte> data, const std::string& name,
                                   const ReadOptions& options = {});

/// Encodes a mesh as PLY (binary little-endian by default; see WriteOptions::binary, big_endian): float positions
/// (double when some coordinate is not exactly a float), float normals, uchar colors (with alpha),
/// float u v, NamedChannels as float properties, faces as uchar-counted int lists.
/// Corner attributes are not representable in PLY and are dropped. Precondition: check_consistent(mesh).
[[nodiscard]] std::string write_ply(const IndexedMesh& mesh, const WriteOptions& options = {});

}  // namespace meshlod
