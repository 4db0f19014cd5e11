#pragma once

/// meshlod's progressive-mesh file format (.pm), documented in docs/PROGRESSIVE.md.
///
///     header (80 bytes) | base mesh chunk | split block 0 | split block 1 | ...
///
/// Positions are quantized on a uniform grid (position_bits per axis over the bounding box's largest extent),
/// every split is coded against the mesh it refines (split vertex, the run of its faces that moves to the new
/// vertex, the new faces as predicted from that run, the new position predicted from its future neighbours) with
/// an adaptive binary range coder. Blocks are independent range-coder streams (the models carry over), so any
/// prefix of a file that ends inside block k decodes to the level after block k − 1.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "meshlod/multires/progressive_mesh.hpp"

namespace meshlod {

/// Options of encode_progressive_mesh() / write_progressive_mesh().
struct PmWriteSettings {
  /// Bits per coordinate of the quantized positions, in [4, 24]. The reconstruction error of a coordinate is at
  /// most half a grid step: largest bounding-box extent / (2^position_bits − 1) / 2.
  int position_bits = 14;
};

/// What a .pm reader found.
struct PmFileInfo {
  std::size_t bytes = 0;             ///< size of the input
  std::size_t header_splits = 0;     ///< vertex splits the header announces
  std::size_t decoded_splits = 0;    ///< vertex splits in the complete blocks read
  std::size_t full_vertices = 0;     ///< base vertices + header_splits
  std::size_t full_faces = 0;        ///< faces at full resolution (from the header)
  std::size_t base_bytes = 0;        ///< header + base chunk
  int position_bits = 0;
  bool truncated = false;            ///< fewer splits decoded than announced
  double quantization_step = 0;      ///< grid step in mesh units
};

/// Encodes `pm` (all its levels; the current level does not matter). Throws InvalidInput for bad settings.
/// O(V + F) time (each split is coded against its one-ring).
[[nodiscard]] std::vector<std::byte> encode_progressive_mesh(const ProgressiveMesh& pm,
                                                             const PmWriteSettings& settings = {});

/// Writes `pm` to `path` (atomically). Throws IoError when the file cannot be written.
void write_progressive_mesh(const ProgressiveMesh& pm, const std::filesystem::path& path,
                            const PmWriteSettings& settings = {});

/// Decodes a .pm image. A truncated image decodes to the level of its last complete block (info->truncated).
/// `max_splits` stops decoding after that many splits (streaming: read only what a level needs).
/// Throws IoError(path, byte offset, reason) for a malformed image (bad magic, version, header values, a block
/// whose content does not decode to a valid split), never crashes. The result's current level is the base.
[[nodiscard]] ProgressiveMesh decode_progressive_mesh(std::span<const std::byte> data, const std::string& path,
                                                      PmFileInfo* info = nullptr,
                                                      std::size_t max_splits = static_cast<std::size_t>(-1));

/// Reads a .pm file (see decode_progressive_mesh). Throws IoError when the file cannot be read or is malformed.
[[nodiscard]] ProgressiveMesh read_progressive_mesh(const std::filesystem::path& path, PmFileInfo* info = nullptr,
                                                    std::size_t max_splits = static_cast<std::size_t>(-1));

}  // namespace meshlod
