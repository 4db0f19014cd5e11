// Stanford PLY reader and writer.
//
// Hand-written rather than delegated to assimp or rply: assimp converts every property through a generic
// per-element tree of heap-allocated values and loads a multi-million-triangle binary PLY several times slower.
// Here the header is parsed once into a plan (which property goes where), and the binary body is decoded straight
// from the file buffer with bounds checks per element.
#include "meshlod/io/ply.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <system_error>
#include <thread>

#include "io/detail/common.hpp"
#include "io/detail/ply_header.hpp"
#include "io/detail/text_cursor.hpp"

namespace meshlod {
namespace {

using io_detail::is_float;
using io_detail::load;
using io_detail::load_double;
using io_detail::PlyType;
using io_detail::type_size;
using Role = io_detail::PlyRole;
using Property = io_detail::PlyProperty;
using Element = io_detail::PlyElement;
using Encoding = io_detail::PlyEncoding;
using io_detail::TextCursor;

Role vertex_role(std::string_view n) {
  if (n == "x") return Role::x;
  if (n == "y") return Role::y;
  if (n == "z") return Role::z;
  if (n == "nx") return Role::nx;
  if (n == "ny") return Role::ny;
  if (n == "nz") return Role::nz;
  if (n == "red" || n == "diffuse_red" || n == "r") return Role::red;
  if (n == "green" || n == "diffuse_green" || n == "g") return Role::green;
  if (n == "blue" || n == "diffuse_blue" || n == "b") return Role::blue;
  if (n == "alpha" || n == "diffuse_alpha" || n == "a") return Role::alpha;
  if (n == "u" || n == "s" || n == "texture_u" || n == "texture_s") return Role::u;
  if (n == "v" || n == "t" || n == "texture_v" || n == "texture_t") return Role::v;
  return Role::channel;
}

/// Scale that maps an integer color type to [0, 1].
float color_scale(PlyType t) {
  switch (t) {
    case PlyType::uint8:
    case PlyType::int8: return 1.0f / 255.0f;
    case PlyType::uint16:
    case PlyType::int16: return 1.0f / 65535.0f;
    default: return 1.0f;
  }
}

/// The mesh being filled, plus what the header said it will contain.
struct Builder {
  IndexedMesh mesh;
  bool has_normals = false, has_colors = false, has_alpha = false, has_uvs = false;
  bool vertices_read = false;
  bool has_polygons = false;
  std::vector<Vec2> corner_uv_values;  // from a face "texcoord" list (MeshLab's per-wedge UVs)
  bool has_corner_uvs = false;
};

class PlyReader {
 public:
  PlyReader(std::span<const std::byte> data, const std::string& name, const ReadOptions& options)
      : data_(data), name_(name), options_(options) {}

  IndexedMesh read() {
    parse_header();
    for (Element& e : elements_) prepare(e);
    if (read_vertices_beside_faces()) return finish();
    for (const Element& e : elements_) {
      if (encoding_ == Encoding::ascii) {
        read_ascii(e);
      } else {
        read_binary(e);
      }
    }
    return finish();
  }

 private:
  [[noreturn]] void fail_at_line(std::uint64_t line, const std::string& reason) const {
    throw IoError(name_, FileLocation{line, {}}, reason);
  }
  [[noreturn]] void fail_at_byte(std::uint64_t offset, const std::string& reason) const {
    throw IoError(name_, FileLocation{{}, offset}, reason);
  }

  void parse_header() {
    io_detail::PlyHeader header = io_detail::parse_ply_header(data_, name_, options_);
    encoding_ = header.encoding;
    elements_ = std::move(header.elements);
    header_end_line_ = header.end_header_line;
    body_offset_ = header.body_offset;
  }

