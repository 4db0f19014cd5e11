#include "meshlod/io/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <string_view>

#include "io/detail/file_buffer.hpp"
#include "meshlod/io/atomic_file.hpp"
#include "meshlod/io/gltf.hpp"
#include "meshlod/io/obj.hpp"
#include "meshlod/io/off.hpp"
#include "meshlod/io/ply.hpp"
#include "meshlod/io/stl.hpp"

namespace meshlod {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view as_text(std::span<const std::byte> data) {
  return {reinterpret_cast<const char*>(data.data()), data.size()};
}

/// The first word after blanks, newlines and '#' comments.
std::string_view first_word(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    if (is_space(s[i])) {
      ++i;
    } else if (s[i] == '#') {
      while (i < s.size() && s[i] != '\n') ++i;
    } else {
      break;
    }
  }
  std::size_t j = i;
  while (j < s.size() && !is_space(s[j]) && j - i < 64) ++j;
  return s.substr(i, j - i);
}

bool is_off_keyword(std::string_view w) {
  if (w.size() < 3 || w.size() > 10 || w.substr(w.size() - 3) != "OFF") return false;
  return std::all_of(w.begin(), w.end(), [](char c) { return std::strchr("STCN4nOF", c) != nullptr; });
}

}  // namespace

const char* format_name(FileFormat format) {
  switch (format) {
    case FileFormat::automatic: return "automatic";
    case FileFormat::obj: return "obj";
    case FileFormat::ply: return "ply";
    case FileFormat::off: return "off";
    case FileFormat::stl: return "stl";
    case FileFormat::gltf: return "gltf";
    case FileFormat::glb: return "glb";
  }
  return "unknown";
}

FileFormat format_from_path(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return FileFormat::obj;
  if (ext == ".ply") return FileFormat::ply;
  if (ext == ".off") return FileFormat::off;
  if (ext == ".stl") return FileFormat::stl;
  if (ext == ".gltf") return FileFormat::gltf;
  if (ext == ".glb") return FileFormat::glb;
  return FileFormat::automatic;
}

FileFormat format_from_content(std::span<const std::byte> data) {
  const std::string_view text = as_text(data);
  if (text.starts_with("ply\n") || text.starts_with("ply\r\n")) return FileFormat::ply;
  if (text.starts_with("glTF")) return FileFormat::glb;
  if (data.size() >= 84) {
    std::uint32_t count = 0;
    std::memcpy(&count, data.data() + 80, 4);
    if (84 + 50 * std::uint64_t{count} == data.size()) return FileFormat::stl;
  }
  const std::string_view word = first_word(text);
  if (word.starts_with("{")) return FileFormat::gltf;
  if (is_off_keyword(word)) return FileFormat::off;
  if (word == "solid") return FileFormat::stl;
  static constexpr std::string_view kObjWords[] = {"v", "vt", "vn", "f", "o", "g", "s", "usemtl", "mtllib", "vp", "l"};
  if (std::find(std::begin(kObjWords), std::end(kObjWords), word) != std::end(kObjWords)) return FileFormat::obj;
  return FileFormat::automatic;
}

namespace {

IndexedMesh read_bytes(std::span<const std::byte> data, FileFormat format, const std::string& name,
                       const std::filesystem::path& base_dir, const ReadOptions& options) {
  if (format == FileFormat::automatic) format = format_from_content(data);
  if (data.empty()) throw IoError(name, FileLocation{{}, 0}, "empty file");
  IndexedMesh mesh;
  switch (format) {
    case FileFormat::obj: mesh = read_obj(data, name, options); break;
    case FileFormat::ply: mesh = read_ply(data, name, options); break;
    case FileFormat::off: mesh = read_off(data, name, options); break;
    case FileFormat::stl: mesh = read_stl(data, name, options); break;
    case FileFormat::gltf: mesh = read_gltf(data, false, name, base_dir, options); break;
    case FileFormat::glb: mesh = read_gltf(data, true, name, base_dir, options); break;
    case FileFormat::automatic:
      throw IoError(name, FileLocation{{}, 0}, "unknown file format (neither the extension nor the content is known)");
  }
  try {
    check_consistent(mesh);
  } catch (const InvalidInput& e) {
    // Readers check as they parse; this is the safety net that keeps a malformed file from reaching algorithms.
    throw IoError(name, {}, std::string("inconsistent mesh: ") + e.what());
  }
  return mesh;
}

}  // namespace

IndexedMesh read_mesh(const std::filesystem::path& path, const ReadOptions& options) {
  FileFormat format = options.format;
  if (format == FileFormat::automatic) format = format_from_path(path);
  const auto buffer = io_detail::FileBuffer::read(path);
  std::filesystem::path base_dir = path.parent_path();
  if (base_dir.empty()) base_dir = ".";
  return read_bytes(buffer.bytes(), format, path.string(), base_dir, options);
}

IndexedMesh read_mesh_from_memory(std::span<const std::byte> data, FileFormat format,
                                  const std::string& name_for_errors, const ReadOptions& options) {
  if (options.format != FileFormat::automatic && format == FileFormat::automatic) format = options.format;
  return read_bytes(data, format, name_for_errors, {}, options);
}

std::string write_mesh_to_memory(const IndexedMesh& mesh, FileFormat format, const WriteOptions& options) {
  check_consistent(mesh);
  switch (format) {
    case FileFormat::obj: return write_obj(mesh, options);
    case FileFormat::ply: return write_ply(mesh, options);
    case FileFormat::off: return write_off(mesh, options);
    case FileFormat::stl: return write_stl(mesh, options);
    case FileFormat::gltf: return write_gltf(mesh, false, options);
    case FileFormat::glb: return write_gltf(mesh, true, options);
    case FileFormat::automatic: break;
  }
  throw InvalidInput("write_mesh_to_memory needs a concrete file format");
}

void write_mesh(const IndexedMesh& mesh, const std::filesystem::path& path, const WriteOptions& options) {
  FileFormat format = options.format;
  if (format == FileFormat::automatic) format = format_from_path(path);
  if (format == FileFormat::automatic) {
    throw IoError(path.string(), {},
                  fmt::format("cannot tell the format from the extension '{}'; use .obj .ply .off .stl .gltf .glb or "
                              "set WriteOptions::format",
                              path.extension().string()));
  }
  const std::string bytes = write_mesh_to_memory(mesh, format, options);
  write_file_atomically(path, bytes);
}

}  // namespace meshlod
