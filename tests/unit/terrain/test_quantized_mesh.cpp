#include "meshlod/terrain/quantized_mesh.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>

#include "meshlod/core/error.hpp"
#include "meshlod/terrain/greedy_insertion.hpp"
#include "meshlod/terrain/terrain_error.hpp"
#include "terrain_test_support.hpp"

namespace meshlod {
namespace {

using Point = std::array<double, 3>;

// A greedy mesh of a random 65 x 49 field laid over `rect` (x from west to east, y from north to south).
IndexedMesh tile_mesh(const TileRectangle& rect, unsigned seed) {
  HeightField f = terrain_test::random_field(65, 49, seed, 2.0);
  f.geo = {.origin_x = rect.west, .origin_y = rect.north, .cell_x = (rect.east - rect.west) / 64.0,
           .cell_y = -(rect.north - rect.south) / 48.0};
  return greedy_insertion(f, {.max_error = 1.0}).mesh;
}

std::span<const std::byte> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::byte*>(s.data()), s.size()};
}

// Decoded triangles in (u, v) are counter-clockwise and each is the original triangle, corner by corner (or with
// two corners swapped), within half a quantization step.
void expect_round_trip(const IndexedMesh& original, const QuantizedMesh& q, const TileRectangle& rect) {
  const IndexedMesh decoded = quantized_mesh_to_mesh(q, rect);
  ASSERT_EQ(decoded.face_count(), original.face_count());
  ASSERT_EQ(decoded.vertex_count(), original.vertex_count());
  double zlo = INFINITY, zhi = -INFINITY;
  for (const Vec3& p : original.positions) {
    zlo = std::min(zlo, p.z());
    zhi = std::max(zhi, p.z());
  }
  const Vec3 step((rect.east - rect.west) / 32767.0, (rect.north - rect.south) / 32767.0, (zhi - zlo) / 32767.0);
  const Vec3 slack = 0.5 * step + Vec3::Constant(1e-9) + Vec3(0, 0, 1e-5 * std::max(1.0, std::abs(zhi)));
  auto close = [&](const Vec3& a, const Vec3& b) { return ((a - b).cwiseAbs().array() <= slack.array()).all(); };
  for (std::size_t t = 0; t < original.face_count(); ++t) {
    const auto o = original.triangle(t), d = decoded.triangle(t);
    const bool same = close(original.positions[o[0]], decoded.positions[d[0]]) &&
                      close(original.positions[o[1]], decoded.positions[d[1]]) &&
                      close(original.positions[o[2]], decoded.positions[d[2]]);
    const bool swapped = close(original.positions[o[0]], decoded.positions[d[0]]) &&
                         close(original.positions[o[1]], decoded.positions[d[2]]) &&
                         close(original.positions[o[2]], decoded.positions[d[1]]);
    ASSERT_TRUE(same || swapped) << "triangle " << t;
    const auto u = [&](int i) { return static_cast<double>(q.u[d[i]]); };
    const auto v = [&](int i) { return static_cast<double>(q.v[d[i]]); };
    EXPECT_GE((u(1) - u(0)) * (v(2) - v(0)) - (v(1) - v(0)) * (u(2) - u(0)), 0.0) << "triangle " << t;
  }
}

