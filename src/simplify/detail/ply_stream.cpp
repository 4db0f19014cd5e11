#include "simplify/detail/ply_stream.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>

#include "meshlod/core/error.hpp"

namespace meshlod::detail {
namespace {

using io_detail::PlyElement;
using io_detail::PlyProperty;
using io_detail::PlyType;
using io_detail::type_size;

constexpr std::size_t kMaxHeaderBytes = std::size_t{64} << 20;
constexpr std::size_t kMinChunk = 64;

// An integer list count or index; PLY index types are integers, checked when the header is read.
std::int64_t load_integer(const unsigned char* p, PlyType t, bool swap) {
  switch (t) {
    case PlyType::int8: return static_cast<std::int8_t>(*p);
    case PlyType::uint8: return *p;
    case PlyType::int16: return io_detail::load<std::int16_t>(p, swap);
    case PlyType::uint16: return io_detail::load<std::uint16_t>(p, swap);
    case PlyType::int32: return io_detail::load<std::int32_t>(p, swap);
    case PlyType::uint32: return io_detail::load<std::uint32_t>(p, swap);
    default: return 0;
  }
}

}  // namespace

PlyStream::PlyStream(const std::filesystem::path& path, std::size_t chunk_bytes) : name_(path.string()) {
  if (chunk_bytes < kMinChunk) throw InvalidInput(fmt::format("chunk_bytes {} is below {}", chunk_bytes, kMinChunk));
  file_.fd = ::open(name_.c_str(), O_RDONLY | O_CLOEXEC);
  if (file_.fd < 0) throw IoError(name_, {}, fmt::format("cannot open: {}", std::strerror(errno)));
  struct stat st {};
  if (::fstat(file_.fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    throw IoError(name_, {}, "not a regular file");
  }
  file_size_ = static_cast<std::uint64_t>(st.st_size);

  // The header: read until "end_header" is in the prefix (headers are a few hundred bytes; the cap guards a file
  // that is not a PLY at all).
  {
    std::vector<unsigned char> head;
    std::size_t bytes = static_cast<std::size_t>(std::min<std::uint64_t>(file_size_, std::size_t{1} << 16));
    while (true) {
      head.resize(bytes);
      for (std::size_t done = 0; done < bytes;) {
        const ssize_t got = ::pread(file_.fd, head.data() + done, bytes - done, static_cast<off_t>(done));
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0) fail(done, "read error in the header");
        done += static_cast<std::size_t>(got);
      }
      const std::string_view text(reinterpret_cast<const char*>(head.data()), head.size());
      if (text.find("end_header") != std::string_view::npos || bytes >= file_size_ || bytes >= kMaxHeaderBytes) break;
      bytes = static_cast<std::size_t>(std::min<std::uint64_t>({file_size_, std::uint64_t{4} * bytes, kMaxHeaderBytes}));
    }
    header_ = io_detail::parse_ply_header({reinterpret_cast<const std::byte*>(head.data()), head.size()}, name_, {});
  }
  buffer_.resize(chunk_bytes);
  if (header_.encoding == io_detail::PlyEncoding::ascii) {
    fail(0, "ASCII PLY: the out-of-core reader reads binary PLY only (meshlod convert writes binary PLY)");
  }
  swap_ = (header_.encoding == io_detail::PlyEncoding::big) != (std::endian::native == std::endian::big);

  std::vector<PlyElement>& elements = header_.elements;
  const auto find = [&](std::string_view n) {
    return static_cast<std::size_t>(std::find_if(elements.begin(), elements.end(), [&](const PlyElement& e) {
                                      return e.name == n;
                                    }) - elements.begin());
  };
  vertex_ = find("vertex");
  face_ = find("face");
  if (vertex_ == elements.size()) fail(0, "the file has no vertex element");
  if (face_ == elements.size()) fail(0, "the file has no face element (tristrips are not read out of core)");
  const PlyElement& v = elements[vertex_];
  const auto at_line = [&](const PlyElement& e, const std::string& reason) {
    throw IoError(name_, FileLocation{e.line, {}}, reason);
  };
  if (!v.is_fixed_size()) at_line(v, "the vertex element has a list property (not read out of core)");
  std::array<bool, 3> found{};
  std::size_t offset = 0;
  for (const PlyProperty& p : v.properties) {
    const int axis = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
    if (axis >= 0 && !found[axis]) {
      found[axis] = true;
      xyz_offset_[axis] = offset;
      xyz_type_[axis] = p.type;
    }
    offset += type_size(p.type);
  }
  if (!(found[0] && found[1] && found[2])) at_line(v, "the vertex element lacks an x, y or z property");
  const PlyElement& f = elements[face_];
  index_property_ = f.properties.size();
  for (std::size_t i = 0; i < f.properties.size(); ++i) {
    const PlyProperty& p = f.properties[i];
    if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
      if (io_detail::is_float(p.type)) at_line(f, fmt::format("{} is a list of floats, not indices", p.name));
      index_property_ = i;
      break;
    }
  }
  if (index_property_ == f.properties.size() && f.count != 0) at_line(f, "the face element has no vertex_indices list");

