#include "meshlod/terrain/terrain_sequence.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include <fmt/format.h>

#include "io/detail/file_buffer.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/io/atomic_file.hpp"

namespace meshlod {
namespace {

constexpr char kMagic[8] = {'M', 'L', 'T', 'S', 'E', 'Q', '1', '\0'};

template <typename T>
void put(std::string& out, const T& value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

class Reader {
 public:
  Reader(std::span<const std::byte> data, std::string name) : data_(data), name_(std::move(name)) {}
  template <typename T>
  T get() {
    need(sizeof(T));
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  void need(std::uint64_t bytes) const {
    if (bytes > data_.size() - pos_) fail("truncated file");
  }
  [[noreturn]] void fail(const std::string& reason) const {
    throw IoError(name_, {.line = {}, .byte_offset = pos_}, reason);
  }
  [[nodiscard]] std::size_t remaining() const { return data_.size() - pos_; }

 private:
  std::span<const std::byte> data_;
  std::string name_;
  std::size_t pos_ = 0;
};

}  // namespace

std::size_t TerrainSequence::level_for_error(double max_error) const {
  for (std::size_t k = base; k < level_error.size(); ++k) {
    if (level_error[k] <= max_error) return k;
  }
  return finest_level();
}

std::size_t TerrainSequence::level_for_faces(std::size_t faces) const {
  // Face counts grow by 1 or 2 per level: monotone, so binary search.
  if (level_faces.size() <= base) return base;
  const auto begin = level_faces.begin() + static_cast<std::ptrdiff_t>(base);
  const auto it = std::upper_bound(begin, level_faces.end(), static_cast<std::uint32_t>(std::min<std::size_t>(faces, 0xffffffffu)));
  if (it == begin) return base;
  return static_cast<std::size_t>(it - level_faces.begin()) - 1;
}

IndexedMesh TerrainSequence::extract(std::size_t level) const {
  if (level < base || level > finest_level()) {
    throw InvalidInput(fmt::format("TerrainSequence::extract: level {} outside [{}, {}]", level, base, finest_level()));
  }
  IndexedMesh mesh;
  mesh.positions.reserve(level);
  for (std::size_t i = 0; i < level; ++i) {
    mesh.positions.emplace_back(geo.x(vertices[i].column), geo.y(vertices[i].row),
                                static_cast<double>(vertices[i].height));
  }
  mesh.indices.reserve(level_faces.size() > level ? 3 * std::size_t{level_faces[level]} : 6 * level);
  for (const Triangle& t : triangles) {
    if (t.born > level) break;
    if (t.died > level) mesh.add_triangle(t.v[0], t.v[1], t.v[2]);
  }
  return mesh;
}

void TerrainSequence::save(const std::filesystem::path& path) const {
  std::string out(kMagic, sizeof(kMagic));
  put<std::uint64_t>(out, width);
  put<std::uint64_t>(out, height);
  put<double>(out, geo.origin_x);
  put<double>(out, geo.origin_y);
  put<double>(out, geo.cell_x);
  put<double>(out, geo.cell_y);
  put<std::uint64_t>(out, base);
  put<std::uint64_t>(out, vertices.size());
  put<std::uint64_t>(out, triangles.size());
  for (const Vertex& v : vertices) {
    put(out, v.column);
    put(out, v.row);
    put(out, v.height);
  }
  for (std::size_t k = 0; k <= vertices.size(); ++k) put<double>(out, k < level_error.size() ? level_error[k] : 0.0);
  for (std::size_t k = 0; k <= vertices.size(); ++k) put<std::uint32_t>(out, k < level_faces.size() ? level_faces[k] : 0);
  for (const Triangle& t : triangles) {
    for (Index v : t.v) put(out, v);
    put(out, t.born);
    put(out, t.died);
  }
  write_file_atomically(path, out);
}

TerrainSequence TerrainSequence::load(const std::filesystem::path& path) {
  const io_detail::FileBuffer buffer = io_detail::FileBuffer::read(path);
  Reader in(buffer.bytes(), path.string());
  char magic[8];
  for (char& c : magic) c = in.get<char>();
  if (std::memcmp(magic, kMagic, 8) != 0) in.fail("not a meshlod terrain sequence (bad magic)");
  TerrainSequence seq;
  seq.width = in.get<std::uint64_t>();
  seq.height = in.get<std::uint64_t>();
  seq.geo.origin_x = in.get<double>();
  seq.geo.origin_y = in.get<double>();
  seq.geo.cell_x = in.get<double>();
  seq.geo.cell_y = in.get<double>();
  seq.base = in.get<std::uint64_t>();
  const auto nv = in.get<std::uint64_t>();
  const auto nt = in.get<std::uint64_t>();
  if (seq.width == 0 || seq.height == 0 || seq.width > 0xffffffffu || seq.height > 0xffffffffu) in.fail("bad grid size");
  // Sizes are checked against the bytes present before anything is allocated.
  const std::uint64_t per_vertex = 16 + 8 + 4, per_triangle = 20;
  if (nv > in.remaining() / per_vertex || nt > in.remaining() / per_triangle ||
      nv * per_vertex + 12 + nt * per_triangle != in.remaining()) {
    in.fail("vertex/triangle counts do not match the file size");
  }
  if (seq.base > nv) in.fail("base level above the vertex count");
  seq.vertices.resize(nv);
  for (auto& v : seq.vertices) {
    v.column = in.get<std::uint32_t>();
    v.row = in.get<std::uint32_t>();
    v.height = in.get<double>();
    if (v.column >= seq.width || v.row >= seq.height) in.fail("vertex outside the grid");
  }
  seq.level_error.resize(nv + 1);
  for (auto& e : seq.level_error) e = in.get<double>();
  seq.level_faces.resize(nv + 1);
  for (auto& f : seq.level_faces) f = in.get<std::uint32_t>();
  seq.triangles.resize(nt);
  std::uint32_t last_born = 0;
  for (auto& t : seq.triangles) {
    for (Index& v : t.v) {
      v = in.get<std::uint32_t>();
      if (v >= nv) in.fail("triangle vertex index out of range");
    }
    t.born = in.get<std::uint32_t>();
    t.died = in.get<std::uint32_t>();
    if (t.born < last_born || t.died <= t.born) in.fail("triangle lifetimes out of order");
    last_born = t.born;
  }
  return seq;
}

}  // namespace meshlod