  /// Assigns roles and checks the declared counts against the file size before anything is allocated.
  void prepare(Element& e) {
    const std::uint64_t available = data_.size() - body_offset_;
    const FileLocation where{e.line, {}};
    const std::uint64_t min_size =
        encoding_ == Encoding::ascii ? e.properties.size() : e.min_binary_size();
    io_detail::check_count(e.count, min_size, available, options_.max_elements, (e.name + " elements").c_str(), name_,
                           where);
    if (e.properties.empty() && e.count != 0) {
      io_detail::warn(options_, name_, fmt::format("element '{}' has no properties; ignored", e.name));
    }
    if (e.name == "vertex") {
      if (vertex_element_) fail_at_line(e.line, "a second 'vertex' element");
      vertex_element_ = &e;
      bool xyz[3] = {false, false, false};
      for (Property& p : e.properties) {
        if (p.is_list) continue;
        p.role = vertex_role(p.name);
        switch (p.role) {
          case Role::x: xyz[0] = true; break;
          case Role::y: xyz[1] = true; break;
          case Role::z: xyz[2] = true; break;
          case Role::nx:
          case Role::ny:
          case Role::nz: b_.has_normals = true; break;
          case Role::red:
          case Role::green:
          case Role::blue:
          case Role::alpha:
            b_.has_colors = true;
            if (p.role == Role::alpha) b_.has_alpha = true;
            break;
          case Role::u:
          case Role::v: b_.has_uvs = true; break;
          case Role::channel:
            p.channel = b_.mesh.channels.size();
            b_.mesh.channels.push_back({p.name, {}});
            break;
          default: break;
        }
      }
      if (!(xyz[0] && xyz[1] && xyz[2])) fail_at_line(e.line, "the vertex element lacks an x, y or z property");
      const auto n = static_cast<std::size_t>(e.count);
      // x, y and z are required, so every position is written: no fill (Eigen leaves them uninitialised).
      b_.mesh.positions.reserve(n);
      io_detail::advise_huge_pages(b_.mesh.positions);
      b_.mesh.positions.resize(n);
      if (b_.has_normals) b_.mesh.normals.resize(n, Vec3::Zero());
      if (b_.has_colors) b_.mesh.colors.resize(n, Color::Ones());
      if (b_.has_uvs) b_.mesh.uvs.resize(n, Vec2::Zero());
      for (NamedChannel& c : b_.mesh.channels) c.values.resize(n, 0.0f);
    } else if (e.name == "face" || e.name == "tristrips") {
      bool found = false;
      for (Property& p : e.properties) {
        if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index") && !found) {
          if (is_float(p.type)) fail_at_line(e.line, fmt::format("{} is a list of floats, not indices", p.name));
          p.role = Role::indices;
          found = true;
        } else if (p.is_list && p.name == "texcoord" && e.name == "face") {
          p.role = Role::texcoord;
          b_.has_corner_uvs = true;
        }
      }
      if (!found && e.count != 0) {
        fail_at_line(e.line, fmt::format("the {} element has no vertex_indices list", e.name));
      }
      if (e.name == "face") {
        b_.mesh.indices.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(e.count, available / 4) * 3));
        io_detail::advise_huge_pages(b_.mesh.indices);
      }
    }
  }

  // ---- per-value sinks shared by the ascii and binary paths -------------------------------------------------

  void store_vertex_value(const Property& p, std::size_t v, double value) {
    IndexedMesh& m = b_.mesh;
    switch (p.role) {
      case Role::x: m.positions[v].x() = value; break;
      case Role::y: m.positions[v].y() = value; break;
      case Role::z: m.positions[v].z() = value; break;
      case Role::nx: m.normals[v].x() = value; break;
      case Role::ny: m.normals[v].y() = value; break;
      case Role::nz: m.normals[v].z() = value; break;
      case Role::red:
      case Role::green:
      case Role::blue:
      case Role::alpha: {
        const auto k = static_cast<int>(p.role) - static_cast<int>(Role::red);
        m.colors[v][k] = static_cast<float>(value) * color_scale(p.type);
        break;
      }
      case Role::u: m.uvs[v].x() = value; break;
      case Role::v: m.uvs[v].y() = value; break;
      case Role::channel: m.channels[p.channel].values[v] = static_cast<float>(value); break;
      default: break;
    }
  }

  /// Checks a finished vertex: finite position.
  template <typename Fail>
  void check_vertex(std::size_t v, Fail&& fail) const {
    if (!b_.mesh.positions[v].allFinite()) fail(fmt::format("vertex {} has a non-finite coordinate", v));
  }

  /// Appends one face or strip from its index list. `fail` reports a problem at the current place.
  template <typename Fail>
  void add_index_list(const Element& e, std::span<const std::int64_t> list, Fail&& fail) {
    IndexedMesh& m = b_.mesh;
    const std::uint64_t nv = vertex_element_ ? vertex_element_->count : 0;
    const bool strip = e.name == "tristrips";
    for (std::int64_t i : list) {
      if (strip && i == -1) continue;
      if (i < 0 || static_cast<std::uint64_t>(i) >= nv) {
        fail(fmt::format("vertex index {} is out of range: the file has {} vertices", i, nv));
      }
    }
    if (strip) {
      // Strips restart at -1; the winding alternates, and repeated indices (stitching) give skipped triangles.
      std::size_t start = 0;
      while (start < list.size()) {
        std::size_t end = start;
        while (end < list.size() && list[end] != -1) ++end;
        for (std::size_t k = start + 2; k < end; ++k) {
          auto a = static_cast<Index>(list[k - 2]), b = static_cast<Index>(list[k - 1]);
          const auto c = static_cast<Index>(list[k]);
          if ((k - start) % 2 == 1) std::swap(a, b);
          if (a == b || b == c || a == c) continue;
          push_face({a, b, c});
        }
        start = end + 1;
      }
      return;
    }
    if (list.size() < 3) {
      ++short_faces_;
      return;
    }
    if (list.size() != 3 && !b_.has_polygons) {
      b_.has_polygons = true;
      for (std::size_t k = 0; k <= m.indices.size(); k += 3) m.face_offsets.push_back(static_cast<Index>(k));
    }
    for (std::int64_t i : list) m.indices.push_back(static_cast<Index>(i));
    if (b_.has_polygons) m.face_offsets.push_back(static_cast<Index>(m.indices.size()));
  }

  void push_face(std::array<Index, 3> t) {
    IndexedMesh& m = b_.mesh;
    m.indices.insert(m.indices.end(), t.begin(), t.end());
    if (b_.has_polygons) m.face_offsets.push_back(static_cast<Index>(m.indices.size()));
    if (b_.has_corner_uvs) {
      corner_uv_indices_.resize(m.indices.size(), kInvalidIndex);
    }
  }

  template <typename Fail>
  void add_texcoords(std::span<const double> values, std::size_t corners_before, Fail&& fail) {
    const std::size_t corners = b_.mesh.indices.size() - corners_before;
    if (values.size() != 2 * corners) {
      fail(fmt::format("texcoord list has {} values for a face of {} corners", values.size(), corners));
    }
    corner_uv_indices_.resize(corners_before, kInvalidIndex);
    for (std::size_t k = 0; k < corners; ++k) {
      corner_uv_indices_.push_back(static_cast<Index>(b_.corner_uv_values.size()));
      b_.corner_uv_values.emplace_back(values[2 * k], values[2 * k + 1]);
    }
  }

  // ---- ascii body --------------------------------------------------------------------------------------------

  void read_ascii(const Element& e) {
    if (!ascii_) {
      ascii_.emplace(data_.subspan(body_offset_), name_);
      ascii_line_base_ = header_end_line_;
    }
    TextCursor& in = *ascii_;
    const auto fail = [&](const std::string& reason) {
      throw IoError(name_, FileLocation{in.line() + ascii_line_base_, {}}, reason);
    };
    if (e.properties.empty()) return;
    const bool is_vertex = &e == vertex_element_;
    std::vector<std::int64_t> list;
    std::vector<double> texcoords;
    for (std::uint64_t i = 0; i < e.count; ++i) {
      const std::size_t corners_before = b_.mesh.indices.size();
      bool has_list = false, has_tex = false;
      for (const Property& p : e.properties) {
        in.skip_space();
        std::uint64_t n = 1;
        if (p.is_list) {
          double count = 0;
          if (!in.try_number(count) || count < 0 || count != std::floor(count)) fail(expected(in, "a list count"));
          if (count > static_cast<double>(in.remaining())) fail(fmt::format("list count {} exceeds the file", count));
          n = static_cast<std::uint64_t>(count);
          if (p.role == Role::indices) list.clear();
          if (p.role == Role::texcoord) texcoords.clear();
        }
        for (std::uint64_t k = 0; k < n; ++k) {
          in.skip_space();
          double value = 0;
          if (!in.try_number(value)) fail(expected(in, fmt::format("a value of property '{}'", p.name)));
          if (is_vertex) {
            store_vertex_value(p, static_cast<std::size_t>(i), value);
          } else if (p.role == Role::indices) {
            if (value != std::floor(value) || std::abs(value) > 9.0e18) fail(fmt::format("bad vertex index {}", value));
            list.push_back(static_cast<std::int64_t>(value));
          } else if (p.role == Role::texcoord) {
            texcoords.push_back(value);
          }
        }
        if (p.role == Role::indices) has_list = true;
        if (p.role == Role::texcoord) has_tex = true;
      }
      if (is_vertex) check_vertex(static_cast<std::size_t>(i), fail);
      if (has_list) {
        add_index_list(e, list, fail);
        if (b_.mesh.indices.size() > options_.max_elements) fail("too many face corners (ReadOptions::max_elements)");
      }
      if (has_tex && b_.mesh.indices.size() > corners_before) add_texcoords(texcoords, corners_before, fail);
    }
  }

  static std::string expected(TextCursor& in, const std::string& what) {
    if (in.at_end()) return "expected " + what + ", found the end of the file";
    const std::string_view w = in.word();
    return fmt::format("expected {}, found '{}'", what, w.substr(0, 24));
  }

  // ---- binary body -------------------------------------------------------------------------------------------

  /// Destination of one vertex property: every `stride`-th double or float from `d` or `f`.
  struct Column {
    double* d = nullptr;
    float* f = nullptr;
    std::size_t stride = 1;
    float scale = 1.0f;
  };

  Column column_for(const Property& p) {
    IndexedMesh& m = b_.mesh;
    switch (p.role) {
      case Role::x:
      case Role::y:
      case Role::z: return {m.positions.data()->data() + (static_cast<int>(p.role) - static_cast<int>(Role::x)), nullptr, 3};
      case Role::nx:
      case Role::ny:
      case Role::nz: return {m.normals.data()->data() + (static_cast<int>(p.role) - static_cast<int>(Role::nx)), nullptr, 3};
      case Role::red:
      case Role::green:
      case Role::blue:
      case Role::alpha:
        return {nullptr, m.colors.data()->data() + (static_cast<int>(p.role) - static_cast<int>(Role::red)), 4,
                color_scale(p.type)};
      case Role::u:
      case Role::v: return {m.uvs.data()->data() + (p.role == Role::v ? 1 : 0), nullptr, 2};
      case Role::channel: return {nullptr, m.channels[p.channel].values.data(), 1};
      default: return {};
    }
  }

  template <typename T>
  static void decode_typed(const unsigned char* src, std::size_t src_stride, std::size_t n, bool swap, Column c) {
    if (c.d != nullptr) {
      for (std::size_t i = 0; i < n; ++i) c.d[i * c.stride] = static_cast<double>(load<T>(src + i * src_stride, swap));
    } else if (c.f != nullptr) {
      for (std::size_t i = 0; i < n; ++i) {
        c.f[i * c.stride] = static_cast<float>(load<T>(src + i * src_stride, swap)) * c.scale;
      }
    }
  }

  void decode_column(const Property& p, const unsigned char* src, std::size_t stride, std::size_t n, bool swap) {
    const Column c = column_for(p);
    switch (p.type) {
      case PlyType::int8: decode_typed<std::int8_t>(src, stride, n, swap, c); break;
      case PlyType::uint8: decode_typed<std::uint8_t>(src, stride, n, swap, c); break;
      case PlyType::int16: decode_typed<std::int16_t>(src, stride, n, swap, c); break;
      case PlyType::uint16: decode_typed<std::uint16_t>(src, stride, n, swap, c); break;
      case PlyType::int32: decode_typed<std::int32_t>(src, stride, n, swap, c); break;
      case PlyType::uint32: decode_typed<std::uint32_t>(src, stride, n, swap, c); break;
      case PlyType::float32: decode_typed<float>(src, stride, n, swap, c); break;
      case PlyType::float64: decode_typed<double>(src, stride, n, swap, c); break;
    }
  }

  /// x, y and z as the first three properties, of one floating-point type in the machine's byte order (what
  /// writers emit): decoded in one pass over the vertices, a plain copy for doubles, instead of one pass per
  /// property. Returns false for any other layout.
  bool decode_positions(const Element& e, const unsigned char* src, std::size_t stride, bool swap) {
    const std::vector<Property>& p = e.properties;
    if (swap || p.size() < 3 || p[0].role != Role::x || p[1].role != Role::y || p[2].role != Role::z ||
        p[1].type != p[0].type || p[2].type != p[0].type) {
      return false;
    }
    double* out = b_.mesh.positions.data()->data();
    const auto n = static_cast<std::size_t>(e.count);
    if (p[0].type == PlyType::float64) {
      if (stride == 3 * sizeof(double)) {
        std::memcpy(out, src, n * stride);
      } else {
        for (std::size_t i = 0; i < n; ++i) std::memcpy(out + 3 * i, src + i * stride, 3 * sizeof(double));
      }
      return true;
    }
    if (p[0].type == PlyType::float32) {
      for (std::size_t i = 0; i < n; ++i) {
        float xyz[3];
        std::memcpy(xyz, src + i * stride, sizeof xyz);
        for (int k = 0; k < 3; ++k) out[3 * i + static_cast<std::size_t>(k)] = static_cast<double>(xyz[k]);
      }
      return true;
    }
    return false;
  }

  /// The common face layout (one `list uchar int|uint vertex_indices`): decoded without the generic machinery.
  /// Returns false when the element has another layout.
  static bool has_simple_faces(const Element& e) {
    if (e.name != "face" || e.properties.size() != 1) return false;
    const Property& p = e.properties[0];
    return p.role == Role::indices && type_size(p.count_type) == 1 &&
           (p.type == PlyType::int32 || p.type == PlyType::uint32);
  }

  bool read_simple_faces(const Element& e, std::size_t& pos, bool swap) {
    if (!has_simple_faces(e)) return false;
    const Property& p = e.properties[0];
    const auto* bytes = reinterpret_cast<const unsigned char*>(data_.data());
    const std::size_t size = data_.size();
    const std::uint64_t nv = vertex_element_ ? vertex_element_->count : 0;
    std::vector<Index>& indices = b_.mesh.indices;
    std::vector<std::int64_t> list;
    // Triangles gather in a small buffer appended in blocks: a push_back per index was a sixth of the load.
    constexpr std::size_t kBuffer = 3 * 1024;
    Index buffer[kBuffer];
    std::size_t buffered = 0;
    const auto flush = [&] {
      indices.insert(indices.end(), buffer, buffer + buffered);
      buffered = 0;
    };
    for (std::uint64_t i = 0; i < e.count; ++i) {
      const std::size_t start = pos;
      if (pos >= size) {
        fail_at_byte(pos, fmt::format("truncated file: face element {} of {} is missing", i, e.count));
      }
      if (p.count_type == PlyType::int8 && bytes[pos] >= 128) fail_at_byte(pos, "negative list count");
      const std::size_t n = bytes[pos];
      ++pos;
      if (4 * n > size - pos) {
        fail_at_byte(start, fmt::format("truncated file: face element {} of {} needs {} more bytes, {} remain", i,
                                        e.count, 4 * n + 1, size - start));
      }
      if (n == 3 && !b_.has_polygons && !b_.has_corner_uvs) {
        for (int k = 0; k < 3; ++k) {
          const auto raw = load<std::uint32_t>(bytes + pos + 4 * static_cast<std::size_t>(k), swap);
          // int32 indices are negative exactly when their uint32 image is >= 2^31 > any vertex count here.
          if (raw >= nv) {
            const std::int64_t shown = p.type == PlyType::int32 ? static_cast<std::int32_t>(raw) : std::int64_t{raw};
            fail_at_byte(start, fmt::format("vertex index {} is out of range: the file has {} vertices", shown, nv));
          }
          buffer[buffered++] = static_cast<Index>(raw);
        }
        if (buffered == kBuffer) flush();
      } else {
        flush();
        list.resize(n);
        for (std::size_t k = 0; k < n; ++k) {
          const auto raw = load<std::uint32_t>(bytes + pos + 4 * k, swap);
          list[k] = p.type == PlyType::int32 ? std::int64_t{static_cast<std::int32_t>(raw)} : std::int64_t{raw};
        }
        add_index_list(e, list, [&](const std::string& reason) { fail_at_byte(start, reason); });
      }
      pos += 4 * n;
      if (indices.size() + buffered > options_.max_elements) {
        fail_at_byte(start, "too many face corners (ReadOptions::max_elements)");
      }
    }
    flush();
    return true;
  }


  /// Decodes the vertex element of fixed size whose bytes start at `pos` (checked to be in the file); touches the
  /// vertex arrays only, so that it may run beside the faces' decoding.
  void decode_fixed_vertices(const Element& e, std::size_t pos, bool swap) {
    if (e.count == 0) return;
    const auto* bytes = reinterpret_cast<const unsigned char*>(data_.data());
    const std::size_t stride = e.min_binary_size();
    // Column by column: the type switch is outside the loops, which then compile to tight conversions.
    std::size_t offset = 0, first = 0;
    if (decode_positions(e, bytes + pos, stride, swap)) {
      first = 3;
      offset = 3 * type_size(e.properties[0].type);
    }
    for (std::size_t k = first; k < e.properties.size(); ++k) {
      const Property& p = e.properties[k];
      if (p.role != Role::skip) decode_column(p, bytes + pos + offset, stride, static_cast<std::size_t>(e.count), swap);
      offset += type_size(p.type);
    }
    const std::vector<Vec3>& positions = b_.mesh.positions;
    for (std::size_t v = 0; v < positions.size(); ++v) {
      if (!positions[v].allFinite()) {
        fail_at_byte(pos + v * stride, fmt::format("vertex {} has a non-finite coordinate", v));
      }
    }
  }

  /// The layout of almost every large binary file (a vertex element of fixed size, then the common face layout, and
  /// nothing else): the vertices are decoded on a thread of their own beside the faces, when TBB may use two
  /// threads. The halves write disjoint arrays. When both fail, the vertices' error is the one a serial read meets
  /// first. Returns false, having read nothing, for any other file.
  bool read_vertices_beside_faces() {
    constexpr std::uint64_t kMinVertexBytes = std::uint64_t{8} << 20;  // below it a thread's start costs what it saves
    if (encoding_ == Encoding::ascii || elements_.size() != 2 || vertex_element_ != &elements_[0] ||
        !elements_[0].is_fixed_size() || !has_simple_faces(elements_[1]) || io_detail::allowed_threads() < 2) {
      return false;
    }
    const Element& vertices = elements_[0];
    const std::uint64_t vertex_bytes = vertices.min_binary_size() * vertices.count;  // bounded by prepare()
    if (vertex_bytes < kMinVertexBytes || vertex_bytes > data_.size() - body_offset_) return false;
    const bool swap = (encoding_ == Encoding::big) != (std::endian::native == std::endian::big);
    std::exception_ptr vertex_error;
    {
      std::jthread decoder;
      try {
        decoder = std::jthread([&] {
          try {
            decode_fixed_vertices(vertices, body_offset_, swap);
          } catch (...) {
            vertex_error = std::current_exception();
          }
        });
      } catch (const std::system_error&) {
        return false;  // no thread to be had: the serial read
      }
      std::size_t pos = body_offset_ + static_cast<std::size_t>(vertex_bytes);
      try {
        read_simple_faces(elements_[1], pos, swap);
      } catch (...) {
        decoder.join();
        if (vertex_error) std::rethrow_exception(vertex_error);
        throw;
      }
      binary_pos_ = pos - body_offset_;
    }
    if (vertex_error) std::rethrow_exception(vertex_error);
    return true;
  }

  void read_binary(const Element& e) {
    const bool swap = (encoding_ == Encoding::big) != (std::endian::native == std::endian::big);
    const auto* bytes = reinterpret_cast<const unsigned char*>(data_.data());
    const std::size_t size = data_.size();
    std::size_t pos = body_offset_ + binary_pos_;
    const auto need = [&](std::size_t n, std::uint64_t index) {
      if (n > size - pos) {
        fail_at_byte(pos, fmt::format("truncated file: {} element {} of {} needs {} more bytes, {} remain", e.name,
                                      index, e.count, n, size - pos));
      }
    };
    const bool is_vertex = &e == vertex_element_;
    if (e.is_fixed_size()) {
      const std::size_t stride = e.min_binary_size();
      need(stride * e.count, 0);  // cannot overflow: prepare() bounded count by the file size
      if (is_vertex) decode_fixed_vertices(e, pos, swap);
      pos += stride * e.count;
      binary_pos_ = pos - body_offset_;
      return;
    }
    if (read_simple_faces(e, pos, swap)) {
      binary_pos_ = pos - body_offset_;
      return;
    }
    std::vector<std::int64_t> list;
    std::vector<double> texcoords;
    for (std::uint64_t i = 0; i < e.count; ++i) {
      const std::size_t element_start = pos;
      const std::size_t corners_before = b_.mesh.indices.size();
      const auto fail = [&](const std::string& reason) { fail_at_byte(element_start, reason); };
      bool has_list = false, has_tex = false;
      for (const Property& p : e.properties) {
        if (!p.is_list) {
          need(type_size(p.type), i);
          if (is_vertex && p.role != Role::skip) store_vertex_value(p, static_cast<std::size_t>(i), load_double(bytes + pos, p.type, swap));
          pos += type_size(p.type);
          continue;
        }
        need(type_size(p.count_type), i);
        const double count = load_double(bytes + pos, p.count_type, swap);
        if (count < 0) fail_at_byte(pos, fmt::format("negative list count {}", count));
        pos += type_size(p.count_type);
        const auto n = static_cast<std::size_t>(count);
        const std::size_t item = type_size(p.type);
        if (n > (size - pos) / item) need(n * item, i);
        if (p.role == Role::indices) {
          list.resize(n);
          for (std::size_t k = 0; k < n; ++k) {
            const double value = load_double(bytes + pos + k * item, p.type, swap);
            list[k] = static_cast<std::int64_t>(value);
          }
          has_list = true;
        } else if (p.role == Role::texcoord) {
          texcoords.resize(n);
          for (std::size_t k = 0; k < n; ++k) texcoords[k] = load_double(bytes + pos + k * item, p.type, swap);
          has_tex = true;
        }
        pos += n * item;
      }
      if (is_vertex) check_vertex(static_cast<std::size_t>(i), fail);
      if (has_list) {
        add_index_list(e, list, fail);
        if (b_.mesh.indices.size() > options_.max_elements) fail("too many face corners (ReadOptions::max_elements)");
      }
      if (has_tex && b_.mesh.indices.size() > corners_before) add_texcoords(texcoords, corners_before, fail);
    }
    binary_pos_ = pos - body_offset_;
  }

  IndexedMesh finish() {
    IndexedMesh& m = b_.mesh;
    if (encoding_ != Encoding::ascii && body_offset_ + binary_pos_ < data_.size()) {
      io_detail::warn(options_, name_,
                      fmt::format("{} bytes after the last element ignored", data_.size() - body_offset_ - binary_pos_));
    }
    if (short_faces_ != 0) {
      io_detail::warn(options_, name_, fmt::format("skipped {} faces with fewer than 3 corners", short_faces_));
    }
    if (b_.has_colors && !b_.has_alpha) {
      for (Color& c : m.colors) c[3] = 1.0f;
    }
    if (b_.has_corner_uvs && !b_.corner_uv_values.empty()) {
      corner_uv_indices_.resize(m.indices.size(), kInvalidIndex);
      bool missing = false;
      for (Index& i : corner_uv_indices_) {
        if (i == kInvalidIndex) {
          i = static_cast<Index>(b_.corner_uv_values.size());
          missing = true;
        }
      }
      if (missing) b_.corner_uv_values.emplace_back(0.0, 0.0);
      m.corner_uvs.values = std::move(b_.corner_uv_values);
      m.corner_uvs.indices = std::move(corner_uv_indices_);
    }
    io_detail::finish_faces(m, options_);
    return std::move(m);
  }

  std::span<const std::byte> data_;
  const std::string& name_;
  const ReadOptions& options_;
  Encoding encoding_ = Encoding::ascii;
  std::vector<Element> elements_;
  const Element* vertex_element_ = nullptr;
  std::size_t body_offset_ = 0;
  std::uint64_t header_end_line_ = 0;
  std::size_t binary_pos_ = 0;
  std::optional<TextCursor> ascii_;
  std::uint64_t ascii_line_base_ = 0;
  std::uint64_t short_faces_ = 0;
  std::vector<Index> corner_uv_indices_;
  Builder b_;
};

}  // namespace

