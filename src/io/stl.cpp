// STL reader and writer.
//
// Hand-written: STL is trivial to decode, and the cost that matters is welding. Positions are welded by exact bit
// pattern in an open-addressing hash table sized once from the triangle count, so a multi-million-triangle file is
// welded in one pass without a per-vertex allocation (assimp does not weld at all; std::unordered_map would
// allocate a node per vertex).
#include "meshlod/io/stl.hpp"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>

#include "io/detail/common.hpp"
#include "io/detail/text_cursor.hpp"

namespace meshlod {
namespace {

using io_detail::TextCursor;

/// Welds corners by exact position. +0 and -0 are made equal; NaN never reaches it (rejected before).
class Welder {
 public:
  explicit Welder(std::size_t expected_vertices) {
    std::size_t capacity = 16;
    while (capacity < expected_vertices * 2) capacity *= 2;
    io_detail::reserve_in_huge_pages(slots_, capacity);
    slots_.assign(capacity, kInvalidIndex);
    mask_ = capacity - 1;
  }

  Index add(IndexedMesh& mesh, const Vec3& p) {
    const Vec3 q(p.x() == 0.0 ? 0.0 : p.x(), p.y() == 0.0 ? 0.0 : p.y(), p.z() == 0.0 ? 0.0 : p.z());
    std::size_t h = hash(q) & mask_;
    while (true) {
      const Index slot = slots_[h];
      if (slot == kInvalidIndex) break;
      if (mesh.positions[slot] == q) return slot;
      h = (h + 1) & mask_;
    }
    const auto index = static_cast<Index>(mesh.positions.size());
    mesh.positions.push_back(q);
    slots_[h] = index;
    if (mesh.positions.size() * 2 > slots_.size()) grow(mesh);
    return index;
  }

 private:
  static std::size_t hash(const Vec3& p) {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (int k = 0; k < 3; ++k) {
      h ^= std::bit_cast<std::uint64_t>(p[k]) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    }
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    return static_cast<std::size_t>(h);
  }

  void grow(const IndexedMesh& mesh) {
    const std::size_t capacity = slots_.size() * 2;
    slots_ = {};
    io_detail::reserve_in_huge_pages(slots_, capacity);
    slots_.assign(capacity, kInvalidIndex);
    mask_ = capacity - 1;
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
      std::size_t h = hash(mesh.positions[i]) & mask_;
      while (slots_[h] != kInvalidIndex) h = (h + 1) & mask_;
      slots_[h] = static_cast<Index>(i);
    }
  }

  std::vector<Index> slots_;
  std::size_t mask_ = 0;
};

/// Welds binary STL corners by the bits of their float coordinates, as Welder does by their doubles (a float
/// converts to a distinct double, so the same corners weld, in the same order). Each slot holds the bits beside the
/// vertex index: a lookup reads one slot, where Welder reads a slot and then the position it names.
class FloatWelder {
 public:
  explicit FloatWelder(std::size_t expected_vertices) {
    std::size_t capacity = 16;
    while (capacity < expected_vertices * 2) capacity *= 2;
    io_detail::reserve_in_huge_pages(slots_, capacity);
    slots_.assign(capacity, Slot{});
    mask_ = capacity - 1;
  }

  /// `bits` are a finite corner's x, y, z.
  Index add(IndexedMesh& mesh, std::array<std::uint32_t, 3> bits) {
    for (std::uint32_t& b : bits) b = b == 0x80000000u ? 0 : b;  // -0 welds with +0
    std::size_t h = hash(bits) & mask_;
    while (true) {
      const Slot& slot = slots_[h];
      if (slot.index == kInvalidIndex) break;
      if (slot.bits == bits) return slot.index;
      h = (h + 1) & mask_;
    }
    const auto index = static_cast<Index>(mesh.positions.size());
    mesh.positions.emplace_back(static_cast<double>(std::bit_cast<float>(bits[0])),
                                static_cast<double>(std::bit_cast<float>(bits[1])),
                                static_cast<double>(std::bit_cast<float>(bits[2])));
    slots_[h] = Slot{bits, index};
    if (mesh.positions.size() * 2 > slots_.size()) grow();
    return index;
  }

 private:
  struct Slot {
    std::array<std::uint32_t, 3> bits{};
    Index index = kInvalidIndex;
  };

