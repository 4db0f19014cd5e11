#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>

#include "meshlod/core/error.hpp"
#include "meshlod/core/indexed_mesh.hpp"

/// Reading and writing meshes: one entry point per direction that dispatches on the format.
///
///   read_mesh(path)   ── format from ReadOptions, else the extension, else the magic bytes ──► read_<format>
///   write_mesh(path)  ── format from WriteOptions, else the extension ──► write_<format> ──► atomic file
///
/// Every reader takes the whole file as one byte span (see detail/file_buffer.hpp), so the file is read once by one
/// primitive and the parsers never touch the file system. Formats and their limits: docs/FORMATS.md.
namespace meshlod {

/// A mesh file format. `automatic` means: decide from the file name, then (reading only) from the content.
enum class FileFormat { automatic, obj, ply, off, stl, gltf, glb };

/// The lower-case name of a format ("obj", ..., "automatic").
[[nodiscard]] const char* format_name(FileFormat format);

/// Settings of read_mesh() and the read_<format>() functions.
struct ReadOptions {
  FileFormat format = FileFormat::automatic;
  /// Keep polygons as they are in the file (IndexedMesh::face_offsets); false triangulates them with
  /// meshlod::triangulate().
  bool keep_polygons = false;
  /// Receives non-fatal remarks (ignored mtllib, skipped faces of fewer than 3 corners, trailing bytes). May be empty.
  std::function<void(const std::string&)> warn = {};
  /// Upper bound on any element count (vertices, faces, corners) a file may declare or contain; larger counts are
  /// rejected with IoError before anything is allocated. The default allows ~250 M vertices.
  std::uint64_t max_elements = std::uint64_t{1} << 28;
};

/// Settings of write_mesh() and the write_<format>() functions.
struct WriteOptions {
  FileFormat format = FileFormat::automatic;
  /// PLY and STL: binary (default) or ASCII. Other formats ignore it (glTF vs GLB is chosen by `format`).
  bool binary = true;
  /// PLY binary only: big-endian instead of little-endian.
  bool big_endian = false;
  /// Significant digits of numbers in text formats, 1..17; 9 round-trips float exactly, 17 double exactly;
  /// 0 writes the shortest text that round-trips the double exactly.
  int precision = 9;
};

/// The format a path names by its extension (case-insensitive: .obj .ply .off .stl .gltf .glb);
/// FileFormat::automatic when the extension is none of these.
[[nodiscard]] FileFormat format_from_path(const std::filesystem::path& path);

/// The format of file content recognised by its first bytes ("ply", "glTF", "{", "OFF" and its variants, "solid",
/// OBJ statements, a binary STL whose size matches its triangle count). FileFormat::automatic when unknown.
[[nodiscard]] FileFormat format_from_content(std::span<const std::byte> data);

/// Reads a mesh file. The format is options.format, else format_from_path(), else format_from_content().
/// The result satisfies check_consistent(); it is a triangle mesh unless options.keep_polygons.
/// Throws IoError naming the file, the line (text) or byte offset (binary) and the problem, for a missing or
/// unreadable file, a directory, an unknown format and any malformed content. O(file size).
[[nodiscard]] IndexedMesh read_mesh(const std::filesystem::path& path, const ReadOptions& options = {});

/// Reads a mesh from bytes in memory. `format` may be automatic (content detection only). `name_for_errors` is the
/// path printed in error messages. A .gltf read from memory cannot reference external files (only data: URIs).
/// Throws IoError like read_mesh().
[[nodiscard]] IndexedMesh read_mesh_from_memory(std::span<const std::byte> data, FileFormat format,
                                                const std::string& name_for_errors,
                                                const ReadOptions& options = {});

/// Writes a mesh file atomically (write_file_atomically(): an existing file is replaced only once the new one is
/// complete). The format is options.format, else format_from_path().
/// Throws InvalidInput if the mesh fails check_consistent(), IoError if the format is unknown or writing fails.
void write_mesh(const IndexedMesh& mesh, const std::filesystem::path& path, const WriteOptions& options = {});

/// Encodes a mesh into the bytes of a file of `format` (not automatic). Throws like write_mesh().
[[nodiscard]] std::string write_mesh_to_memory(const IndexedMesh& mesh, FileFormat format,
                                               const WriteOptions& options = {});

}  // namespace meshlod
