// quantized-mesh-1.0 (github.com/CesiumGS/quantized-mesh). The horizon occlusion point follows Cesium's
// EllipsoidalOccluder.computeHorizonCullingPoint: in the ellipsoid-scaled frame (where WGS84 is the unit sphere),
// along the direction of the bounding sphere's centre, the smallest distance from which every vertex is still
// visible over the horizon; below-ellipsoid vertices count as on it.
#include "meshlod/terrain/quantized_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include <fmt/format.h>

#include "io/detail/file_buffer.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/io/atomic_file.hpp"

namespace meshlod {
namespace {

constexpr double kWgs84A = 6378137.0;
constexpr double kWgs84B = 6356752.3142451793;
constexpr double kMax = QuantizedMesh::kMaxValue;
constexpr std::size_t kHeaderBytes = 88;
constexpr std::uint8_t kOctNormalsId = 1;
constexpr std::size_t kMax16BitVertices = 65536;

using Point = std::array<double, 3>;

template <typename T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

std::uint16_t zigzag(int delta) {
  return static_cast<std::uint16_t>((static_cast<unsigned>(delta) << 1) ^ static_cast<unsigned>(delta >> 31));
}
int unzigzag(std::uint16_t value) { return (value >> 1) ^ -(value & 1); }

double sign_not_zero(double x) { return x < 0.0 ? -1.0 : 1.0; }

// Oct encoding (Cigolle et al. 2014) to two bytes, as Cesium's AttributeCompression.octEncodeInRange(n, 255).
std::array<std::uint8_t, 2> oct_encode(Point n) {
  double len = std::abs(n[0]) + std::abs(n[1]) + std::abs(n[2]);
  if (len == 0.0) {
    n = Point{0.0, 0.0, 1.0};
    len = 1.0;
  }
  double x = n[0] / len, y = n[1] / len;
  if (n[2] < 0.0) {
    const double ox = x;
    x = (1.0 - std::abs(y)) * sign_not_zero(ox);
    y = (1.0 - std::abs(ox)) * sign_not_zero(y);
  }
  auto snorm = [](double t) { return static_cast<std::uint8_t>(std::lround((std::clamp(t, -1.0, 1.0) * 0.5 + 0.5) * 255.0)); };
  return {snorm(x), snorm(y)};
}

Point sub(const Point& a, const Point& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Point cross(const Point& a, const Point& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Point& a, const Point& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const Point& a) { return std::sqrt(dot(a, a)); }

// Cesium's EllipsoidalOccluder: horizon culling point for `points` (ECEF) along `direction` (ECEF).
Point horizon_occlusion_point(const std::vector<Point>& points, const Point& direction) {
  const Point radii{kWgs84A, kWgs84A, kWgs84B};
  auto scaled = [&](const Point& p) { return Point{p[0] / radii[0], p[1] / radii[1], p[2] / radii[2]}; };
  Point d = scaled(direction);
  const double dlen = norm(d);
  if (dlen == 0.0) return {0.0, 0.0, 0.0};
  d = {d[0] / dlen, d[1] / dlen, d[2] / dlen};
  double magnitude = 0.0;
  for (const Point& p : points) {
    const Point s = scaled(p);
    double m2 = dot(s, s), m = std::sqrt(m2);
    if (m == 0.0) continue;
    const Point dir{s[0] / m, s[1] / m, s[2] / m};
    m2 = std::max(1.0, m2);
    m = std::max(1.0, m);
    const double cos_alpha = dot(dir, d);
    const double sin_alpha = norm(cross(dir, d));
    const double cos_beta = 1.0 / m;
    const double sin_beta = std::sqrt(m2 - 1.0) * cos_beta;
    const double candidate = 1.0 / (cos_alpha * cos_beta - sin_alpha * sin_beta);
    // A vertex more than 90 degrees of horizon away: Cesium leaves the point undefined; we write the origin.
    if (!(candidate > 0.0) || !std::isfinite(candidate)) return {0.0, 0.0, 0.0};
    magnitude = std::max(magnitude, candidate);
  }
  return {d[0] * magnitude, d[1] * magnitude, d[2] * magnitude};
}

class Cursor {
 public:
  Cursor(std::span<const std::byte> data, const std::string& name) : data_(data), name_(name) {}
  template <typename T>
  T get() {
    need(sizeof(T), "truncated file");
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  void need(std::uint64_t bytes, const char* what) const {
    if (bytes > data_.size() - pos_) fail(what);
  }
  // A u32 count of items of `item_bytes` each, checked against what is left before anything is allocated.
  std::size_t count(std::size_t item_bytes, const char* what) {
    const std::uint64_t n = get<std::uint32_t>();
    if (n * item_bytes > data_.size() - pos_) fail(fmt::format("{} count {} does not fit the file", what, n));
    return static_cast<std::size_t>(n);
  }
  void align(std::size_t to) {
    const std::size_t pad = (to - pos_ % to) % to;
    need(pad, "truncated file (index padding)");
    pos_ += pad;
  }
  void skip(std::size_t bytes) { pos_ += bytes; }
  [[nodiscard]] std::size_t position() const { return pos_; }
  [[nodiscard]] std::size_t remaining() const { return data_.size() - pos_; }
  [[noreturn]] void fail(const std::string& reason) const {
    throw IoError(name_, {.line = {}, .byte_offset = pos_}, reason);
  }

 private:
  std::span<const std::byte> data_;
  const std::string& name_;
  std::size_t pos_ = 0;
};

}  // namespace

std::array<double, 3> wgs84_to_ecef(double longitude_deg, double latitude_deg, double height) {
  const double lon = longitude_deg * std::numbers::pi / 180.0, lat = latitude_deg * std::numbers::pi / 180.0;
  const double e2 = 1.0 - (kWgs84B * kWgs84B) / (kWgs84A * kWgs84A);
  const double s = std::sin(lat), c = std::cos(lat);
  const double n = kWgs84A / std::sqrt(1.0 - e2 * s * s);
  return {(n + height) * c * std::cos(lon), (n + height) * c * std::sin(lon), (n * (1.0 - e2) + height) * s};
}

TileRectangle raster_rectangle(const HeightField& field) {
  const GeoReference& g = field.geo;
  const double x0 = g.x(0.0), x1 = g.x(static_cast<double>(field.width() - 1));
  const double y0 = g.y(0.0), y1 = g.y(static_cast<double>(field.height() - 1));
  return {.west = std::min(x0, x1), .south = std::min(y0, y1), .east = std::max(x0, x1), .north = std::max(y0, y1),
          .is_geographic = g.is_geographic};
}

std::string encode_quantized_mesh(const IndexedMesh& mesh, const QuantizedMeshSettings& settings) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("encode_quantized_mesh: the mesh must be a triangle mesh");
  const TileRectangle& r = settings.rectangle;
  if (!(r.east > r.west) || !(r.north > r.south) || !std::isfinite(r.east - r.west) || !std::isfinite(r.north - r.south)) {
    throw InvalidInput(fmt::format("encode_quantized_mesh: empty or inverted rectangle (west {}, south {}, east {}, north {})",
                                   r.west, r.south, r.east, r.north));
  }
  const std::size_t n = mesh.vertex_count();
  if (n > 0xffffffffu) throw InvalidInput("encode_quantized_mesh: more than 2^32 vertices");
  double lo = settings.min_height, hi = settings.max_height;
  for (const Vec3& p : mesh.positions) {
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  if (n == 0) lo = hi = 0.0;
  // The header holds floats: widen them outward so the decoded range still contains every height.
  float lo_f = static_cast<float>(lo), hi_f = static_cast<float>(hi);
  if (lo_f > lo) lo_f = std::nextafter(lo_f, -INFINITY);
  if (hi_f < hi) hi_f = std::nextafter(hi_f, INFINITY);

  // Renumber by first use (high-water-mark coding needs it); unreferenced vertices last.
  std::vector<std::uint32_t> new_of(n, 0xffffffffu), old_of;
  old_of.reserve(n);
  for (Index i : mesh.indices) {
    if (i >= n) throw InvalidInput(fmt::format("encode_quantized_mesh: vertex index {} out of range", i));
    if (new_of[i] == 0xffffffffu) {
      new_of[i] = static_cast<std::uint32_t>(old_of.size());
      old_of.push_back(static_cast<std::uint32_t>(i));
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (new_of[i] == 0xffffffffu) {
      new_of[i] = static_cast<std::uint32_t>(old_of.size());
      old_of.push_back(static_cast<std::uint32_t>(i));
    }
  }

  QuantizedMesh q;
  q.u.resize(n);
  q.v.resize(n);
  q.height.resize(n);
  auto quantize = [](double value, double from, double to, double slack) -> double {
    const double t = (value - from) / (to - from);
    return t >= -slack && t <= 1.0 + slack ? std::clamp(t, 0.0, 1.0) : -1.0;
  };
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& p = mesh.positions[old_of[k]];
    const double tu = quantize(p.x(), r.west, r.east, 1e-9), tv = quantize(p.y(), r.south, r.north, 1e-9);
    if (tu < 0.0 || tv < 0.0) {
      throw InvalidInput(fmt::format("encode_quantized_mesh: vertex {} ({}, {}) lies outside the rectangle "
                                     "(west {}, south {}, east {}, north {})",
                                     old_of[k], p.x(), p.y(), r.west, r.south, r.east, r.north));
    }
    q.u[k] = static_cast<std::uint16_t>(std::lround(tu * kMax));
    q.v[k] = static_cast<std::uint16_t>(std::lround(tv * kMax));
    q.height[k] = hi_f > lo_f ? static_cast<std::uint16_t>(std::lround(
                                    std::clamp((p.z() - lo_f) / (static_cast<double>(hi_f) - lo_f), 0.0, 1.0) * kMax))
                              : 0;
  }
  q.indices.reserve(mesh.indices.size());
  for (std::size_t t = 0; t < mesh.face_count(); ++t) {
    auto tri = mesh.triangle(t);
    const Vec3 &a = mesh.positions[tri[0]], &b = mesh.positions[tri[1]], &c = mesh.positions[tri[2]];
    if ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()) < 0.0) std::swap(tri[1], tri[2]);
    for (Index i : tri) q.indices.push_back(new_of[i]);
  }
  for (std::uint32_t k = 0; k < n; ++k) {
    if (q.u[k] == 0) q.west.push_back(k);
    if (q.v[k] == 0) q.south.push_back(k);
    if (q.u[k] == kMax) q.east.push_back(k);
    if (q.v[k] == kMax) q.north.push_back(k);
  }
  auto by_v = [&](std::uint32_t a, std::uint32_t b) { return q.v[a] < q.v[b]; };
  auto by_u = [&](std::uint32_t a, std::uint32_t b) { return q.u[a] < q.u[b]; };
  std::sort(q.west.begin(), q.west.end(), by_v);
  std::sort(q.east.begin(), q.east.end(), by_v);
  std::sort(q.south.begin(), q.south.end(), by_u);
  std::sort(q.north.begin(), q.north.end(), by_u);

