// Wavefront OBJ reader and writer.
//
// Hand-written rather than delegated to assimp or tinyobjloader: those build per-line strings, go through
// iostreams or a general scene graph, and load a multi-million-triangle file several times slower. Here the file
// is one buffer, numbers go through std::from_chars, and the only allocations are the growth of the output arrays.
#include "meshlod/io/obj.hpp"

#include <fmt/format.h>

#include <algorithm>

#include <cstring>
#include <string_view>
#include <unordered_map>

#include "io/detail/common.hpp"
#include "io/detail/text_cursor.hpp"

namespace meshlod {
namespace {

using io_detail::TextCursor;

/// One OBJ index reference, resolved against the current element count (1-based, negative = from the end).
struct Resolver {
  std::uint64_t pending_max = 0;  ///< largest forward reference seen (0-based + 1), checked at the end
  std::uint64_t pending_line = 0;

  Index resolve(long long raw, std::size_t count, TextCursor& in, const char* what) {
    if (raw > 0) {
      const auto index = static_cast<std::uint64_t>(raw);
      if (index > kInvalidIndex - 1) in.fail(fmt::format("{} index {} is too large", what, raw));
      // A forward reference is legal only if the element appears later: remember the worst one for the end.
      if (index > count && index > pending_max) {
        pending_max = index;
        pending_line = in.line();
      }
      return static_cast<Index>(index - 1);
    }
    if (raw == 0) in.fail(fmt::format("{} index 0 (OBJ indices start at 1)", what));
    if (static_cast<unsigned long long>(-(raw + 1)) >= count) {
      in.fail(fmt::format("relative {} index {} reaches before the first of the {} defined so far", what, raw, count));
    }
    return static_cast<Index>(static_cast<long long>(count) + raw);
  }

  void check(std::size_t count, const std::string& name, const char* what) const {
    if (pending_max > count) {
      throw IoError(name, FileLocation{pending_line, {}},
                    fmt::format("{} index {} is out of range: the file has {} of them", what, pending_max, count));
    }
  }
};

/// Lazily created per-corner index array: stays empty until the first corner that has the attribute.
struct LazyCornerIndices {
  std::vector<Index> indices;
  bool active = false;
  std::size_t expected = 0;  ///< corners expected in the file: reserved when the attribute first appears

  void push(Index value, std::size_t corner) {
    if (!active) {
      if (value == kInvalidIndex) return;
      active = true;
      indices.reserve(std::max(expected, corner + 1));
      indices.assign(corner, kInvalidIndex);
    }
    indices.push_back(value);
  }
};

template <typename T>
void finish_corner_attribute(CornerAttribute<T>& out, std::vector<T>& values, LazyCornerIndices& lazy,
                             std::size_t corners, const T& fallback) {
  if (!lazy.active) return;
  lazy.indices.resize(corners, kInvalidIndex);
  bool missing = false;
  for (Index& i : lazy.indices) {
    if (i == kInvalidIndex) {
      i = static_cast<Index>(values.size());
      missing = true;
    }
  }
  if (missing) values.push_back(fallback);
  out.values = std::move(values);
  out.indices = std::move(lazy.indices);
}

bool keyword_is(std::string_view word, std::string_view key) { return word == key; }

long long integer(TextCursor& in, const char* what) {
  long long value = 0;
  if (!in.try_integer(value)) in.fail_expected(what);
  return value;
}

/// Line counts by kind, from one memchr pass: lets the reader reserve its arrays once instead of growing them
/// (a multi-million-line file otherwise spends a tenth of its time in reallocation copies).
struct LineCounts {
  std::size_t v = 0, vt = 0, vn = 0, f = 0;
};

LineCounts count_lines(std::span<const std::byte> data) {
  LineCounts c;
  const char* p = reinterpret_cast<const char*>(data.data());
  const char* end = p + data.size();
  while (p < end) {
    if (end - p >= 2) {
      if (p[0] == 'v') {
        if (p[1] == ' ') {
          ++c.v;
        } else if (p[1] == 't') {
          ++c.vt;
        } else if (p[1] == 'n') {
          ++c.vn;
        }
      } else if (p[0] == 'f' && p[1] == ' ') {
        ++c.f;
      }
    }
    const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(end - p));
    if (nl == nullptr) break;
    p = static_cast<const char*>(nl) + 1;
  }
  return c;
}

}  // namespace