  // Counts against the file size, before anything is allocated from them.
  const std::uint64_t available = file_size_ - std::min<std::uint64_t>(file_size_, header_.body_offset);
  for (const PlyElement& e : elements) {
    io_detail::check_count(e.count, e.min_binary_size(), available, std::numeric_limits<std::uint64_t>::max(),
                           (e.name + " elements").c_str(), name_, FileLocation{e.line, {}});
  }
  if (v.count >= kInvalidIndex) {
    throw InvalidInput(fmt::format("{}: {} vertices exceed 32-bit indices", name_, v.count));
  }
  element_offset_.push_back(header_.body_offset);
}

PlyStream::FileDescriptor::~FileDescriptor() {
  if (fd >= 0) ::close(fd);
}

void PlyStream::fail(std::uint64_t offset, const std::string& reason) const {
  throw IoError(name_, FileLocation{{}, offset}, reason);
}

void PlyStream::seek(std::uint64_t offset) {
  if (offset >= buffer_offset_ && offset <= buffer_offset_ + end_) {
    pos_ = static_cast<std::size_t>(offset - buffer_offset_);
    return;
  }
  if (::lseek(file_.fd, static_cast<off_t>(offset), SEEK_SET) < 0) fail(offset, "seek failed");
  buffer_offset_ = offset;
  pos_ = end_ = 0;
}

void PlyStream::need(std::size_t n, std::uint64_t index, const PlyElement& e) {
  if (end_ - pos_ >= n) return;
  if (n > buffer_.size()) buffer_.resize(n);  // one element wider than the chunk (bounded by the header)
  std::memmove(buffer_.data(), buffer_.data() + pos_, end_ - pos_);
  buffer_offset_ += pos_;
  end_ -= pos_;
  pos_ = 0;
  while (end_ < n) {
    const ssize_t got = ::read(file_.fd, buffer_.data() + end_, buffer_.size() - end_);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) fail(offset(), fmt::format("read error: {}", std::strerror(errno)));
    if (got == 0) {
      fail(offset(), fmt::format("truncated file: {} element {} of {} needs {} more bytes, {} remain", e.name, index,
                                 e.count, n, end_));
    }
    end_ += static_cast<std::size_t>(got);
  }
}

void PlyStream::skip(std::uint64_t bytes, std::uint64_t index, const PlyElement& e) {
  if (bytes <= end_ - pos_) {
    pos_ += static_cast<std::size_t>(bytes);
    return;
  }
  const std::uint64_t target = offset() + bytes;
  if (target > file_size_) {
    fail(offset(), fmt::format("truncated file: {} element {} of {} needs {} more bytes, {} remain", e.name, index,
                               e.count, bytes, file_size_ - offset()));
  }
  seek(target);
}

std::uint64_t PlyStream::list_count(const PlyProperty& p, std::uint64_t index, const PlyElement& e) {
  const std::size_t size = type_size(p.count_type);
  need(size, index, e);
  const std::int64_t n = load_integer(buffer_.data() + pos_, p.count_type, swap_);
  if (n < 0) fail(offset(), fmt::format("{} element {}: negative list count {}", e.name, index, n));
  pos_ += size;
  return static_cast<std::uint64_t>(n);
}

