#include "meshlod/multires/mt_format.hpp"

#include <cstring>
#include <fstream>
#include <iterator>
#include <string_view>

#include "meshlod/core/error.hpp"
#include "meshlod/io/atomic_file.hpp"

namespace meshlod {
namespace {

// Header: magic "MESHLOD\x1fMT\0\0" (12 bytes), u32 version, then u64 base_vertices, splits, base_faces,
// full_faces, repoints, and f64 diagonal: 64 bytes.
constexpr char kMagic[12] = {'M', 'E', 'S', 'H', 'L', 'O', 'D', '\x1f', 'M', 'T', '\0', '\0'};
constexpr std::uint32_t kVersion = 1;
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
  const ProgressiveMesh::Data& s = d.splits;
  Writer w;
  for (const char c : kMagic) w.put(c);
  w.put(kVersion);
  w.put(static_cast<std::uint64_t>(s.base_vertices));
  w.put(static_cast<std::uint64_t>(s.split_vertex.size()));
  w.put(static_cast<std::uint64_t>(s.face_offset.front()));
  w.put(static_cast<std::uint64_t>(s.face_offset.back()));
  w.put(static_cast<std::uint64_t>(s.repoint_corner.size()));
  w.put(d.diagonal);
  w.put_positions(s.base_positions);
  w.put_positions(s.split_position);
  w.put_indices(s.corners);
  w.put_indices(s.face_offset);
  w.put_indices(s.split_vertex);
  w.put_indices(s.repoint_offset);
  w.put_indices(s.repoint_corner);
  for (const double e : d.node_error) w.put(e);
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
    throw r.fail("unsupported .mt version " + std::to_string(version));
  }
  const auto base_v = r.get<std::uint64_t>(), n = r.get<std::uint64_t>(), base_f = r.get<std::uint64_t>(),
             full_f = r.get<std::uint64_t>(), repoints = r.get<std::uint64_t>();
  const auto diagonal = r.get<double>();
  // Every count is bounded by the image size before it sizes an allocation (no overflow: each is < 2^40).
  constexpr std::uint64_t kLimit = std::uint64_t{1} << 40;
  if (base_v >= kLimit || n >= kLimit || base_f >= kLimit || full_f >= kLimit || repoints >= kLimit ||
      full_f < base_f) {
    throw r.fail("header counts out of range");
  }
  const std::uint64_t expected = kHeaderBytes + 24 * (base_v + n) + 12 * full_f + 4 * (n + 1) + 4 * n +
                                 4 * (n + 1) + 4 * repoints + 8 * n;
  if (expected != in.size()) {
    throw r.fail("the header's counts need " + std::to_string(expected) + " bytes, the file has " +
                 std::to_string(in.size()));
  }
  MultiTriangulationData d;
  d.diagonal = diagonal;
  ProgressiveMesh::Data& s = d.splits;
  s.base_vertices = base_v;
  r.get_positions(s.base_positions, base_v);
  r.get_positions(s.split_position, n);
  r.get_indices(s.corners, 3 * full_f);
  r.get_indices(s.face_offset, n + 1);
  r.get_indices(s.split_vertex, n);
  r.get_indices(s.repoint_offset, n + 1);
  r.get_indices(s.repoint_corner, repoints);
  d.node_error.resize(n);
  for (double& e : d.node_error) e = r.get<double>();
  if (s.face_offset.front() != base_f || s.face_offset.back() != full_f) {
    r.pos_ = kHeaderBytes;
    throw r.fail("face offsets disagree with the header's face counts");
  }
  for (const Vec3& p : s.base_positions) {
    if (!p.allFinite()) throw r.fail("a position is not finite");
  }
  for (const Vec3& p : s.split_position) {
    if (!p.allFinite()) throw r.fail("a position is not finite");
  }
  try {
    return MultiTriangulation::from_data(std::move(d));
  } catch (const InvalidInput& e) {
    r.pos_ = kHeaderBytes;
    throw r.fail(e.what());
  }
}

MultiTriangulation read_multi_triangulation(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw IoError(path.string(), {}, "cannot open");
  const std::vector<char> raw((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  return decode_multi_triangulation(std::as_bytes(std::span(raw)), path.string());
}

}  // namespace meshlod