IndexedMesh read_obj(std::span<const std::byte> data, const std::string& name, const ReadOptions& options) {
  TextCursor in(data, name);
  in.set_terminators("/#");
  in.enable_line_continuations();
  IndexedMesh mesh;
  std::vector<Vec2> uv_values;
  std::vector<Vec3> normal_values;
  LazyCornerIndices uv_corners, normal_corners;
  std::vector<Color> colors;  // lazily sized like the corner arrays
  bool has_colors = false;
  Resolver v_res, vt_res, vn_res;
  std::unordered_map<std::string, std::int32_t> material_ids;
  std::int32_t current_material = -1;
  bool has_materials = false;
  bool has_polygons = false;
  std::uint64_t short_faces = 0;
  bool warned_mtllib = false;

  const LineCounts counts = count_lines(data);
  mesh.positions.reserve(counts.v);
  uv_values.reserve(counts.vt);
  normal_values.reserve(counts.vn);
  mesh.indices.reserve(3 * counts.f);
  io_detail::advise_huge_pages(mesh.positions);
  io_detail::advise_huge_pages(mesh.indices);
  uv_corners.expected = normal_corners.expected = 3 * counts.f;

  const auto check_limit = [&](std::size_t count, const char* what) {
    if (count >= options.max_elements) {
      in.fail(fmt::format("more than {} {} (ReadOptions::max_elements)", options.max_elements, what));
    }
  };

  while (true) {
    in.skip_space('#');
    if (in.at_end()) break;
    const char* line_start = in.position();
    const char c0 = line_start[0];
    const char c1 = in.remaining() > 1 ? line_start[1] : '\0';
    if (c0 == 'v' && TextCursor::is_blank(c1)) {
      in.advance(1);
      check_limit(mesh.positions.size(), "vertices");
      Vec3 p;
      p.x() = in.coordinate("vertex x coordinate");
      p.y() = in.coordinate("vertex y coordinate");
      p.z() = in.coordinate("vertex z coordinate");
      mesh.positions.push_back(p);
      double extra[4];
      int n_extra = 0;
      while (n_extra < 4 && in.try_number(extra[n_extra])) ++n_extra;
      if (n_extra >= 3) {
        if (!has_colors) {
          has_colors = true;
          colors.assign(mesh.positions.size() - 1, Color::Ones());
        }
        colors.emplace_back(static_cast<float>(extra[0]), static_cast<float>(extra[1]), static_cast<float>(extra[2]),
                            n_extra == 4 ? static_cast<float>(extra[3]) : 1.0f);
      } else if (has_colors) {
        colors.push_back(Color::Ones());
      }
      if (!in.at_eol('#')) in.fail_expected("the end of the vertex line");
    } else if (c0 == 'v' && c1 == 't' && in.remaining() > 2 && TextCursor::is_blank(line_start[2])) {
      in.advance(2);
      check_limit(uv_values.size(), "texture coordinates");
      Vec2 uv;
      uv.x() = in.coordinate("texture coordinate u");
      double v = 0.0;
      if (in.try_number(v) && !std::isfinite(v)) in.fail("non-finite texture coordinate v");
      uv.y() = v;
      double w = 0.0;
      in.try_number(w);
      if (!in.at_eol('#')) in.fail_expected("the end of the vt line");
      uv_values.push_back(uv);
    } else if (c0 == 'v' && c1 == 'n' && in.remaining() > 2 && TextCursor::is_blank(line_start[2])) {
      in.advance(2);
      check_limit(normal_values.size(), "normals");
      Vec3 n;
      n.x() = in.coordinate("normal x");
      n.y() = in.coordinate("normal y");
      n.z() = in.coordinate("normal z");
      if (!in.at_eol('#')) in.fail_expected("the end of the vn line");
      normal_values.push_back(n);
    } else if (c0 == 'f' && TextCursor::is_blank(c1)) {
      in.advance(1);
      const std::size_t first_corner = mesh.indices.size();
      check_limit(first_corner, "face corners");
      while (!in.at_eol('#')) {
        const auto v = integer(in, "a vertex index");
        mesh.indices.push_back(v_res.resolve(v, mesh.positions.size(), in, "vertex"));
        Index vt = kInvalidIndex, vn = kInvalidIndex;
        if (in.peek() == '/') {
          in.advance();
          if (in.peek() != '/') {
            const auto raw = integer(in, "a texture coordinate index");
            vt = vt_res.resolve(raw, uv_values.size(), in, "texture coordinate");
          }
          if (in.peek() == '/') {
            in.advance();
            const auto raw = integer(in, "a normal index");
            vn = vn_res.resolve(raw, normal_values.size(), in, "normal");
          }
        }
        const std::size_t corner = mesh.indices.size() - 1;
        uv_corners.push(vt, corner);
        normal_corners.push(vn, corner);
        if (!TextCursor::is_space(in.peek()) && in.peek() != '#' && !in.at_end() && !in.at_continuation()) {
          in.fail_expected("a face corner");
        }
      }
      const std::size_t n = mesh.indices.size() - first_corner;
      if (n < 3) {
        ++short_faces;
        mesh.indices.resize(first_corner);
        if (uv_corners.active) uv_corners.indices.resize(first_corner);
        if (normal_corners.active) normal_corners.indices.resize(first_corner);
      } else {
        if (n != 3 && !has_polygons) {
          has_polygons = true;
          mesh.face_offsets.reserve(first_corner / 3 + 2);
          for (std::size_t k = 0; k <= first_corner; k += 3) mesh.face_offsets.push_back(static_cast<Index>(k));
        }
        if (has_polygons) mesh.face_offsets.push_back(static_cast<Index>(mesh.indices.size()));
        if (has_materials) mesh.face_materials.push_back(current_material);
      }
    } else {
      const std::string_view key = in.word();
      if (keyword_is(key, "usemtl")) {
        const std::string material(in.rest_of_line());
        if (!has_materials) {
          has_materials = true;
          mesh.face_materials.assign(has_polygons ? mesh.face_offsets.size() - 1 : mesh.indices.size() / 3, -1);
        }
        auto [it, inserted] = material_ids.try_emplace(material, static_cast<std::int32_t>(mesh.material_names.size()));
        if (inserted) mesh.material_names.push_back(material);
        current_material = it->second;
      } else if (keyword_is(key, "mtllib")) {
        if (!warned_mtllib) {
          io_detail::warn(options, name,
                          fmt::format("line {}: mtllib '{}' ignored (materials are kept by name only)", in.line(),
                                      in.rest_of_line()));
          warned_mtllib = true;
        }
      }
      // o, g, s, l, p, vp, curves and surfaces: nothing to keep.
    }
    in.next_line();
  }

  v_res.check(mesh.positions.size(), name, "vertex");
  vt_res.check(uv_values.size(), name, "texture coordinate");
  vn_res.check(normal_values.size(), name, "normal");
  if (short_faces != 0) {
    io_detail::warn(options, name, fmt::format("skipped {} faces with fewer than 3 corners", short_faces));
  }
  if (has_colors) mesh.colors = std::move(colors);
  const std::size_t corners = mesh.indices.size();
  finish_corner_attribute(mesh.corner_uvs, uv_values, uv_corners, corners, Vec2(0, 0));
  finish_corner_attribute(mesh.corner_normals, normal_values, normal_corners, corners, Vec3(0, 0, 0));
  if (has_materials) {
    std::int32_t unnamed = -1;
    for (auto& m : mesh.face_materials) {
      if (m >= 0) continue;
      if (unnamed < 0) {
        unnamed = static_cast<std::int32_t>(mesh.material_names.size());
        mesh.material_names.emplace_back("default");
      }
      m = unnamed;
    }
  }
  io_detail::finish_faces(mesh, options);
  return mesh;
}