IndexedMesh read_ply(std::span<const std::byte> data, const std::string& name, const ReadOptions& options) {
  return PlyReader(data, name, options).read();
}

// ---- writer --------------------------------------------------------------------------------------------------

namespace {

class PlyWriter {
 public:
  PlyWriter(const IndexedMesh& mesh, const WriteOptions& options) : m_(mesh), o_(options) {}

  std::string write() {
    double_positions_ = std::any_of(m_.positions.begin(), m_.positions.end(), [](const Vec3& p) {
      return static_cast<double>(static_cast<float>(p.x())) != p.x() ||
             static_cast<double>(static_cast<float>(p.y())) != p.y() ||
             static_cast<double>(static_cast<float>(p.z())) != p.z();
    });
    std::size_t max_face = 3;
    for (std::size_t f = 0; f < m_.face_count() && !m_.is_triangle_mesh(); ++f) max_face = std::max(max_face, m_.face_size(f));
    wide_count_ = max_face > 255;
    corner_uvs_ = !m_.corner_uvs.empty();
    wide_texcoord_count_ = 2 * max_face > 255;
    header();
    for (std::size_t v = 0; v < m_.positions.size(); ++v) vertex(v);
    for (std::size_t f = 0; f < m_.face_count(); ++f) face(f);
    return std::move(out_);
  }

