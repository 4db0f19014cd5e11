// Object File Format (Geomview OFF) reader and writer.
//
// Hand-written for the same reasons as the OBJ parser (see obj.cpp): one buffer, std::from_chars, no per-element
// allocation. The grammar is line-based in practice: a vertex's optional color is whatever numbers remain on its
// line, and a face's optional color is skipped with the rest of its line.
#include "meshlod/io/off.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>
#include <system_error>

#include "io/detail/common.hpp"
#include "io/detail/decimal_parse.hpp"
#include "io/detail/text_cursor.hpp"

namespace meshlod {
namespace {

using io_detail::TextCursor;

struct OffHeader {
  bool texture = false, color = false, normal = false, homogeneous = false, dimension = false;
};

/// Parses [ST][C][N][4][n]OFF; returns false if `word` is not such a keyword.
bool parse_keyword(std::string_view word, OffHeader& h) {
  if (word.size() < 3 || word.substr(word.size() - 3) != "OFF") return false;
  std::string_view prefix = word.substr(0, word.size() - 3);
  const auto take = [&](std::string_view flag) {
    if (prefix.substr(0, flag.size()) != flag) return false;
    prefix.remove_prefix(flag.size());
    return true;
  };
  h.texture = take("ST");
  h.color = take("C");
  h.normal = take("N");
  h.homogeneous = take("4");
  h.dimension = take("n");
  return prefix.empty();
}

// ---- fast paths for the common line forms --------------------------------------------------------------------
// A vertex line "x y z" and a triangle line "3 a b c" (blanks between, then the line's end) are read here without
// the general parser's per-token checks. A line in any other form (a sign '+', a comment, a face colour, a
// polygon, an index out of range, a non-finite number, ...) makes these return false with nothing consumed, and the
// general parser reads it: so the result, and every error, is the general parser's.

/// Blanks from `q`; false when there is none.
bool skip_blanks(const char*& q, const char* end) {
  const char* start = q;
  while (q != end && TextCursor::is_blank(*q)) ++q;
  return q != start;
}

/// Blanks, then the line's end: leaves `p` at the '\n'.
bool at_line_end(const char* q, const char* end, const char*& p) {
  skip_blanks(q, end);
  if (q == end || *q != '\n') return false;
  p = q;
  return true;
}

/// Three finite numbers, the first at `p`.
bool plain_vertex(const char*& p, const char* end, Vec3& out) {
  const char* q = p;
  for (int k = 0; k < 3; ++k) {
    if (k > 0 && !skip_blanks(q, end)) return false;
    const auto [stop, ec] = io_detail::parse_decimal(q, end, out[k]);
    if (ec != std::errc{} || !std::isfinite(out[k])) return false;
    q = stop;
  }
  return at_line_end(q, end, p);
}

/// "3", then three indices of at most 8 digits, each below `vertices`.
bool plain_triangle(const char*& p, const char* end, std::uint64_t vertices, Index (&out)[3]) {
  if (end - p < 2 || p[0] != '3' || !TextCursor::is_blank(p[1])) return false;
  const char* q = p + 1;
  for (Index& index : out) {
    if (!skip_blanks(q, end)) return false;
    std::uint64_t value = 0;
    const int n = io_detail::digit_run(q, end, value);
    q += n;
    if (n == 0 || value >= vertices || (q != end && !TextCursor::is_space(*q))) return false;
    index = static_cast<Index>(value);
  }
  return at_line_end(q, end, p);
}

}  // namespace

IndexedMesh read_off(std::span<const std::byte> data, const std::string& name, const ReadOptions& options) {
  TextCursor in(data, name);
  in.skip_space('#');
  if (in.at_end()) in.fail("empty file: expected an OFF header");
  OffHeader h;
  const std::string_view keyword = in.word();
  if (!parse_keyword(keyword, h)) {
    in.fail(fmt::format("not an OFF file: expected OFF, COFF, NOFF, CNOFF, STOFF or 4OFF, found '{}'",
                        keyword.substr(0, 24)));
  }
  if (!in.at_eol('#') && in.remaining() >= 6 && std::string_view(in.position(), 6) == "BINARY") {
    in.fail("binary OFF is not supported");
  }
  in.skip_space('#');
  int dimension = 3;
  if (h.dimension) {
    dimension = in.number<int>("the dimension of an nOFF file");
    if (dimension != 3) in.fail(fmt::format("only 3-dimensional nOFF is supported, not {}", dimension));
  }
  if (h.homogeneous) ++dimension;
  in.skip_space('#');
  const auto nv = in.number<std::uint64_t>("the vertex count");
  in.skip_space('#');
  const auto nf = in.number<std::uint64_t>("the face count");
  std::uint64_t ne = 0;
  in.try_number(ne);  // the edge count is optional in practice and unused
  const FileLocation where{in.line(), {}};
  io_detail::check_count(nv, 6, in.remaining(), options.max_elements, "vertices", name, where);
  io_detail::check_count(nf, 8, in.remaining(), options.max_elements, "faces", name, where);
  in.next_line();

  IndexedMesh mesh;
  io_detail::reserve_in_huge_pages(mesh.positions, static_cast<std::size_t>(nv));
  mesh.positions.resize(static_cast<std::size_t>(nv));
  if (h.normal) mesh.normals.resize(mesh.positions.size());
  if (h.color) mesh.colors.resize(mesh.positions.size(), Color::Ones());
  if (h.texture) mesh.uvs.resize(mesh.positions.size());
  const bool line_tail = h.color || h.texture;
  const bool plain_vertices = !h.homogeneous && !h.normal && !line_tail;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    in.skip_space('#');
    Vec3& p = mesh.positions[v];
    const char* eol = in.position();
    if (plain_vertices && plain_vertex(eol, in.end_of_text(), p)) {
      in.advance(static_cast<std::size_t>(eol - in.position()));
      continue;
    }
    p.x() = in.coordinate("vertex x coordinate");
    p.y() = in.coordinate("vertex y coordinate");
    p.z() = in.coordinate("vertex z coordinate");
    if (h.homogeneous) {
      const double w = in.coordinate("vertex w coordinate");
      if (w == 0.0) in.fail("homogeneous vertex with w = 0");
      p /= w;
    }
    if (h.normal) {
      Vec3& n = mesh.normals[v];
      for (int k = 0; k < 3; ++k) n[k] = in.coordinate("normal component");
    }
    if (!line_tail) continue;
    // Colors (3 or 4 numbers) and texture coordinates (2) are what remains on the line.
    double tail[8];
    bool integer_color = true;
    int count = 0;
    while (!in.at_eol('#')) {
      const std::string_view w = in.word();
      if (count == 8) in.fail("too many numbers on a vertex line");
      const char* s = w.data() + (w.size() > 0 && w[0] == '+' ? 1 : 0);
      if (std::from_chars(s, w.data() + w.size(), tail[count]).ec != std::errc{} || !std::isfinite(tail[count])) {
        in.fail(fmt::format("expected a vertex color or texture coordinate, found '{}'", w.substr(0, 24)));
      }
      if (count < 4 && w.find_first_of(".eE") != std::string_view::npos) integer_color = false;
      ++count;
    }
    int color_count = count - (h.texture ? 2 : 0);
    if (h.texture) {
      if (count < 2) in.fail("missing texture coordinates on a vertex line");
      mesh.uvs[v] = Vec2(tail[count - 2], tail[count - 1]);
    }
    if (h.color) {
      if (color_count < 3 || color_count > 4) {
        in.fail(fmt::format("expected 3 or 4 color components on a vertex line, found {}", color_count));
      }
      // Geomview: integer components are 0..255. Files that write 0/1 integers mean 0..1, so only integers above
      // 1 switch to the 0..255 scale.
      const bool bytes = integer_color && std::any_of(tail, tail + color_count, [](double c) { return c > 1.0; });
      const float scale = bytes ? 1.0f / 255.0f : 1.0f;
      for (int k = 0; k < color_count; ++k) mesh.colors[v][k] = static_cast<float>(tail[k]) * scale;
    }
    in.next_line();
  }