std::string write_obj(const IndexedMesh& mesh, const WriteOptions& options) {
  using io_detail::append_number;
  const int precision = options.precision;
  std::string out;
  out.reserve(mesh.positions.size() * 40 + mesh.indices.size() * 12 + 64);
  io_detail::advise_huge_pages(out.data(), out.capacity());
  out += "# written by meshlod\n";
  const bool colors = !mesh.colors.empty();
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3& p = mesh.positions[v];
    out += "v ";
    append_number(out, p.x(), precision);
    out += ' ';
    append_number(out, p.y(), precision);
    out += ' ';
    append_number(out, p.z(), precision);
    if (colors) {
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        append_number(out, static_cast<double>(mesh.colors[v][k]), precision);
      }
    }
    out += '\n';
  }
  // Corner attributes win over per-vertex ones: they carry the seams.
  const bool corner_uv = !mesh.corner_uvs.empty();
  const bool vertex_uv = !corner_uv && !mesh.uvs.empty();
  const bool corner_n = !mesh.corner_normals.empty();
  const bool vertex_n = !corner_n && !mesh.normals.empty();
  for (const Vec2& uv : corner_uv ? mesh.corner_uvs.values : mesh.uvs) {
    out += "vt ";
    append_number(out, uv.x(), precision);
    out += ' ';
    append_number(out, uv.y(), precision);
    out += '\n';
  }
  for (const Vec3& n : corner_n ? mesh.corner_normals.values : mesh.normals) {
    out += "vn ";
    append_number(out, n.x(), precision);
    out += ' ';
    append_number(out, n.y(), precision);
    out += ' ';
    append_number(out, n.z(), precision);
    out += '\n';
  }
  std::int32_t material = -1;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    if (!mesh.face_materials.empty() && mesh.face_materials[f] != material) {
      material = mesh.face_materials[f];
      out += "usemtl ";
      out += mesh.material_names[static_cast<std::size_t>(material)];
      out += '\n';
    }
    out += 'f';
    const std::size_t begin = mesh.face_begin(f), end = begin + mesh.face_size(f);
    for (std::size_t c = begin; c < end; ++c) {
      const Index v = mesh.indices[c];
      out += ' ';
      append_number(out, std::uint64_t{v} + 1);
      const bool has_uv = corner_uv || vertex_uv, has_n = corner_n || vertex_n;
      if (has_uv || has_n) {
        out += '/';
        if (has_uv) append_number(out, std::uint64_t{corner_uv ? mesh.corner_uvs.indices[c] : v} + 1);
        if (has_n) {
          out += '/';
          append_number(out, std::uint64_t{corner_n ? mesh.corner_normals.indices[c] : v} + 1);
        }
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace meshlod
