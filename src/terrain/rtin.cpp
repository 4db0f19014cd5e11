// RTIN with exact per-triangle errors. The bintree is martini's (github.com/mapbox/martini, ISC): two roots on the
// main diagonal, each triangle split at its hypotenuse midpoint; the build walks it level by level from the finest,
// by midpoint (no per-triangle path decoding).
#include "meshlod/terrain/rtin.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "core/detail/populated_reserve.hpp"
#include "terrain/detail/triangle_raster.hpp"

namespace meshlod {
namespace {

bool is_power_of_two(std::size_t n) { return n != 0 && (n & (n - 1)) == 0; }

// The per-sample arrays on populated pages: first touches of fresh pages were most of a 513² build on this VM.
template <typename T>
void assign_populated(std::vector<T>& v, std::size_t n, const T& value) {
  detail::reserve_populated(v, n);
  v.assign(n, value);
}

}  // namespace

RtinModel::RtinModel(const HeightField& field) : RtinModel(field, RtinBorderErrors{}) {}

RtinModel::RtinModel(const HeightField& field, const RtinBorderErrors& floors)
    : RtinModel(field, floors, std::optional<double>()) {}

RtinModel::RtinModel(const HeightField& field, const RtinBorderErrors& floors, double tolerance)
    : RtinModel(field, floors, std::optional<double>(tolerance)) {}

RtinModel::RtinModel(const HeightField& field, const RtinBorderErrors& floors, std::optional<double> tolerance)
    : field_(&field), size_(field.width()), tolerance_(tolerance) {
  if (tolerance && !(*tolerance >= 0.0)) throw InvalidInput("RtinModel: the tolerance must be >= 0");
  if (field.width() != field.height() || field.width() < 3 || !is_power_of_two(field.width() - 1)) {
    throw InvalidInput(fmt::format("RTIN needs a square (2^k + 1)^2 grid, this one is {} x {} (use the delaunay "
                                   "method, or back-fill the grid)",
                                   field.width(), field.height()));
  }
  const std::int64_t n = static_cast<std::int64_t>(size_);
  const std::int64_t tile = n - 1;
  assign_populated(errors_, size_ * size_, 0.0);
  // For one tolerance, upper bounds of the triangles' errors per midpoint (both triangles of its diamond).
  std::vector<double> upper;
  if (tolerance) assign_populated(upper, size_ * size_, 0.0);
  // The floors go in first: the build takes the max with what is there, and propagates it towards the root.
  for (int side = 0; side < 4; ++side) {
    const std::vector<double>& line = floors.lines[static_cast<std::size_t>(side)];
    if (line.empty()) continue;
    if (line.size() != size_) throw InvalidInput("RtinModel: a border line must hold one value per sample");
    for (std::size_t i = 0; i < size_; ++i) {
      double& e = errors_[border_offset(side, i)];
      e = std::max(e, line[i]);
    }
  }
  const double* h = field.heights().data();
  const std::uint8_t* valid = field.is_complete() ? nullptr : field.valid_mask().data();
  auto height = [&](std::int64_t x, std::int64_t y) { return static_cast<double>(h[y * n + x]); };
  auto is_valid = [&](std::int64_t x, std::int64_t y) { return valid == nullptr || valid[y * n + x] != 0; };
  // A triangle holding a no-data sample gets an infinite error: it is split down to the finest level, where
  // extract() drops the triangles with a no-data corner, so the mesh has holes exactly at the no-data samples.
  constexpr double kNoData = std::numeric_limits<double>::infinity();
  // Error at the midpoint of segment p-q (the plane of any triangle with that edge is the edge's average there).
  auto mid_error = [&](std::int64_t px, std::int64_t py, std::int64_t qx, std::int64_t qy) {
    const std::int64_t mx = (px + qx) / 2, my = (py + qy) / 2;
    if (!is_valid(mx, my) || !is_valid(px, py) || !is_valid(qx, qy)) return kNoData;
    return std::abs(height(mx, my) - 0.5 * (height(px, py) + height(qx, qy)));
  };

  // Triangle (a, b, c): hypotenuse a-b with midpoint m, right angle at c. `finest`: legs are unit diagonals (a, b, c
  // and m are its only samples, and its children cannot split); `small`: legs of length 2 along the axes.
  auto visit = [&](std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by, std::int64_t cx,
                   std::int64_t cy, bool finest, bool small) {
    const std::int64_t mx = (ax + bx) >> 1, my = (ay + by) >> 1;
    const std::size_t m = static_cast<std::size_t>(my * n + mx);
    // Children (c, a, m) and (b, c, m) have their hypotenuse midpoints at (a + c) / 2 and (b + c) / 2.
    const std::size_t c1 = static_cast<std::size_t>(((ay + cy) >> 1) * n + ((ax + cx) >> 1));
    const std::size_t c2 = static_cast<std::size_t>(((by + cy) >> 1) * n + ((bx + cx) >> 1));
    const double children = finest ? 0.0 : std::max(errors_[c1], errors_[c2]);
    double exact;  // E(T), or for one tolerance an upper bound of it where that decides the same
    if (finest) {
      exact = is_valid(cx, cy) ? mid_error(ax, ay, bx, by) : kNoData;
    } else if (small) {  // samples: the vertices and the three edge midpoints
      exact = std::max({mid_error(ax, ay, bx, by), mid_error(ax, ay, cx, cy), mid_error(bx, by, cx, cy)});
    } else if (!tolerance) {
      exact = scan_error(ax, ay, bx, by, cx, cy);
    } else {
      // Within child C, |h - plane(T)| <= |h - plane(C)| + |plane(C) - plane(T)|, and plane(C) - plane(T) is linear
      // on C and 0 at its corners but m, where it is m's own error d: so E(T) <= max(E(children)) + d, and
      // E(T) >= d since m lies in T. The exact scan is needed only when neither bound nor a split already forced
      // by the partner or the children settles whether E(T) exceeds the tolerance.
      const double d = mid_error(ax, ay, bx, by);
      const double bound = std::max(upper[c1], upper[c2]) + d;
      if (std::max(errors_[m], children) > *tolerance || d > *tolerance) {
        exact = d;  // the split is decided; d is what is known of E(T)
        upper[m] = std::max(upper[m], bound);
      } else {
        exact = bound <= *tolerance ? bound : scan_error(ax, ay, bx, by, cx, cy);
        upper[m] = std::max(upper[m], exact);
      }
    }
    if (tolerance && (finest || small)) upper[m] = std::max(upper[m], exact);
    errors_[m] = std::max({errors_[m], exact, children});
  };
  // Level by level from the finest, each midpoint with its diamond's one or two triangles. At half-size `half`:
  // axis midpoints (hypotenuse of length 2 half along a row or column, right angles half above and below, or left
  // and right), then the centres of the squares of side 2 half (hypotenuse a diagonal of the square: the main one
  // where the square's column + row index is even, as in martini's bintree from the main diagonal; right angles at
  // the other two corners).
  for (std::int64_t half = 1; half < tile; half *= 2) {
    const bool finest = half == 1;
    for (std::int64_t y = 0; y <= tile; y += 2 * half) {
      for (std::int64_t x = half; x < tile; x += 2 * half) {
        if (y >= half) visit(x - half, y, x + half, y, x, y - half, finest, false);
        if (y + half <= tile) visit(x - half, y, x + half, y, x, y + half, finest, false);
      }
    }
    for (std::int64_t y = half; y < tile; y += 2 * half) {
      for (std::int64_t x = 0; x <= tile; x += 2 * half) {
        if (x >= half) visit(x, y - half, x, y + half, x - half, y, finest, false);
        if (x + half <= tile) visit(x, y - half, x, y + half, x + half, y, finest, false);
      }
    }
    for (std::int64_t y = half; y < tile; y += 2 * half) {
      for (std::int64_t x = half; x < tile; x += 2 * half) {
        if ((((x - half) / (2 * half) + (y - half) / (2 * half)) & 1) == 0) {
          visit(x - half, y - half, x + half, y + half, x + half, y - half, false, finest);
          visit(x - half, y - half, x + half, y + half, x - half, y + half, false, finest);
        } else {
          visit(x + half, y - half, x - half, y + half, x - half, y - half, false, finest);
          visit(x + half, y - half, x - half, y + half, x + half, y + half, false, finest);
        }
      }
    }
  }
}

double RtinModel::scan_error(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by, std::int64_t cx,
                             std::int64_t cy) const {
  const HeightField& field = *field_;
  const auto n = static_cast<std::int64_t>(size_);
  const double* h = field.heights().data();
  const terrain_detail::TriangleScan scan = terrain_detail::scan_triangle(
      h, field.is_complete() ? nullptr : field.valid_mask().data(), n, ax, ay, h[ay * n + ax], bx, by, h[by * n + bx],
      cx, cy, h[cy * n + cx]);
  return scan.has_invalid ? std::numeric_limits<double>::infinity() : scan.error;
}

std::size_t RtinModel::border_offset(int side, std::size_t i) const {
  switch (side) {
    case RtinBorderErrors::north: return i;
    case RtinBorderErrors::south: return (size_ - 1) * size_ + i;
    case RtinBorderErrors::west: return i * size_;
    default: return i * size_ + size_ - 1;
  }
}

RtinBorderErrors RtinModel::border_errors() const {
  RtinBorderErrors result;
  for (int side = 0; side < 4; ++side) {
    auto& line = result.lines[static_cast<std::size_t>(side)];
    line.resize(size_);
    for (std::size_t i = 0; i < size_; ++i) line[i] = errors_[border_offset(side, i)];
  }
  return result;
}

namespace {

template <typename Emit>
void traverse(const std::vector<double>& errors, std::int64_t n, double max_error, std::int64_t ax, std::int64_t ay,
              std::int64_t bx, std::int64_t by, std::int64_t cx, std::int64_t cy, Emit& emit) {
  const std::int64_t mx = (ax + bx) >> 1, my = (ay + by) >> 1;
  if (std::abs(ax - cx) + std::abs(ay - cy) > 1 && errors[my * n + mx] > max_error) {
    traverse(errors, n, max_error, cx, cy, ax, ay, mx, my, emit);
    traverse(errors, n, max_error, bx, by, cx, cy, mx, my, emit);
  } else {
    emit(ax, ay, bx, by, cx, cy);
  }
}

}  // namespace

void RtinModel::check_tolerance(double max_error) const {
  if (tolerance_ && max_error != *tolerance_) {
    throw InvalidInput(fmt::format("RtinModel: built for the tolerance {}, asked for {}", *tolerance_, max_error));
  }
}

std::size_t RtinModel::count_faces(double max_error) const {
  check_tolerance(max_error);
  std::size_t faces = 0;
  auto emit = [&](std::int64_t, std::int64_t, std::int64_t, std::int64_t, std::int64_t, std::int64_t) { ++faces; };
  const auto n = static_cast<std::int64_t>(size_), t = n - 1;
  traverse(errors_, n, max_error, 0, 0, t, t, t, 0, emit);
  traverse(errors_, n, max_error, t, t, 0, 0, 0, t, emit);
  return faces;
}

IndexedMesh RtinModel::extract(double max_error, double* bound) const {
  check_tolerance(max_error);
  IndexedMesh mesh;
  const auto n = static_cast<std::int64_t>(size_), t = n - 1;
  const HeightField& field = *field_;
  std::vector<Index> vertex_of;
  assign_populated(vertex_of, size_ * size_, kInvalidIndex);
  // Sized once (a counting pass costs less than growing, which copies and faults in every page twice): a
  // triangulation of a planar region usually has at most faces + 2 vertices (no-data holes can add a few).
  const std::size_t faces = count_faces(max_error);
  mesh.indices.reserve(3 * faces);
  mesh.positions.reserve(std::min(faces + 2, size_ * size_));
  const bool flip = field.geo.cell_x * field.geo.cell_y < 0;
  double worst = 0.0;
  auto vertex = [&](std::int64_t x, std::int64_t y) {
    Index& v = vertex_of[static_cast<std::size_t>(y * n + x)];
    if (v == kInvalidIndex) {
      v = static_cast<Index>(mesh.positions.size());
      mesh.positions.emplace_back(field.geo.x(static_cast<double>(x)), field.geo.y(static_cast<double>(y)),
                                  static_cast<double>(field.at(static_cast<std::size_t>(x), static_cast<std::size_t>(y))));
    }
    return v;
  };
  auto emit = [&](std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by, std::int64_t cx,
                  std::int64_t cy) {
    if (!field.is_complete() && (!field.is_valid(static_cast<std::size_t>(ax), static_cast<std::size_t>(ay)) ||
                                 !field.is_valid(static_cast<std::size_t>(bx), static_cast<std::size_t>(by)) ||
                                 !field.is_valid(static_cast<std::size_t>(cx), static_cast<std::size_t>(cy)))) {
      return;
    }
    if (std::abs(ax - cx) + std::abs(ay - cy) > 1) {
      worst = std::max(worst, errors_[((ay + by) >> 1) * n + ((ax + bx) >> 1)]);
    }
    const bool ccw_grid = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax) > 0;
    const Index a = vertex(ax, ay), b = vertex(bx, by), c = vertex(cx, cy);
    if (ccw_grid != flip) {
      mesh.add_triangle(a, b, c);
    } else {
      mesh.add_triangle(a, c, b);
    }
  };
  traverse(errors_, n, max_error, 0, 0, t, t, t, 0, emit);
  traverse(errors_, n, max_error, t, t, 0, 0, 0, t, emit);
  if (bound) *bound = worst;
  return mesh;
}

RtinResult rtin_triangulate(const HeightField& field, const RtinSettings& settings) {
  if (!(settings.max_error >= 0.0)) throw InvalidInput("rtin_triangulate: max_error must be >= 0");
  const auto start = std::chrono::steady_clock::now();
  RtinResult result;
  const RtinModel model(field, RtinBorderErrors{}, settings.max_error);
  result.mesh = model.extract(settings.max_error, &result.error_bound);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace meshlod