  // The header's frame: ECEF for a geographic tile, the raster's own (x, y, height) otherwise.
  auto position = [&](std::size_t k) -> Point {
    const Vec3& p = mesh.positions[old_of[k]];
    return r.is_geographic ? wgs84_to_ecef(p.x(), p.y(), p.z()) : Point{p.x(), p.y(), p.z()};
  };
  std::vector<Point> points(n);
  Point box_lo{INFINITY, INFINITY, INFINITY}, box_hi{-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t k = 0; k < n; ++k) {
    points[k] = position(k);
    for (int i = 0; i < 3; ++i) {
      box_lo[i] = std::min(box_lo[i], points[k][i]);
      box_hi[i] = std::max(box_hi[i], points[k][i]);
    }
  }
  QuantizedMeshHeader& hd = q.header;
  const double mid_lon = 0.5 * (r.west + r.east), mid_lat = 0.5 * (r.south + r.north), mid_h = 0.5 * (lo + hi);
  hd.center = r.is_geographic ? wgs84_to_ecef(mid_lon, mid_lat, mid_h) : Point{mid_lon, mid_lat, mid_h};
  hd.min_height = lo_f;
  hd.max_height = hi_f;
  if (n > 0) {
    for (int i = 0; i < 3; ++i) hd.sphere_center[i] = 0.5 * (box_lo[i] + box_hi[i]);
    for (const Point& p : points) hd.sphere_radius = std::max(hd.sphere_radius, norm(sub(p, hd.sphere_center)));
  } else {
    hd.sphere_center = hd.center;
  }
  hd.horizon_occlusion_point = r.is_geographic ? horizon_occlusion_point(points, hd.sphere_center) : hd.sphere_center;

