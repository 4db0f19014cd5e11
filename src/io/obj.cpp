// Wavefront OBJ reader and writer.
//
// Hand-written rather than delegated to assimp or tinyobjloader: those build per-line strings, go through
// iostreams or a general scene graph, and load a multi-million-triangle file several times slower. Here the file
// is one buffer, numbers go through std::from_chars, and the only allocations are the growth of the output arrays.
// A large file is cut into pieces of whole lines parsed on all cores and joined in order (io/detail/obj_chunks.hpp).
#include "meshlod/io/obj.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <system_error>
#include <thread>
#include <string_view>
#include <unordered_map>

#include "io/detail/common.hpp"
#include "io/detail/decimal_parse.hpp"
#include "io/detail/obj_chunks.hpp"
#include "io/detail/piece_slot.hpp"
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
      return positive(index, count, in);
    }
    if (raw == 0) in.fail(fmt::format("{} index 0 (OBJ indices start at 1)", what));
    if (static_cast<unsigned long long>(-(raw + 1)) >= count) {
      in.fail(fmt::format("relative {} index {} reaches before the first of the {} defined so far", what, raw, count));
    }
    return static_cast<Index>(static_cast<long long>(count) + raw);
  }

  /// A 1-based index known to fit an Index.
  Index positive(std::uint64_t index, std::size_t count, const TextCursor& in) {
    // A forward reference is legal only if the element appears later: remember the worst one for the end.
    if (index > count && index > pending_max) {
      pending_max = index;
      pending_line = in.line();
    }
    return static_cast<Index>(index - 1);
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
      io_detail::reserve_in_huge_pages(indices, std::max(expected, corner + 1));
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

// ---- fast paths for the common statement forms ---------------------------------------------------------------
// A line in the form of almost every line of a large file is read here without the general parser's per-token
// checks (continuations, comments, terminators, signs). A line in any other form makes these return false with
// nothing consumed, and the general parser reads it: so the result, and every error, is the general parser's.

bool is_digit(char c) { return static_cast<unsigned char>(c - '0') < 10; }

/// Up to `max` finite numbers, each after blanks, then the line's end; returns how many were read and leaves `p`
/// at the '\n', or returns 0.
int plain_numbers(const char*& p, const char* end, double* out, int max) {
  const char* at = p;
  for (int k = 0;; ++k) {
    const char* q = at;
    while (q != end && TextCursor::is_blank(*q)) ++q;
    if (q != end && *q == '\n') {
      p = q;
      return k;
    }
    if (q == at || k == max) return 0;  // no blank before the number, or one number too many
    const auto [stop, ec] = io_detail::parse_decimal(q, end, out[k]);
    if (ec != std::errc{} || !std::isfinite(out[k])) return 0;
    at = stop;
  }
}

/// A positive index of at most 8 digits (never too large for an Index, never 0 in a valid file).
bool plain_index(const char*& p, const char* end, std::uint64_t& out) {
  const int n = io_detail::digit_run(p, end, out);
  p += n;
  return n != 0 && out != 0 && !(p != end && is_digit(*p));
}

/// One face corner as written: 1-based vertex, texture and normal indices (0 where absent).
struct PlainCorner {
  std::uint64_t v = 0, vt = 0, vn = 0;
};

/// "v", "v/t", "v/t/n" or "v//n" three times, each after blanks, then the line's end; leaves `p` at the '\n'.
bool plain_triangle(const char*& p, const char* end, PlainCorner (&corners)[3]) {
  const char* at = p;
  for (PlainCorner& c : corners) {
    c = PlainCorner{};
    const char* q = at;
    while (q != end && TextCursor::is_blank(*q)) ++q;
    if (q == at || !plain_index(q, end, c.v)) return false;
    if (q != end && *q == '/') {
      ++q;
      if (q != end && *q != '/' && !plain_index(q, end, c.vt)) return false;
      if (q != end && *q == '/') {
        ++q;
        if (!plain_index(q, end, c.vn)) return false;
      }
    }
    at = q;
  }
  while (at != end && TextCursor::is_blank(*at)) ++at;
  if (at == end || *at != '\n') return false;
  p = at;
  return true;
}

/// Marks a face read before its piece's first usemtl in a piece that is not the file's first: its material is the
/// one in effect at the end of the previous piece, known only when the pieces are joined.
constexpr std::int32_t kMaterialFromPreviousPiece = -2;

/// Thrown by a piece that cannot be parsed on its own (a relative index reaching into an earlier piece).
struct PieceNeedsItsPredecessors {};

/// The file's four large arrays, which the pieces write in place (io/detail/piece_slot.hpp).
struct ObjArrays {
  std::vector<Vec3> positions;
  std::vector<Vec2> uv_values;
  std::vector<Vec3> normal_values;
  std::vector<Index> indices;
};

/// How many vertices and face corners pieces hold.
struct PieceSizes {
  std::size_t vertices = 0, corners = 0;
};

/// What one piece of whole lines of the file parses to; the pieces are joined in order by append().
struct ObjPiece {
  bool first = true;  ///< the file's first piece: no statement precedes it
  io_detail::PieceSlot<Vec3> positions;
  std::vector<Color> colors;  // lazily sized like the corner arrays
  bool has_colors = false;
  io_detail::PieceSlot<Vec2> uv_values;
  io_detail::PieceSlot<Vec3> normal_values;
  io_detail::PieceSlot<Index> indices;
  LazyCornerIndices uv_corners, normal_corners;
  std::vector<Index> face_offsets;  ///< relative to this piece's corners; filled once a polygon appears
  bool has_polygons = false;
  std::vector<std::int32_t> face_materials;  ///< ids into material_names; filled once a usemtl appears
  bool has_materials = false;
  std::vector<std::string> material_names;
  std::unordered_map<std::string, std::int32_t> material_ids;
  std::int32_t current_material = -1;
  Resolver v_res, vt_res, vn_res;
  std::uint64_t short_faces = 0;
  std::uint64_t mtllib_line = 0;  ///< line of the first mtllib (0: none), reported once the file is read
  std::string mtllib;

  [[nodiscard]] std::size_t face_count(std::size_t corners) const {
    return has_polygons ? face_offsets.size() - 1 : corners / 3;
  }
  /// The whole file in one piece: its own vectors, reserved to the counts.
  void reserve(const io_detail::ObjLineCounts& counts);
  /// One of several pieces: parts of the file's arrays, sized to the counts of the pieces before and of this one.
  void use_parts(ObjArrays& file, const io_detail::ObjLineCounts& before, const io_detail::ObjLineCounts& counts);
  void parse(TextCursor& in, const ReadOptions& options);
  /// Joins the piece after this one, whose array values are joined already (join_arrays): `joined` counts those of
  /// this piece and the pieces it joined, `added` those of `next`.
  void append(ObjPiece&& next, const PieceSizes& joined, const PieceSizes& added);
};

template <typename T>
void reserve_own(io_detail::PieceSlot<T>& slot, std::size_t count) {
  io_detail::reserve_in_huge_pages(slot.extra(), count);
}

void ObjPiece::reserve(const io_detail::ObjLineCounts& counts) {
  reserve_own(positions, counts.v);
  reserve_own(uv_values, counts.vt);
  reserve_own(normal_values, counts.vn);
  reserve_own(indices, 3 * counts.f);
  uv_corners.expected = normal_corners.expected = 3 * counts.f;
}

void ObjPiece::use_parts(ObjArrays& file, const io_detail::ObjLineCounts& before,
                         const io_detail::ObjLineCounts& counts) {
  positions = {file.positions.data() + before.v, counts.v};
  uv_values = {file.uv_values.data() + before.vt, counts.vt};
  normal_values = {file.normal_values.data() + before.vn, counts.vn};
  indices = {file.indices.data() + 3 * before.f, 3 * counts.f};
  uv_corners.expected = normal_corners.expected = 3 * counts.f;
}

void ObjPiece::parse(TextCursor& in, const ReadOptions& options) {
  const auto check_limit = [&](std::size_t count, const char* what) {
    if (count >= options.max_elements) {
      in.fail(fmt::format("more than {} {} (ReadOptions::max_elements)", options.max_elements, what));
    }
  };
  // Relative indices count back from the current element count, which a later piece does not know.
  const auto resolve = [&](Resolver& resolver, long long raw, std::size_t count, const char* what) {
    if (raw < 0 && !first) throw PieceNeedsItsPredecessors{};
    return resolver.resolve(raw, count, in, what);
  };

  while (true) {
    in.skip_space('#');
    if (in.at_end()) break;
    const char* line_start = in.position();
    const char c0 = line_start[0];
    const char c1 = in.remaining() > 1 ? line_start[1] : '\0';
    if (c0 == 'v' && TextCursor::is_blank(c1)) {
      in.advance(1);
      check_limit(positions.size(), "vertices");
      double xyz[3];
      const char* eol = in.position();
      if (!has_colors && plain_numbers(eol, in.end_of_text(), xyz, 3) == 3) {
        // The run of such lines is read here rather than through the statement loop, one line after the other.
        while (true) {
          positions.emplace_back(xyz[0], xyz[1], xyz[2]);
          in.advance(static_cast<std::size_t>(eol - in.position()));
          in.next_line();
          const char* next = in.position();
          if (in.remaining() < 2 || next[0] != 'v' || !TextCursor::is_blank(next[1])) break;
          check_limit(positions.size(), "vertices");
          eol = next + 1;
          if (plain_numbers(eol, in.end_of_text(), xyz, 3) != 3) break;
          in.advance(1);
        }
        continue;
      }
      Vec3 p;
      p.x() = in.coordinate("vertex x coordinate");
      p.y() = in.coordinate("vertex y coordinate");
      p.z() = in.coordinate("vertex z coordinate");
      positions.push_back(p);
      double extra[4];
      int n_extra = 0;
      while (n_extra < 4 && in.try_number(extra[n_extra])) ++n_extra;
      if (n_extra >= 3) {
        if (!has_colors) {
          has_colors = true;
          colors.assign(positions.size() - 1, Color::Ones());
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
      double uvw[3];
      const char* eol = in.position();
      if (plain_numbers(eol, in.end_of_text(), uvw, 3) >= 2) {
        uv_values.emplace_back(uvw[0], uvw[1]);
        in.advance(static_cast<std::size_t>(eol - in.position()));
        in.next_line();
        continue;
      }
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
      double xyz[3];
      const char* eol = in.position();
      if (plain_numbers(eol, in.end_of_text(), xyz, 3) == 3) {
        normal_values.emplace_back(xyz[0], xyz[1], xyz[2]);
        in.advance(static_cast<std::size_t>(eol - in.position()));
        in.next_line();
        continue;
      }
      Vec3 n;
      n.x() = in.coordinate("normal x");
      n.y() = in.coordinate("normal y");
      n.z() = in.coordinate("normal z");
      if (!in.at_eol('#')) in.fail_expected("the end of the vn line");
      normal_values.push_back(n);
    } else if (c0 == 'f' && TextCursor::is_blank(c1)) {
      in.advance(1);
      const std::size_t first_corner = indices.size();
      check_limit(first_corner, "face corners");
      const auto push_corner = [&](Index v, Index vt, Index vn) {
        indices.push_back(v);
        const std::size_t corner = indices.size() - 1;
        uv_corners.push(vt, corner);
        normal_corners.push(vn, corner);
      };
      PlainCorner plain[3];
      const char* eol = in.position();
      if (plain_triangle(eol, in.end_of_text(), plain)) {
        // The run of such lines is read here rather than through the statement loop, one line after the other.
        while (true) {
          for (const PlainCorner& c : plain) {
            indices.push_back(v_res.positive(c.v, positions.size(), in));
            if (uv_corners.active || normal_corners.active || c.vt != 0 || c.vn != 0) {
              const std::size_t corner = indices.size() - 1;
              uv_corners.push(c.vt == 0 ? kInvalidIndex : vt_res.positive(c.vt, uv_values.size(), in), corner);
              normal_corners.push(c.vn == 0 ? kInvalidIndex : vn_res.positive(c.vn, normal_values.size(), in),
                                  corner);
            }
          }
          if (has_polygons) face_offsets.push_back(static_cast<Index>(indices.size()));
          if (has_materials) face_materials.push_back(current_material);
          in.advance(static_cast<std::size_t>(eol - in.position()));
          in.next_line();
          const char* next = in.position();
          if (in.remaining() < 2 || next[0] != 'f' || !TextCursor::is_blank(next[1])) break;
          check_limit(indices.size(), "face corners");
          eol = next + 1;
          if (!plain_triangle(eol, in.end_of_text(), plain)) break;
          in.advance(1);
        }
        continue;
      }
      while (!in.at_eol('#')) {
        const auto v = integer(in, "a vertex index");
        const Index vertex = resolve(v_res, v, positions.size(), "vertex");
        Index vt = kInvalidIndex, vn = kInvalidIndex;
        if (in.peek() == '/') {
          in.advance();
          if (in.peek() != '/') {
            const auto raw = integer(in, "a texture coordinate index");
            vt = resolve(vt_res, raw, uv_values.size(), "texture coordinate");
          }
          if (in.peek() == '/') {
            in.advance();
            const auto raw = integer(in, "a normal index");
            vn = resolve(vn_res, raw, normal_values.size(), "normal");
          }
        }
        push_corner(vertex, vt, vn);
        if (!TextCursor::is_space(in.peek()) && in.peek() != '#' && !in.at_end() && !in.at_continuation()) {
          in.fail_expected("a face corner");
        }
      }
      const std::size_t n = indices.size() - first_corner;
      if (n < 3) {
        ++short_faces;
        indices.truncate(first_corner);
        if (uv_corners.active) uv_corners.indices.resize(first_corner);
        if (normal_corners.active) normal_corners.indices.resize(first_corner);
      } else {
        if (n != 3 && !has_polygons) {
          has_polygons = true;
          io_detail::reserve_in_huge_pages(face_offsets, std::max(first_corner, uv_corners.expected) / 3 + 2);
          for (std::size_t k = 0; k <= first_corner; k += 3) face_offsets.push_back(static_cast<Index>(k));
        }
        if (has_polygons) face_offsets.push_back(static_cast<Index>(indices.size()));
        if (has_materials) face_materials.push_back(current_material);
      }
    } else {
      const std::string_view key = in.word();
      if (keyword_is(key, "usemtl")) {
        const std::string material(in.rest_of_line());
        if (!has_materials) {
          has_materials = true;
          face_materials.assign(face_count(indices.size()), current_material);
        }
        auto [it, inserted] = material_ids.try_emplace(material, static_cast<std::int32_t>(material_names.size()));
        if (inserted) material_names.push_back(material);
        current_material = it->second;
      } else if (keyword_is(key, "mtllib")) {
        if (mtllib_line == 0) {
          mtllib_line = in.line();
          mtllib = in.rest_of_line();
        }
      }
      // o, g, s, l, p, vp, curves and surfaces: nothing to keep.
    }
    in.next_line();
  }
}

/// Appends `from`, whose values are all absent, `count` times with `fill`, or its values when present.
template <typename T>
void append_optional(std::vector<T>& to, bool& to_present, std::size_t to_size, std::vector<T>& from,
                     bool from_present, std::size_t count, const T& fill) {
  if (!to_present && !from_present) return;
  if (!to_present) {
    to.assign(to_size, fill);
    to_present = true;
  }
  if (from_present) {
    to.insert(to.end(), from.begin(), from.end());
  } else {
    to.insert(to.end(), count, fill);
  }
}

void append_corners(LazyCornerIndices& to, std::size_t to_corners, LazyCornerIndices& from, std::size_t corners) {
  append_optional(to.indices, to.active, to_corners, from.indices, from.active, corners, kInvalidIndex);
}

/// The later of two resolvers' worst forward references (the earlier line on a tie, as one serial pass keeps).
void merge_pending(Resolver& to, const Resolver& from) {
  if (from.pending_max > to.pending_max) to = from;
}

void ObjPiece::append(ObjPiece&& next, const PieceSizes& joined, const PieceSizes& added) {
  const std::size_t corners = joined.corners, faces = face_count(corners);
  const std::size_t next_faces = next.face_count(added.corners);
  append_optional(colors, has_colors, joined.vertices, next.colors, next.has_colors, added.vertices,
                  Color(Color::Ones()));
  append_corners(uv_corners, corners, next.uv_corners, added.corners);
  append_corners(normal_corners, corners, next.normal_corners, added.corners);

  if (has_polygons || next.has_polygons) {
    if (!has_polygons) {
      for (std::size_t k = 0; k <= corners; k += 3) face_offsets.push_back(static_cast<Index>(k));
      has_polygons = true;
    }
    const auto base = static_cast<Index>(corners);
    if (next.has_polygons) {
      for (std::size_t f = 1; f < next.face_offsets.size(); ++f) face_offsets.push_back(base + next.face_offsets[f]);
    } else {
      for (std::size_t k = 3; k <= added.corners; k += 3) face_offsets.push_back(base + static_cast<Index>(k));
    }
  }

  // Material ids are numbered in order of first use over the whole file; faces of `next` read before its first
  // usemtl continue the material in effect at the end of this one.
  const std::int32_t carried = current_material;
  std::vector<std::int32_t> ids(next.material_names.size());
  for (std::size_t m = 0; m < ids.size(); ++m) {
    auto [it, inserted] =
        material_ids.try_emplace(next.material_names[m], static_cast<std::int32_t>(material_names.size()));
    if (inserted) material_names.push_back(next.material_names[m]);
    ids[m] = it->second;
  }
  const auto global = [&](std::int32_t local) {
    return local == kMaterialFromPreviousPiece ? carried : ids[static_cast<std::size_t>(local)];
  };
  for (std::int32_t& m : next.face_materials) m = global(m);
  append_optional(face_materials, has_materials, faces, next.face_materials, next.has_materials, next_faces, carried);
  current_material = global(next.current_material);

  merge_pending(v_res, next.v_res);
  merge_pending(vt_res, next.vt_res);
  merge_pending(vn_res, next.vn_res);
  short_faces += next.short_faces;
  if (mtllib_line == 0) {
    mtllib_line = next.mtllib_line;
    mtllib = std::move(next.mtllib);
  }
  next = ObjPiece{};  // its memory is not needed any more
}

/// The mesh of the whole file from its joined pieces and arrays: forward references checked, warnings sent, corner
/// attributes and materials completed.
IndexedMesh finish(ObjPiece& file, ObjArrays& arrays, const std::string& name, const ReadOptions& options) {
  file.v_res.check(arrays.positions.size(), name, "vertex");
  file.vt_res.check(arrays.uv_values.size(), name, "texture coordinate");
  file.vn_res.check(arrays.normal_values.size(), name, "normal");
  if (file.mtllib_line != 0) {
    io_detail::warn(options, name,
                    fmt::format("line {}: mtllib '{}' ignored (materials are kept by name only)", file.mtllib_line,
                                file.mtllib));
  }
  if (file.short_faces != 0) {
    io_detail::warn(options, name, fmt::format("skipped {} faces with fewer than 3 corners", file.short_faces));
  }
  IndexedMesh mesh;
  mesh.positions = std::move(arrays.positions);
  mesh.indices = std::move(arrays.indices);
  if (file.has_polygons) mesh.face_offsets = std::move(file.face_offsets);
  if (file.has_colors) mesh.colors = std::move(file.colors);
  const std::size_t corners = mesh.indices.size();
  finish_corner_attribute(mesh.corner_uvs, arrays.uv_values, file.uv_corners, corners, Vec2(0, 0));
  finish_corner_attribute(mesh.corner_normals, arrays.normal_values, file.normal_corners, corners, Vec3(0, 0, 0));
  if (file.has_materials) {
    mesh.face_materials = std::move(file.face_materials);
    mesh.material_names = std::move(file.material_names);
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

/// Runs f(0) … f(n−1) on the calling thread and up to `threads` − 1 others, each taking the next piece not yet
/// taken, then rethrows the first exception in piece order. Pieces taken in turn rather than one per thread: the
/// vertex lines at a file's start parse ~1.5× slower per byte than face lines, so with one piece per thread the
/// first finished ~25 % after the second. Plain threads rather than TBB tasks: a thread that finishes first blocks
/// in join() where a TBB worker spins for more work, and on a busy machine that spinning took CPU time from the
/// piece still being parsed.
template <typename F>
void for_each_piece(std::size_t n, std::size_t threads, const F& f) {
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  const auto run = [&] {
    for (std::size_t k = next++; k < n; k = next++) {
      try {
        f(k);
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  };
  std::vector<std::jthread> others;  // joined however this function is left
  others.reserve(n);
  for (std::size_t t = 1; t < std::min(n, threads); ++t) {
    try {
      others.emplace_back(run);
    } catch (const std::system_error&) {
      break;  // no more threads to be had: the ones running take the rest
    }
  }
  run();
  for (std::jthread& t : others) t.join();
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

/// The pieces' values of one array, in piece order, in `array`.
template <typename T>
void join_slots_of(std::vector<T>& array, std::vector<ObjPiece>& pieces, io_detail::PieceSlot<T> ObjPiece::*member) {
  std::vector<io_detail::PieceSlot<T>> slots;
  slots.reserve(pieces.size());
  for (ObjPiece& piece : pieces) slots.push_back(std::move(piece.*member));
  io_detail::join_slots(array, std::span<io_detail::PieceSlot<T>>(slots));
}

void join_arrays(ObjArrays& arrays, std::vector<ObjPiece>& pieces) {
  join_slots_of(arrays.positions, pieces, &ObjPiece::positions);
  join_slots_of(arrays.uv_values, pieces, &ObjPiece::uv_values);
  join_slots_of(arrays.normal_values, pieces, &ObjPiece::normal_values);
  join_slots_of(arrays.indices, pieces, &ObjPiece::indices);
}

/// Parses the pieces side by side and joins them; throws PieceNeedsItsPredecessors or the first piece's error
/// when the pieces cannot stand for the file.
IndexedMesh read_pieces(const std::vector<std::span<const char>>& texts, const std::string& name,
                        const ReadOptions& options, std::size_t threads) {
  std::vector<io_detail::ObjLineCounts> counts(texts.size());
  for_each_piece(texts.size(), threads, [&](std::size_t k) { counts[k] = io_detail::count_obj_lines(texts[k]); });
  io_detail::ObjLineCounts total;
  for (const auto& c : counts) total += c;

  // One piece keeps growable vectors of its own; several write into the file's arrays, sized to the counts once
  // (positions are not filled: Eigen leaves them uninitialised).
  const bool several = texts.size() > 1;
  const auto over = [&](std::size_t count) { return count >= options.max_elements; };
  // Sized arrays are touched before any line is read: above the element limit, one serial pass names the line.
  if (several && (over(total.v) || over(total.vt) || over(total.vn) || over(3 * total.f))) {
    throw PieceNeedsItsPredecessors{};
  }
  ObjArrays arrays;
  if (several) {
    io_detail::reserve_in_huge_pages(arrays.positions, total.v);
    arrays.positions.resize(total.v);
    io_detail::reserve_in_huge_pages(arrays.uv_values, total.vt);
    arrays.uv_values.resize(total.vt);
    io_detail::reserve_in_huge_pages(arrays.normal_values, total.vn);
    arrays.normal_values.resize(total.vn);
    io_detail::reserve_in_huge_pages(arrays.indices, 3 * total.f);
    arrays.indices.resize(3 * total.f);
  }
  std::vector<ObjPiece> pieces(texts.size());
  io_detail::ObjLineCounts before;
  for (std::size_t k = 0; k < texts.size(); ++k) {
    if (several) {
      pieces[k].use_parts(arrays, before, counts[k]);
    } else {
      pieces[k].reserve(counts[k]);
    }
    before += counts[k];
  }
  for_each_piece(texts.size(), threads, [&](std::size_t k) {
    ObjPiece& piece = pieces[k];
    piece.first = k == 0;
    if (!piece.first) piece.current_material = kMaterialFromPreviousPiece;
    std::uint64_t first_line = 1;
    for (std::size_t j = 0; j < k; ++j) first_line += counts[j].newlines;
    TextCursor in(std::as_bytes(texts[k]), name);
    in.set_terminators("/#");
    in.enable_line_continuations();
    in.set_line(first_line);
    piece.parse(in, options);
  });
  std::vector<PieceSizes> sizes;
  for (const ObjPiece& piece : pieces) sizes.push_back({piece.positions.size(), piece.indices.size()});
  join_arrays(arrays, pieces);
  ObjPiece& file = pieces[0];
  PieceSizes joined = sizes[0];
  for (std::size_t k = 1; k < pieces.size(); ++k) {
    file.append(std::move(pieces[k]), joined, sizes[k]);
    joined.vertices += sizes[k].vertices;
    joined.corners += sizes[k].corners;
  }
  // Each piece checked its own counts against the limit; the file's totals are checked by the serial parse.
  if (several && (over(arrays.positions.size()) || over(arrays.uv_values.size()) ||
                  over(arrays.normal_values.size()) || over(arrays.indices.size()))) {
    throw PieceNeedsItsPredecessors{};
  }
  return finish(file, arrays, name, options);
}

}  // namespace

IndexedMesh io_detail::read_obj_in_parts(std::span<const std::byte> data, const std::string& name,
                                         const ReadOptions& options, std::size_t parts, bool* parsed_serially) {
  const std::span<const char> text(reinterpret_cast<const char*>(data.data()), data.size());
  if (parsed_serially != nullptr) *parsed_serially = false;
  if (parts > 1) {
    const auto texts = split_obj_lines(text, parts);
    if (texts.size() > 1) {
      try {
        return read_pieces(texts, name, options, std::min(parts, allowed_threads()));
      } catch (const PieceNeedsItsPredecessors&) {
      } catch (const IoError&) {
        // A later piece may have failed first: one serial pass names the file's first error.
      }
    }
  }
  if (parsed_serially != nullptr) *parsed_serially = true;
  return read_pieces(std::vector<std::span<const char>>{text}, name, options, 1);
}

IndexedMesh read_obj(std::span<const std::byte> data, const std::string& name, const ReadOptions& options) {
  // Below a few MiB the second thread's start costs about what it saves.
  constexpr std::size_t kBytesPerPart = std::size_t{4} << 20;
  // Pieces for the threads the caller lets TBB use (a task_arena or a global_control limits it), several per
  // thread so that they even out; one piece, the serial parse, on one thread.
  constexpr std::size_t kPiecesPerThread = 4;
  const std::size_t threads = io_detail::allowed_threads();
  const std::size_t parts = threads < 2 ? 1 : std::min(kPiecesPerThread * threads, data.size() / kBytesPerPart);
  return io_detail::read_obj_in_parts(data, name, options, parts);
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