 private:
  void header() {
    out_ += "ply\nformat ";
    out_ += !o_.binary ? "ascii" : o_.big_endian ? "binary_big_endian" : "binary_little_endian";
    out_ += " 1.0\ncomment written by meshlod\n";
    out_ += fmt::format("element vertex {}\n", m_.positions.size());
    const char* pt = double_positions_ ? "double" : "float";
    out_ += fmt::format("property {0} x\nproperty {0} y\nproperty {0} z\n", pt);
    if (!m_.normals.empty()) out_ += "property float nx\nproperty float ny\nproperty float nz\n";
    if (!m_.colors.empty()) {
      out_ += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
    }
    if (!m_.uvs.empty()) out_ += "property float u\nproperty float v\n";
    for (const NamedChannel& c : m_.channels) out_ += fmt::format("property float {}\n", sanitize(c.name));
    out_ += fmt::format("element face {}\n", m_.face_count());
    out_ += wide_count_ ? "property list uint int vertex_indices\n" : "property list uchar int vertex_indices\n";
    // Per-corner UVs as MeshLab writes them: u0 v0 u1 v1 ... per face, so UV seams survive without split vertices.
    if (corner_uvs_) out_ += wide_texcoord_count_ ? "property list uint float texcoord\n" : "property list uchar float texcoord\n";
    out_ += "end_header\n";
    out_.reserve(out_.size() + m_.positions.size() * (o_.binary ? 40 : 80) + m_.indices.size() * (o_.binary ? 5 : 10));
    io_detail::advise_huge_pages(out_.data(), out_.capacity());
  }