  static std::size_t hash(const std::array<std::uint32_t, 3>& bits) {
    std::uint64_t h = (std::uint64_t{bits[0]} << 32 | bits[1]) * 0x9e3779b97f4a7c15ull;
    h ^= (h >> 29) + bits[2] * 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return static_cast<std::size_t>(h);
  }

  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_ = {};
    io_detail::reserve_in_huge_pages(slots_, old.size() * 2);
    slots_.assign(old.size() * 2, Slot{});
    mask_ = slots_.size() - 1;
    for (const Slot& slot : old) {
      if (slot.index == kInvalidIndex) continue;
      std::size_t h = hash(slot.bits) & mask_;
      while (slots_[h].index != kInvalidIndex) h = (h + 1) & mask_;
      slots_[h] = slot;
    }
  }

  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

std::uint32_t load_le_u32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

bool starts_with_solid(std::span<const std::byte> data) {
  std::size_t i = 0;
  const auto* s = reinterpret_cast<const char*>(data.data());
  while (i < data.size() && TextCursor::is_space(s[i])) ++i;
  return data.size() - i >= 5 && std::memcmp(s + i, "solid", 5) == 0;
}

/// True when the first bytes look like ASCII STL: "solid", then text without NUL bytes up to a "facet" or
/// "endsolid" keyword.
bool looks_ascii(std::span<const std::byte> data) {
  if (!starts_with_solid(data)) return false;
  const std::size_t n = std::min<std::size_t>(data.size(), 1024);
  const std::string_view head(reinterpret_cast<const char*>(data.data()), n);
  if (head.find('\0') != std::string_view::npos) return false;
  return head.find("facet") != std::string_view::npos || head.find("endsolid") != std::string_view::npos ||
         data.size() < 84;
}

IndexedMesh read_binary(std::span<const std::byte> data, const std::string& name, const ReadOptions& options) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  const std::uint64_t count = load_le_u32(bytes + 80);
  const std::uint64_t available = data.size() - 84;
  if (count > available / 50) {
    throw IoError(name, FileLocation{{}, 80},
                  fmt::format("truncated binary STL: the header announces {} triangles ({} bytes), but only {} bytes "
                              "follow it",
                              count, count * 50, available));
  }
  io_detail::check_count(count * 3, 0, 0, options.max_elements, "corners", name, FileLocation{{}, 80});
  if (available > count * 50) {
    io_detail::warn(options, name, fmt::format("{} bytes after the last triangle ignored", available - count * 50));
  }
  IndexedMesh mesh;
  io_detail::reserve_in_huge_pages(mesh.indices, static_cast<std::size_t>(count) * 3);
  mesh.indices.assign(static_cast<std::size_t>(count) * 3, 0);
  io_detail::reserve_in_huge_pages(mesh.positions, static_cast<std::size_t>(count) / 2 + 3);
  FloatWelder welder(static_cast<std::size_t>(count) / 2 + 3);
  for (std::size_t t = 0; t < count; ++t) {
    const unsigned char* facet = bytes + 84 + 50 * t + 12;  // skip the normal
    for (int k = 0; k < 3; ++k) {
      const unsigned char* at = facet + 12 * k;
      const std::array<std::uint32_t, 3> bits{load_le_u32(at), load_le_u32(at + 4), load_le_u32(at + 8)};
      constexpr std::uint32_t kExponent = 0x7f800000u;  // all ones: infinite or NaN
      if ((bits[0] & kExponent) == kExponent || (bits[1] & kExponent) == kExponent ||
          (bits[2] & kExponent) == kExponent) {
        throw IoError(name, FileLocation{{}, 84 + 50 * t + 12 + 12 * static_cast<std::size_t>(k)},
                      fmt::format("triangle {} has a non-finite vertex coordinate", t));
      }
      mesh.indices[3 * t + static_cast<std::size_t>(k)] = welder.add(mesh, bits);
    }
  }
  return mesh;
}

