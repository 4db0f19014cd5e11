#include "meshlod/multires/mt_format.hpp"

#include <cstring>
#include <string_view>

#include "io/detail/file_buffer.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/io/atomic_file.hpp"

namespace meshlod {
namespace {

// Header: magic "MESHLOD\x1fMT\0\0" (12 bytes), u32 version, then u64 vertices, clusters, groups, cluster vertex
// references, triangles, and f64 diagonal: 64 bytes.
constexpr char kMagic[12] = {'M', 'E', 'S', 'H', 'L', 'O', 'D', '\x1f', 'M', 'T', '\0', '\0'};
constexpr std::uint32_t kVersion = 2;  // 1 was the per-collapse DAG (vertex splits)
constexpr std::size_t kHeaderBytes = 64;

class Writer {
 public:
  template <typename T>
  void put(T value) {
    const auto* p = reinterpret_cast<const std::byte*>(&value);  // the format is little-endian, as the host
    out_.insert(out_.end(), p, p + sizeof(T));
  }
  void put_positions(const std::vector<Vec3>& values) {
    for (const Vec3& v : values) {
      for (int a = 0; a < 3; ++a) put(v[a]);
    }
  }
  void put_indices(const std::vector<Index>& values) {
    for (const Index v : values) put(static_cast<std::uint32_t>(v));
  }
  std::vector<std::byte> out_;
};

class Reader {
 public:
  Reader(std::span<const std::byte> in, const std::string& path) : in_(in), path_(path) {}
  template <typename T>
  T get() {
    T value;
    std::memcpy(&value, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  void get_positions(std::vector<Vec3>& out, std::size_t count) {
    out.resize(count);
    for (Vec3& v : out) {
      for (int a = 0; a < 3; ++a) v[a] = get<double>();
    }
  }
  void get_indices(std::vector<Index>& out, std::size_t count) {
    out.resize(count);
    for (Index& v : out) v = get<std::uint32_t>();
  }
  [[nodiscard]] IoError fail(const std::string& reason) const {
    return IoError(path_, FileLocation{.line = std::nullopt, .byte_offset = pos_}, reason);
  }
  std::size_t pos_ = 0;

 private:
  std::span<const std::byte> in_;
  const std::string& path_;
};

}  // namespace

std::vector<std::byte> encode_multi_triangulation(const MultiTriangulation& mt) {
  const MultiTriangulationData& d = mt.data();
  Writer w;
  for (const char c : kMagic) w.put(c);
  w.put(kVersion);
  w.put(static_cast<std::uint64_t>(d.positions.size()));
  w.put(static_cast<std::uint64_t>(d.cluster_maker.size()));
  w.put(static_cast<std::uint64_t>(d.group_error.size()));
  w.put(static_cast<std::uint64_t>(d.cluster_vertices.size()));
  w.put(static_cast<std::uint64_t>(d.cluster_corners.size() / 3));
  w.put(d.diagonal);
  w.put_positions(d.positions);
  for (const double e : d.group_error) w.put(e);
  w.put_positions(d.group_center);
  for (const double r : d.group_radius) w.put(r);
  w.put_indices(d.cluster_vertex_offset);
  w.put_indices(d.cluster_triangle_offset);
  w.put_indices(d.cluster_maker);
  w.put_indices(d.cluster_consumer);
  w.put_indices(d.cluster_vertices);
  for (const std::uint8_t c : d.cluster_corners) w.put(c);
  return std::move(w.out_);
}

void write_multi_triangulation(const MultiTriangulation& mt, const std::filesystem::path& path) {
  const auto bytes = encode_multi_triangulation(mt);
  write_file_atomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

MultiTriangulation decode_multi_triangulation(std::span<const std::byte> in, const std::string& path) {
  Reader r(in, path);
  if (in.size() < kHeaderBytes) throw r.fail("truncated header (an .mt file starts with 64 bytes)");
  if (std::memcmp(in.data(), kMagic, sizeof kMagic) != 0) throw r.fail("not a meshlod .mt file (bad magic)");
  r.pos_ = sizeof kMagic;
  if (const auto version = r.get<std::uint32_t>(); version != kVersion) {
    throw r.fail("unsupported .mt version " + std::to_string(version) + " (this meshlod reads version " +
                 std::to_string(kVersion) + "; version 1 was the per-collapse DAG: rebuild the file with meshlod mt build)");
  }
  const auto v_count = r.get<std::uint64_t>(), c_count = r.get<std::uint64_t>(), g_count = r.get<std::uint64_t>(),
             refs = r.get<std::uint64_t>(), t_count = r.get<std::uint64_t>();
  const auto diagonal = r.get<double>();
  // Every count is bounded by the image size before it sizes an allocation (no overflow: each is < 2^40).
  constexpr std::uint64_t kLimit = std::uint64_t{1} << 40;
  if (v_count >= kLimit || c_count >= kLimit || g_count >= kLimit || refs >= kLimit || t_count >= kLimit) {
    throw r.fail("header counts out of range");
  }
  const std::uint64_t expected =
      kHeaderBytes + 24 * v_count + 40 * g_count + 8 * (c_count + 1) + 8 * c_count + 4 * refs + 3 * t_count;
  if (expected != in.size()) {
    throw r.fail("the header's counts need " + std::to_string(expected) + " bytes, the file has " +
                 std::to_string(in.size()));
  }
  MultiTriangulationData d;
  d.diagonal = diagonal;
  r.get_positions(d.positions, v_count);
  d.group_error.resize(g_count);
  for (double& e : d.group_error) e = r.get<double>();
  r.get_positions(d.group_center, g_count);
  d.group_radius.resize(g_count);
  for (double& x : d.group_radius) x = r.get<double>();
  r.get_indices(d.cluster_vertex_offset, c_count + 1);
  r.get_indices(d.cluster_triangle_offset, c_count + 1);
  r.get_indices(d.cluster_maker, c_count);
  r.get_indices(d.cluster_consumer, c_count);
  r.get_indices(d.cluster_vertices, refs);
  d.cluster_corners.resize(3 * t_count);
  for (std::uint8_t& c : d.cluster_corners) c = r.get<std::uint8_t>();
  try {
    return MultiTriangulation::from_data(std::move(d));
  } catch (const InvalidInput& e) {
    r.pos_ = kHeaderBytes;
    throw r.fail(e.what());
  }
}

MultiTriangulation read_multi_triangulation(const std::filesystem::path& path) {
  // The mesh readers' file primitive: one mapping or read, and "is a directory" rather than a truncated header.
  const io_detail::FileBuffer file = io_detail::FileBuffer::read(path);
  return decode_multi_triangulation(file.bytes(), path.string());
}

}  // namespace meshlod