  static std::string sanitize(const std::string& name) {
    std::string s = name.empty() ? std::string("channel") : name;
    for (char& c : s) {
      if (TextCursor::is_space(c)) c = '_';
    }
    return s;
  }

  void real(double value, bool as_double) {
    if (!o_.binary) {
      if (!first_) out_ += ' ';
      io_detail::append_number(out_, value, as_double ? 17 : std::min(o_.precision <= 0 ? 9 : o_.precision, 9));
    } else if (as_double) {
      io_detail::append_binary(out_, value, o_.big_endian);
    } else {
      io_detail::append_binary(out_, static_cast<float>(value), o_.big_endian);
    }
    first_ = false;
  }
  void byte(std::uint8_t value) {
    if (!o_.binary) {
      if (!first_) out_ += ' ';
      io_detail::append_number(out_, std::uint64_t{value});
    } else {
      out_ += static_cast<char>(value);
    }
    first_ = false;
  }
  void integer(std::uint32_t value, bool as_int32) {
    if (!o_.binary) {
      if (!first_) out_ += ' ';
      io_detail::append_number(out_, std::uint64_t{value});
    } else if (as_int32) {
      io_detail::append_binary(out_, static_cast<std::int32_t>(value), o_.big_endian);
    } else {
      io_detail::append_binary(out_, value, o_.big_endian);
    }
    first_ = false;
  }
  void end_line() {
    if (!o_.binary) out_ += '\n';
    first_ = true;
  }

