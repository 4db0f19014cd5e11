#pragma once

// Reading an OBJ file as chunks of whole lines parsed side by side (src/io/obj.cpp).

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/io/mesh_io.hpp"

namespace meshlod::io_detail {

/// Lines of an OBJ text counted by statement: lets the reader reserve its arrays once instead of growing them (a
/// multi-million-line file otherwise spends a tenth of its time in reallocation copies), and gives each chunk the
/// number of its first line.
struct ObjLineCounts {
  std::size_t newlines = 0;
  std::size_t v = 0, vt = 0, vn = 0, f = 0;  ///< lines starting "v ", "vt", "vn", "f "

  ObjLineCounts& operator+=(const ObjLineCounts& other);
};

/// One pass over the text, 16 bytes at a time where SSE2 is available (per-line memchr calls cost the reader
/// 14 % of its time on a 233 MB file).
[[nodiscard]] ObjLineCounts count_obj_lines(std::span<const char> text);

/// Splits the text into at most `parts` pieces of whole lines of about equal size. A piece never begins after a
/// line that ends in a continuation backslash, so every piece parses on its own.
[[nodiscard]] std::vector<std::span<const char>> split_obj_lines(std::span<const char> text, std::size_t parts);

/// read_obj() with the text split into at most `parts` pieces parsed in parallel (on as many threads as TBB may use,
/// at most one per piece) and joined in order. The result
/// equals the one-piece parse; when a piece cannot be parsed on its own (a relative index reaching into an
/// earlier piece) or the file has an error, the whole text is parsed as one piece, so errors name the first
/// offending line exactly as a serial reader would. `parsed_serially`, when given, tells which happened.
[[nodiscard]] IndexedMesh read_obj_in_parts(std::span<const std::byte> data, const std::string& name,
                                            const ReadOptions& options, std::size_t parts,
                                            bool* parsed_serially = nullptr);

}  // namespace meshlod::io_detail