void PlyStream::skip_element(std::size_t i) {
  const PlyElement& e = header_.elements[i];
  if (e.is_fixed_size()) return skip(e.count * e.min_binary_size(), 0, e);  // bounded by the file size
  for (std::uint64_t k = 0; k < e.count; ++k) {
    for (const PlyProperty& p : e.properties) {
      if (!p.is_list) {
        skip(type_size(p.type), k, e);
        continue;
      }
      skip(list_count(p, k, e) * type_size(p.type), k, e);
    }
  }
}

void PlyStream::seek_element(std::size_t i) {
  while (element_offset_.size() <= i) {
    const std::size_t known = element_offset_.size() - 1;
    seek(element_offset_[known]);
    skip_element(known);
    element_offset_.push_back(offset());
  }
  seek(element_offset_[i]);
}

void PlyStream::read_vertices(const std::function<void(std::span<const Vec3f>)>& sink) {
  seek_element(vertex_);
  const PlyElement& e = header_.elements[vertex_];
  const std::size_t stride = e.min_binary_size();
  const std::size_t per_chunk = std::max<std::size_t>(1, buffer_.size() / stride);
  std::vector<Vec3f> batch;
  batch.reserve(std::min<std::uint64_t>(per_chunk, e.count));
  for (std::uint64_t v = 0; v < e.count;) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(per_chunk, e.count - v));
    need(n * stride, v, e);
    batch.clear();
    const unsigned char* base = buffer_.data() + pos_;
    for (std::size_t k = 0; k < n; ++k) {
      const unsigned char* p = base + k * stride;
      Vec3f q;
      for (int a = 0; a < 3; ++a) {
        const double x = io_detail::load_double(p + xyz_offset_[a], xyz_type_[a], swap_);
        q[a] = static_cast<float>(x);
        if (!std::isfinite(q[a])) {
          fail(offset() + k * stride, fmt::format("vertex {} has a coordinate {} that is not a finite float", v + k, x));
        }
      }
      batch.push_back(q);
    }
    pos_ += n * stride;
    v += n;
    sink(batch);
  }
}

void PlyStream::read_faces(const std::function<void(std::span<const Triangle>)>& sink) {
  seek_element(face_);
  const PlyElement& e = header_.elements[face_];
  const std::uint64_t nv = vertex_count();
  std::vector<Triangle> batch;
  batch.reserve(std::max<std::size_t>(1, std::min<std::uint64_t>(buffer_.size() / 13, 3 * e.count)));
  for (std::uint64_t k = 0; k < e.count; ++k) {
    const std::uint64_t start = offset();
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const PlyProperty& p = e.properties[i];
      if (!p.is_list) {
        skip(type_size(p.type), k, e);
        continue;
      }
      const std::uint64_t n = list_count(p, k, e);
      const std::size_t item = type_size(p.type);
      if (i != index_property_) {
        skip(n * item, k, e);
        continue;
      }
      // Fanned on the fly: a lying list count costs reads (up to the end of the file), never memory.
      Index first = 0, previous = 0;
      for (std::uint64_t c = 0; c < n; ++c) {
        need(item, k, e);
        const std::int64_t index = load_integer(buffer_.data() + pos_, p.type, swap_);
        if (index < 0 || static_cast<std::uint64_t>(index) >= nv) {
          fail(start, fmt::format("face {}: vertex index {} is out of range: the file has {} vertices", k, index, nv));
        }
        pos_ += item;
        const auto current = static_cast<Index>(index);
        if (c >= 2) {
          if (batch.size() == batch.capacity()) {
            sink(batch);
            batch.clear();
          }
          batch.push_back({first, previous, current});
        }
        if (c == 0) first = current;
        previous = current;
      }
      if (n < 3) ++short_faces_;
    }
  }
  if (!batch.empty()) sink(batch);
}

}  // namespace meshlod::detail