  void vertex(std::size_t v) {
    const Vec3& p = m_.positions[v];
    const bool prec = double_positions_ || (o_.precision > 9 && !o_.binary);
    for (int k = 0; k < 3; ++k) real(p[k], double_positions_ || prec);
    if (!m_.normals.empty()) {
      for (int k = 0; k < 3; ++k) real(m_.normals[v][k], false);
    }
    if (!m_.colors.empty()) {
      for (int k = 0; k < 4; ++k) {
        const float c = std::clamp(m_.colors[v][k], 0.0f, 1.0f);
        byte(static_cast<std::uint8_t>(std::lround(c * 255.0f)));
      }
    }
    if (!m_.uvs.empty()) {
      real(m_.uvs[v].x(), false);
      real(m_.uvs[v].y(), false);
    }
    for (const NamedChannel& c : m_.channels) real(static_cast<double>(c.values[v]), false);
    end_line();
  }

  void face(std::size_t f) {
    const auto corners = m_.face(f);
    if (wide_count_) {
      integer(static_cast<std::uint32_t>(corners.size()), false);
    } else {
      byte(static_cast<std::uint8_t>(corners.size()));
    }
    for (Index i : corners) integer(i, true);
    if (corner_uvs_) {
      const auto count = static_cast<std::uint32_t>(2 * corners.size());
      if (wide_texcoord_count_) {
        integer(count, false);
      } else {
        byte(static_cast<std::uint8_t>(count));
      }
      const std::size_t first = static_cast<std::size_t>(corners.data() - m_.indices.data());
      for (std::size_t c = first; c < first + corners.size(); ++c) {
        const Vec2& uv = m_.corner_uvs.at_corner(c);
        real(uv.x(), false);
        real(uv.y(), false);
      }
    }
    end_line();
  }

  const IndexedMesh& m_;
  const WriteOptions& o_;
  std::string out_;
  bool double_positions_ = false;
  bool wide_count_ = false;
  bool corner_uvs_ = false;
  bool wide_texcoord_count_ = false;
  bool first_ = true;
};

}  // namespace

std::string write_ply(const IndexedMesh& mesh, const WriteOptions& options) { return PlyWriter(mesh, options).write(); }

}  // namespace meshlod