  bool has_polygons = false;
  std::uint64_t short_faces = 0;
  io_detail::reserve_in_huge_pages(mesh.indices, static_cast<std::size_t>(nf) * 3);
  for (std::uint64_t f = 0; f < nf; ++f) {
    in.skip_space('#');
    Index triangle[3];
    const char* eol = in.position();
    if (mesh.indices.size() + 3 <= options.max_elements && plain_triangle(eol, in.end_of_text(), nv, triangle)) {
      mesh.indices.insert(mesh.indices.end(), triangle, triangle + 3);
      in.advance(static_cast<std::size_t>(eol - in.position()));
      in.next_line();
      if (has_polygons) mesh.face_offsets.push_back(static_cast<Index>(mesh.indices.size()));
      continue;
    }
    const auto n = in.number<std::uint64_t>("a face's corner count");
    if (n > (in.remaining() + 1) / 2) {
      in.fail(fmt::format("face with {} corners is truncated: only {} bytes remain", n, in.remaining()));
    }
    const std::size_t first = mesh.indices.size();
    for (std::uint64_t k = 0; k < n; ++k) {
      const auto i = in.number<std::int64_t>("a vertex index");
      if (i < 0 || static_cast<std::uint64_t>(i) >= nv) {
        in.fail(fmt::format("vertex index {} is out of range: the file has {} vertices", i, nv));
      }
      mesh.indices.push_back(static_cast<Index>(i));
    }
    if (mesh.indices.size() > options.max_elements) in.fail("too many face corners (ReadOptions::max_elements)");
    in.next_line();  // skips a face color
    if (n < 3) {
      ++short_faces;
      mesh.indices.resize(first);
      continue;
    }
    if (n != 3 && !has_polygons) {
      has_polygons = true;
      for (std::size_t k = 0; k <= first; k += 3) mesh.face_offsets.push_back(static_cast<Index>(k));
    }
    if (has_polygons) mesh.face_offsets.push_back(static_cast<Index>(mesh.indices.size()));
  }
  if (short_faces != 0) {
    io_detail::warn(options, name, fmt::format("skipped {} faces with fewer than 3 corners", short_faces));
  }
  io_detail::finish_faces(mesh, options);
  return mesh;
}