// The v (or u) values of the original vertices lying on x == at (or y == at), quantized, sorted.
std::vector<int> border_values(const IndexedMesh& mesh, const TileRectangle& r, bool vertical_edge, double at) {
  std::vector<int> out;
  for (const Vec3& p : mesh.positions) {
    if (vertical_edge && p.x() == at) out.push_back(static_cast<int>(std::lround((p.y() - r.south) / (r.north - r.south) * 32767)));
    if (!vertical_edge && p.y() == at) out.push_back(static_cast<int>(std::lround((p.x() - r.west) / (r.east - r.west) * 32767)));
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> edge_values(const QuantizedMesh& q, const std::vector<std::uint32_t>& edge, bool by_v) {
  std::vector<int> out;
  for (std::uint32_t k : edge) out.push_back(by_v ? q.v[k] : q.u[k]);
  return out;
}

TEST(QuantizedMesh, RoundTripWithinQuantizationAndEdgesAreExactlyTheBorder) {
  const TileRectangle rect{.west = 10.0, .south = 45.0, .east = 10.5, .north = 45.25, .is_geographic = true};
  const IndexedMesh mesh = tile_mesh(rect, 3);
  ASSERT_GT(mesh.face_count(), 100u);
  const QuantizedMesh q = decode_quantized_mesh(bytes_of(encode_quantized_mesh(mesh, {.rectangle = rect})));
  expect_round_trip(mesh, q, rect);
  // Sorted along their edge, and exactly the original vertices on each border (no more, no fewer).
  EXPECT_EQ(edge_values(q, q.west, true), border_values(mesh, rect, true, rect.west));
  EXPECT_EQ(edge_values(q, q.east, true), border_values(mesh, rect, true, rect.east));
  EXPECT_EQ(edge_values(q, q.south, false), border_values(mesh, rect, false, rect.south));
  EXPECT_EQ(edge_values(q, q.north, false), border_values(mesh, rect, false, rect.north));
  for (std::uint32_t k : q.west) EXPECT_EQ(q.u[k], 0);
  for (std::uint32_t k : q.north) EXPECT_EQ(q.v[k], 32767);
  EXPECT_TRUE(q.oct_normals.empty());
}

TEST(QuantizedMesh, HeaderSphereHoldsEveryVertexAndTheOcclusionPointIsSeenWheneverAVertexIs) {
  const TileRectangle rect{.west = -122.5, .south = 37.5, .east = -122.0, .north = 38.0, .is_geographic = true};
  IndexedMesh mesh = tile_mesh(rect, 5);
  for (Vec3& p : mesh.positions) p.z() *= 40.0;  // up to ~4 km of relief
  const QuantizedMesh q = decode_quantized_mesh(bytes_of(encode_quantized_mesh(mesh, {.rectangle = rect})));
  const QuantizedMeshHeader& h = q.header;
  std::vector<Point> ecef;
  for (const Vec3& p : mesh.positions) ecef.push_back(wgs84_to_ecef(p.x(), p.y(), p.z()));
  for (const Point& p : ecef) {
    const double d = std::hypot(p[0] - h.sphere_center[0], p[1] - h.sphere_center[1], p[2] - h.sphere_center[2]);
    EXPECT_LE(d, h.sphere_radius * (1 + 1e-12));
  }
  double zlo = INFINITY, zhi = -INFINITY;
  for (const Vec3& p : mesh.positions) {
    zlo = std::min(zlo, p.z());
    zhi = std::max(zhi, p.z());
  }
  EXPECT_LE(h.min_height, zlo);
  EXPECT_GE(h.max_height, zhi);
  const Point c = wgs84_to_ecef(-122.25, 37.75, 0.5 * (zlo + zhi));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(h.center[i], c[i], 1e-3 * (1 + std::abs(c[i])) );

  // Horizon culling in the ellipsoid-scaled frame (WGS84 -> unit sphere), written here independently: from camera
  // C outside the unit sphere, point P is hidden iff it lies beyond the tangent plane and inside the tangent cone.
  const Point radii{6378137.0, 6378137.0, 6356752.3142451793};
  auto scaled = [&](const Point& p) { return Point{p[0] / radii[0], p[1] / radii[1], p[2] / radii[2]}; };
  auto visible = [](const Point& cam, const Point& p) {
    const Point vt{p[0] - cam[0], p[1] - cam[1], p[2] - cam[2]};
    const double vhmag2 = cam[0] * cam[0] + cam[1] * cam[1] + cam[2] * cam[2] - 1.0;
    const double vt_dot_vc = -(vt[0] * cam[0] + vt[1] * cam[1] + vt[2] * cam[2]);
    const double vt2 = vt[0] * vt[0] + vt[1] * vt[1] + vt[2] * vt[2];
    return !(vt_dot_vc > vhmag2 && vt_dot_vc * vt_dot_vc / vt2 > vhmag2);
  };
  const Point hop = h.horizon_occlusion_point;
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> alt(1.0001, 1.5);
  int cameras_seeing_some_vertex = 0, cameras_seeing_none = 0;
  for (int k = 0; k < 4000; ++k) {
    // Cameras spread around the tile's side of the globe, at 600 m to 3000 km altitude.
    Point dir = scaled(c);
    for (double& x : dir) x += 0.6 * g(rng);
    const double len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    const double a = alt(rng);
    const Point cam{dir[0] / len * a, dir[1] / len * a, dir[2] / len * a};
    bool any = false;
    for (const Point& p : ecef) any = any || visible(cam, scaled(p));
    ++(any ? cameras_seeing_some_vertex : cameras_seeing_none);
    if (any) {
      ASSERT_TRUE(visible(cam, hop)) << "a vertex is visible, the occlusion point is not (camera " << k << ")";
    }
  }
  EXPECT_GT(cameras_seeing_some_vertex, 100);
  EXPECT_GT(cameras_seeing_none, 100);  // the check is not vacuous: some cameras do cull the tile
}

// Cesium's octDecodeInRange(x, y, 255), written here from the paper.
Point oct_decode(std::uint8_t bx, std::uint8_t by) {
  double x = bx / 255.0 * 2.0 - 1.0, y = by / 255.0 * 2.0 - 1.0;
  const double z = 1.0 - (std::abs(x) + std::abs(y));
  if (z < 0.0) {
    const double ox = x;
    x = (1.0 - std::abs(y)) * (ox < 0 ? -1.0 : 1.0);
    y = (1.0 - std::abs(ox)) * (y < 0 ? -1.0 : 1.0);
  }
  const double len = std::sqrt(x * x + y * y + z * z);
  return {x / len, y / len, z / len};
}

TEST(QuantizedMesh, OctNormalsOfAFlatTileAreUp) {
  // Projected frame: a flat tile's normals are +z.
  const TileRectangle plane{.west = 0, .south = 0, .east = 64, .north = 48, .is_geographic = false};
  IndexedMesh mesh = tile_mesh(plane, 7);
  for (Vec3& p : mesh.positions) p.z() = 100.0;
  const QuantizedMesh q =
      decode_quantized_mesh(bytes_of(encode_quantized_mesh(mesh, {.rectangle = plane, .vertex_normals = true})));
  ASSERT_EQ(q.oct_normals.size(), 2 * q.u.size());
  for (std::size_t k = 0; k < q.u.size(); ++k) {
    const Point n = oct_decode(q.oct_normals[2 * k], q.oct_normals[2 * k + 1]);
    EXPECT_GT(n[2], 0.9999) << k;
  }
  EXPECT_EQ(q.header.horizon_occlusion_point, q.header.sphere_center);  // documented for projected tiles

  // Geographic frame: a tile at constant height has normals along the ellipsoid's up (within oct precision).
  const TileRectangle geo{.west = 30.0, .south = -20.0, .east = 30.1, .north = -19.9, .is_geographic = true};
  IndexedMesh gm = tile_mesh(geo, 8);
  for (Vec3& p : gm.positions) p.z() = 0.0;
  const QuantizedMesh gq = decode_quantized_mesh(bytes_of(encode_quantized_mesh(gm, {.rectangle = geo, .vertex_normals = true})));
  const IndexedMesh decoded = quantized_mesh_to_mesh(gq, geo);
  for (std::size_t k = 0; k < gq.u.size(); ++k) {
    const double lon = decoded.positions[k].x() * std::numbers::pi / 180, lat = decoded.positions[k].y() * std::numbers::pi / 180;
    const Point up{std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
    const Point n = oct_decode(gq.oct_normals[2 * k], gq.oct_normals[2 * k + 1]);
    EXPECT_GT(n[0] * up[0] + n[1] * up[1] + n[2] * up[2], std::cos(2.0 * std::numbers::pi / 180)) << k;
  }
}

TEST(QuantizedMesh, MoreThan65536VerticesUse32BitIndices) {
  // A 300 x 300 grid mesh: 90,000 vertices.
  const int n = 300;
  IndexedMesh mesh;
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) mesh.positions.emplace_back(x, y, std::sin(0.1 * x) * std::cos(0.07 * y) * 50);
  }
  for (int y = 0; y + 1 < n; ++y) {
    for (int x = 0; x + 1 < n; ++x) {
      const Index a = y * n + x;
      mesh.add_triangle(a, a + 1, a + n + 1);
      mesh.add_triangle(a, a + n + 1, a + n);
    }
  }
  const TileRectangle rect{.west = 0, .south = 0, .east = n - 1, .north = n - 1, .is_geographic = false};
  const std::string bytes = encode_quantized_mesh(mesh, {.rectangle = rect});
  const std::size_t nv = mesh.vertex_count(), nt = mesh.face_count(), border = 4 * n;
  std::size_t expected = 88 + 4 + 6 * nv;
  expected += (4 - expected % 4) % 4;
  expected += 4 + 12 * nt + 4 * 4 + 4 * border;
  EXPECT_EQ(bytes.size(), expected);
  const QuantizedMesh q = decode_quantized_mesh(bytes_of(bytes));
  expect_round_trip(mesh, q, rect);
  EXPECT_EQ(q.west.size(), static_cast<std::size_t>(n));
}

TEST(QuantizedMesh, TruncatedAndCorruptTilesGiveIoErrorsNotCrashes) {
  const TileRectangle rect{.west = 0, .south = 0, .east = 1, .north = 1, .is_geographic = true};
  const IndexedMesh mesh = tile_mesh(rect, 9);
  const std::string good = encode_quantized_mesh(mesh, {.rectangle = rect, .vertex_normals = true});
  const std::size_t without_extension = good.size() - 5 - 2 * mesh.vertex_count();
  for (std::size_t len = 0; len < good.size(); ++len) {
    const std::string cut = good.substr(0, len);
    if (len == without_extension) {
      EXPECT_TRUE(decode_quantized_mesh(bytes_of(cut)).oct_normals.empty());  // a valid tile without the extension
      continue;
    }
    EXPECT_THROW((void)decode_quantized_mesh(bytes_of(cut), "cut.terrain"), IoError) << "length " << len;
  }
  auto with = [&](std::size_t offset, auto value) {
    std::string s = good;
    std::memcpy(s.data() + offset, &value, sizeof(value));
    return s;
  };
  const std::size_t nv = mesh.vertex_count();
  std::size_t index_start = 88 + 4 + 6 * nv;
  index_start += index_start % 2;
  EXPECT_THROW((void)decode_quantized_mesh(bytes_of(with(88, std::uint32_t{0x7fffffff}))), IoError);  // vertex count
  EXPECT_THROW((void)decode_quantized_mesh(bytes_of(with(index_start, std::uint32_t{0xffffff}))), IoError);  // triangles
  EXPECT_THROW((void)decode_quantized_mesh(bytes_of(with(index_start + 4, std::uint16_t{5}))), IoError);  // code > mark
  EXPECT_THROW((void)decode_quantized_mesh(bytes_of(with(92, std::uint16_t{1}))), IoError);  // first u = -1
  EXPECT_THROW((void)decode_quantized_mesh(bytes_of(with(24, 1e30f))), IoError);  // min height above max
  try {
    (void)decode_quantized_mesh(bytes_of(good.substr(0, 50)), "short.terrain");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("short.terrain"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("header"), std::string::npos) << e.what();
  }
  // Random byte flips: a decoded tile or an IoError, never anything else.
  std::mt19937 rng(1);
  for (int k = 0; k < 300; ++k) {
    std::string s = good;
    for (int j = 0; j < 3; ++j) s[rng() % s.size()] = static_cast<char>(rng());
    try {
      const QuantizedMesh q = decode_quantized_mesh(bytes_of(s));
      for (std::uint32_t i : q.indices) ASSERT_LT(i, q.u.size());
    } catch (const IoError&) {
    }
  }
}

TEST(QuantizedMesh, RealDemTileRoundTripsAndStaysNearItsBound) {
  const auto dem = terrain_test::jacksboro_dem();
  if (!dem) GTEST_SKIP() << "MESHLOD_DATA_CACHE/terrain/jacksboro_fault_dem.asc not found (scripts/fetch-data.sh)";
  const GreedyResult r = greedy_insertion(*dem, {.max_error = 20.0});
  EXPECT_LE(measure_terrain_error(r.mesh, *dem).max_error, 20.0 + 1e-9);
  const TileRectangle rect = raster_rectangle(*dem);
  EXPECT_TRUE(rect.is_geographic);
  const QuantizedMesh q = decode_quantized_mesh(bytes_of(encode_quantized_mesh(r.mesh, {.rectangle = rect})));
  expect_round_trip(r.mesh, q, rect);
  // Quantization moves a vertex by at most half a step of 1/32767 of the extent (0.006 sample here) and its height
  // by half of 840 m / 32767; on slopes of up to 89 m per sample that is about 0.6 m a vertex, so the tile may
  // exceed the mesh's bound by about twice that (measured with `meshlod terrain ... .terrain`: 20.17 m).
  EXPECT_LE(measure_terrain_error(quantized_mesh_to_mesh(q, rect), *dem).max_error, 20.0 + 2 * 0.0062 * 89 + 0.013);
}

TEST(QuantizedMesh, RejectsVerticesOutsideTheRectangle) {
  const TileRectangle rect{.west = 0, .south = 0, .east = 10, .north = 10};
  IndexedMesh mesh;
  mesh.positions = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(5, 11, 0)};
  mesh.add_triangle(0, 1, 2);
  EXPECT_THROW((void)encode_quantized_mesh(mesh, {.rectangle = rect}), InvalidInput);
  EXPECT_THROW((void)encode_quantized_mesh(mesh, {.rectangle = {.west = 1, .south = 0, .east = 1, .north = 1}}), InvalidInput);
}

}  // namespace
}  // namespace meshlod
