#pragma once

/// The PLY header and the binary value decoding, shared by the in-memory reader (ply.cpp) and the streaming reader
/// of the out-of-core simplifier (simplify/detail/ply_stream.cpp).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "io/detail/common.hpp"

namespace meshlod::io_detail {

enum class PlyType : std::uint8_t { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

constexpr std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::int8:
    case PlyType::uint8: return 1;
    case PlyType::int16:
    case PlyType::uint16: return 2;
    case PlyType::int32:
    case PlyType::uint32:
    case PlyType::float32: return 4;
    case PlyType::float64: return 8;
  }
  return 0;
}

constexpr bool is_float(PlyType t) { return t == PlyType::float32 || t == PlyType::float64; }

/// Where a property's value goes (assigned by the reader, not by the header parser).
enum class PlyRole : std::uint8_t { skip, x, y, z, nx, ny, nz, red, green, blue, alpha, u, v, channel, indices, texcoord };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::float32;
  bool is_list = false;
  PlyType count_type = PlyType::uint8;
  PlyRole role = PlyRole::skip;
  std::size_t channel = 0;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::uint64_t line = 0;  ///< header line of the element declaration
  std::vector<PlyProperty> properties;

  /// Bytes of one element in a binary body, counting each list as its count alone.
  [[nodiscard]] std::uint64_t min_binary_size() const {
    std::uint64_t size = 0;
    for (const PlyProperty& p : properties) size += type_size(p.is_list ? p.count_type : p.type);
    return size;
  }
  [[nodiscard]] bool is_fixed_size() const {
    for (const PlyProperty& p : properties) {
      if (p.is_list) return false;
    }
    return true;
  }
};

enum class PlyEncoding { ascii, little, big };

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::ascii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;       ///< byte offset of the first element after "end_header\n"
  std::uint64_t end_header_line = 0;  ///< line number of "end_header"
};

/// Parses the header at the start of `data` (which must hold at least the whole header; the body may be cut).
/// Throws IoError naming `name` and the line for a malformed header or one without "end_header".
PlyHeader parse_ply_header(std::span<const std::byte> data, const std::string& name, const ReadOptions& options);

template <typename T>
T load(const unsigned char* p, bool swap) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap) swap_bytes(bytes, sizeof(T));
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

/// One binary value of type `t` at `p`, byte-swapped when `swap`.
inline double load_double(const unsigned char* p, PlyType t, bool swap) {
  switch (t) {
    case PlyType::int8: return static_cast<std::int8_t>(*p);
    case PlyType::uint8: return *p;
    case PlyType::int16: return load<std::int16_t>(p, swap);
    case PlyType::uint16: return load<std::uint16_t>(p, swap);
    case PlyType::int32: return load<std::int32_t>(p, swap);
    case PlyType::uint32: return load<std::uint32_t>(p, swap);
    case PlyType::float32: return load<float>(p, swap);
    case PlyType::float64: return load<double>(p, swap);
  }
  return 0.0;
}

}  // namespace meshlod::io_detail
