#pragma once

/// meshlod's multi-triangulation file format (.mt), documented in docs/FORMATS.md: a 64-byte header, then the
/// arrays of MultiTriangulationData in little-endian order, positions and errors as float64 (exact: the full cut
/// of a file gives back the input's coordinates bit for bit), indices as uint32, cluster corners as uint8. The
/// per-group input lists are derived again when a file is read, in O(clusters).

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "meshlod/multires/multi_triangulation.hpp"

namespace meshlod {

/// Encodes `mt` as an .mt image. O(size).
[[nodiscard]] std::vector<std::byte> encode_multi_triangulation(const MultiTriangulation& mt);

/// Writes `mt` to `path` atomically. Throws IoError when the file cannot be written.
void write_multi_triangulation(const MultiTriangulation& mt, const std::filesystem::path& path);

/// Decodes an .mt image. The header's counts are checked against the image size before anything is allocated.
/// Throws IoError(path, byte offset, reason) for a malformed image (bad magic or version, sizes that do not match,
/// arrays that do not form a valid multi-triangulation), never crashes. O(size).
[[nodiscard]] MultiTriangulation decode_multi_triangulation(std::span<const std::byte> data, const std::string& path);

/// Reads an .mt file (see decode_multi_triangulation). Throws IoError.
[[nodiscard]] MultiTriangulation read_multi_triangulation(const std::filesystem::path& path);

}  // namespace meshlod