IndexedMesh read_ascii(std::span<const std::byte> data, const std::string& name, const ReadOptions& options) {
  TextCursor in(data, name);
  in.skip_space();
  if (in.word() != "solid") in.fail("not an ASCII STL file: expected 'solid'");
  in.next_line();
  IndexedMesh mesh;
  Welder welder(std::min<std::size_t>(data.size() / 64 + 16, std::size_t{1} << 24));
  const auto expect = [&](std::string_view keyword) {
    in.skip_space();
    const std::string_view w = in.word();
    if (w != keyword) {
      if (w.empty()) in.fail(fmt::format("expected '{}', found the end of the file", keyword));
      in.fail(fmt::format("expected '{}', found '{}'", keyword, w.substr(0, 24)));
    }
  };
  while (true) {
    in.skip_space();
    if (in.at_end()) break;  // a missing endsolid is tolerated
    const std::string_view w = in.word();
    if (w == "endsolid") {
      in.next_line();
      in.skip_space();
      if (in.at_end()) break;
      // Several solids in one file: continue with the next.
      if (in.word() != "solid") in.fail("expected 'solid' or the end of the file after 'endsolid'");
      in.next_line();
      continue;
    }
    if (w != "facet") in.fail(fmt::format("expected 'facet' or 'endsolid', found '{}'", w.substr(0, 24)));
    in.next_line();  // the normal is ignored
    expect("outer");
    expect("loop");
    for (int k = 0; k < 3; ++k) {
      expect("vertex");
      Vec3 p;
      p.x() = in.coordinate("vertex x coordinate");
      p.y() = in.coordinate("vertex y coordinate");
      p.z() = in.coordinate("vertex z coordinate");
      mesh.indices.push_back(welder.add(mesh, p));
    }
    if (mesh.indices.size() > options.max_elements) in.fail("too many corners (ReadOptions::max_elements)");
    expect("endloop");
    expect("endfacet");
  }
  return mesh;
}

Vec3 facet_normal(const IndexedMesh& mesh, std::size_t t) {
  const auto [a, b, c] = mesh.triangle(t);
  const Vec3 n = (mesh.positions[b] - mesh.positions[a]).cross(mesh.positions[c] - mesh.positions[a]);
  const double length = n.norm();
  return length > 0 ? Vec3(n / length) : Vec3::Zero();
}

}  // namespace

IndexedMesh read_stl(std::span<const std::byte> data, const std::string& name, const ReadOptions& options) {
  if (data.empty()) throw IoError(name, FileLocation{{}, 0}, "empty file");
  if (data.size() >= 84) {
    const std::uint64_t count = load_le_u32(reinterpret_cast<const unsigned char*>(data.data()) + 80);
    // An exact size match is conclusive, even when the 80-byte header starts with "solid".
    if (84 + 50 * count == data.size()) return read_binary(data, name, options);
  }
  if (looks_ascii(data)) return read_ascii(data, name, options);
  if (data.size() < 84) {
    throw IoError(name, FileLocation{{}, 0},
                  fmt::format("file of {} bytes is too small for a binary STL (84 bytes at least) and is not ASCII "
                              "STL",
                              data.size()));
  }
  return read_binary(data, name, options);
}

std::string write_stl(const IndexedMesh& input, const WriteOptions& options) {
  IndexedMesh triangulated;
  const IndexedMesh* mesh = &as_triangle_mesh(input, triangulated);
  const std::size_t nt = mesh->face_count();
  std::string out;
  if (options.binary) {
    if (nt > 0xffffffffull) throw InvalidInput("binary STL holds at most 2^32-1 triangles");
    out.reserve(84 + 50 * nt);
    io_detail::advise_huge_pages(out.data(), out.capacity());
    std::string header = "binary STL written by meshlod";
    header.resize(80, ' ');
    out += header;
    io_detail::append_binary(out, static_cast<std::uint32_t>(nt), false);
    for (std::size_t t = 0; t < nt; ++t) {
      const Vec3 n = facet_normal(*mesh, t);
      for (int k = 0; k < 3; ++k) io_detail::append_binary(out, static_cast<float>(n[k]), false);
      for (Index v : mesh->triangle(t)) {
        for (int k = 0; k < 3; ++k) io_detail::append_binary(out, static_cast<float>(mesh->positions[v][k]), false);
      }
      out += '\0';
      out += '\0';
    }
    return out;
  }
  out.reserve(nt * 250 + 64);
  out += "solid meshlod\n";
  for (std::size_t t = 0; t < nt; ++t) {
    const Vec3 n = facet_normal(*mesh, t);
    out += "facet normal";
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      io_detail::append_number(out, n[k], 9);
    }
    out += "\n outer loop\n";
    for (Index v : mesh->triangle(t)) {
      out += "  vertex";
      for (int k = 0; k < 3; ++k) {
        out += ' ';
        io_detail::append_number(out, mesh->positions[v][k], options.precision);
      }
      out += '\n';
    }
    out += " endloop\nendfacet\n";
  }
  out += "endsolid meshlod\n";
  return out;
}

}  // namespace meshlod