std::string write_off(const IndexedMesh& mesh, const WriteOptions& options) {
  using io_detail::append_number;
  std::string out;
  out.reserve(mesh.positions.size() * 40 + mesh.indices.size() * 10 + 64);
  io_detail::advise_huge_pages(out.data(), out.capacity());
  const bool colors = !mesh.colors.empty();
  out += colors ? "COFF\n" : "OFF\n";
  out += fmt::format("{} {} 0\n", mesh.positions.size(), mesh.face_count());
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3& p = mesh.positions[v];
    for (int k = 0; k < 3; ++k) {
      if (k) out += ' ';
      append_number(out, p[k], options.precision);
    }
    if (colors) {
      // Written as floats with a decimal point, so a reader cannot mistake them for 0..255 integers.
      for (int k = 0; k < 4; ++k) {
        char buffer[32];
        const auto r = fmt::format_to_n(buffer, sizeof buffer, " {:.6f}", mesh.colors[v][k]);
        out.append(buffer, r.out);
      }
    }
    out += '\n';
  }
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto corners = mesh.face(f);
    append_number(out, std::uint64_t{corners.size()});
    for (Index i : corners) {
      out += ' ';
      append_number(out, std::uint64_t{i});
    }
    out += '\n';
  }
  return out;
}

}  // namespace meshlod