  if (settings.vertex_normals) {
    std::vector<Point> normals(n, Point{0.0, 0.0, 0.0});
    for (std::size_t t = 0; t + 2 < q.indices.size(); t += 3) {
      const std::uint32_t a = q.indices[t], b = q.indices[t + 1], c = q.indices[t + 2];
      const Point f = cross(sub(points[b], points[a]), sub(points[c], points[a]));  // |f| = 2 * area
      for (std::uint32_t k : {a, b, c}) {
        for (int i = 0; i < 3; ++i) normals[k][i] += f[i];
      }
    }
    q.oct_normals.reserve(2 * n);
    for (std::size_t k = 0; k < n; ++k) {
      Point nk = normals[k];
      if (norm(nk) == 0.0) nk = r.is_geographic ? points[k] : Point{0.0, 0.0, 1.0};  // isolated vertex: straight up
      const auto xy = oct_encode(nk);
      q.oct_normals.push_back(xy[0]);
      q.oct_normals.push_back(xy[1]);
    }
  }

  std::string out;
  out.reserve(kHeaderBytes + 4 + 6 * n + 4 * (q.indices.size() + n) + 64);
  for (double c : hd.center) put(out, c);
  put(out, hd.min_height);
  put(out, hd.max_height);
  for (double c : hd.sphere_center) put(out, c);
  put(out, hd.sphere_radius);
  for (double c : hd.horizon_occlusion_point) put(out, c);
  put(out, static_cast<std::uint32_t>(n));
  for (const auto* values : {&q.u, &q.v, &q.height}) {
    int previous = 0;
    for (std::uint16_t value : *values) {
      put(out, zigzag(value - previous));
      previous = value;
    }
  }
  const bool wide = n > kMax16BitVertices;
  auto put_index = [&](std::uint32_t value) {
    if (wide) {
      put(out, value);
    } else {
      put(out, static_cast<std::uint16_t>(value));
    }
  };
  const std::size_t alignment = wide ? 4 : 2;
  out.append((alignment - out.size() % alignment) % alignment, '\0');
  put(out, static_cast<std::uint32_t>(q.indices.size() / 3));
  std::uint32_t highest = 0;
  for (std::uint32_t index : q.indices) {
    put_index(highest - index);
    if (index == highest) ++highest;
  }
  for (const auto* edge : {&q.west, &q.south, &q.east, &q.north}) {
    put(out, static_cast<std::uint32_t>(edge->size()));
    for (std::uint32_t index : *edge) put_index(index);
  }
  if (settings.vertex_normals) {
    put(out, kOctNormalsId);
    put(out, static_cast<std::uint32_t>(q.oct_normals.size()));
    out.append(reinterpret_cast<const char*>(q.oct_normals.data()), q.oct_normals.size());
  }
  return out;
}

QuantizedMesh decode_quantized_mesh(std::span<const std::byte> data, const std::string& name_for_errors) {
  Cursor in(data, name_for_errors);
  QuantizedMesh q;
  QuantizedMeshHeader& hd = q.header;
  in.need(kHeaderBytes, "truncated header (a quantized-mesh tile starts with 88 header bytes)");
  for (double& c : hd.center) c = in.get<double>();
  hd.min_height = in.get<float>();
  hd.max_height = in.get<float>();
  for (double& c : hd.sphere_center) c = in.get<double>();
  hd.sphere_radius = in.get<double>();
  for (double& c : hd.horizon_occlusion_point) c = in.get<double>();
  if (!std::isfinite(hd.min_height) || !std::isfinite(hd.max_height) || hd.min_height > hd.max_height) {
    in.fail(fmt::format("bad height range [{}, {}] in the header", hd.min_height, hd.max_height));
  }

  const std::size_t n = in.count(6, "vertex");
  for (auto* values : {&q.u, &q.v, &q.height}) {
    values->resize(n);
    int value = 0;
    for (std::size_t k = 0; k < n; ++k) {
      value += unzigzag(in.get<std::uint16_t>());
      if (value < 0 || value > QuantizedMesh::kMaxValue) {
        in.fail(fmt::format("vertex {}: decoded value {} outside 0..32767", k, value));
      }
      (*values)[k] = static_cast<std::uint16_t>(value);
    }
  }
  const bool wide = n > kMax16BitVertices;
  const std::size_t index_bytes = wide ? 4 : 2;
  in.align(index_bytes);
  auto get_index = [&] { return wide ? in.get<std::uint32_t>() : std::uint32_t{in.get<std::uint16_t>()}; };
  const std::size_t triangles = in.count(3 * index_bytes, "triangle");
  q.indices.resize(3 * triangles);
  std::uint64_t highest = 0;
  for (std::uint32_t& index : q.indices) {
    const std::uint32_t code = get_index();
    if (code > highest) in.fail(fmt::format("high-water-mark code {} above the mark {}", code, highest));
    index = static_cast<std::uint32_t>(highest - code);
    if (index >= n) in.fail(fmt::format("triangle index {} >= vertex count {}", index, n));
    if (code == 0) ++highest;
  }
  const char* names[4] = {"west edge", "south edge", "east edge", "north edge"};
  std::vector<std::uint32_t>* edges[4] = {&q.west, &q.south, &q.east, &q.north};
  for (int e = 0; e < 4; ++e) {
    edges[e]->resize(in.count(index_bytes, names[e]));
    for (std::uint32_t& index : *edges[e]) {
      index = get_index();
      if (index >= n) in.fail(fmt::format("{} index {} >= vertex count {}", names[e], index, n));
    }
  }
  while (in.remaining() > 0) {
    in.need(5, "truncated extension header");
    const auto id = in.get<std::uint8_t>();
    const std::uint32_t length = in.get<std::uint32_t>();
    in.need(length, "extension longer than the file");
    if (id == kOctNormalsId) {
      if (length != 2 * n) in.fail(fmt::format("oct-encoded normals extension of {} bytes for {} vertices", length, n));
      q.oct_normals.resize(length);
      for (std::uint8_t& b : q.oct_normals) b = in.get<std::uint8_t>();
    } else {
      in.skip(length);  // water mask, metadata or unknown: not ours to interpret
    }
  }
  return q;
}

IndexedMesh quantized_mesh_to_mesh(const QuantizedMesh& tile, const TileRectangle& rectangle) {
  IndexedMesh mesh;
  mesh.positions.reserve(tile.u.size());
  const double lo = tile.header.min_height, hi = tile.header.max_height;
  for (std::size_t k = 0; k < tile.u.size(); ++k) {
    mesh.positions.emplace_back(rectangle.west + tile.u[k] / kMax * (rectangle.east - rectangle.west),
                                rectangle.south + tile.v[k] / kMax * (rectangle.north - rectangle.south),
                                lo + tile.height[k] / kMax * (hi - lo));
  }
  mesh.indices.assign(tile.indices.begin(), tile.indices.end());
  return mesh;
}

void write_quantized_mesh(const IndexedMesh& mesh, const QuantizedMeshSettings& settings,
                          const std::filesystem::path& path) {
  write_file_atomically(path, encode_quantized_mesh(mesh, settings));
}

QuantizedMesh read_quantized_mesh(const std::filesystem::path& path) {
  const io_detail::FileBuffer file = io_detail::FileBuffer::read(path);
  return decode_quantized_mesh(file.bytes(), path.string());
}

}  // namespace meshlod
