#pragma once

// Exact rasterisation of a triangle with integer grid vertices: the samples (x, y) inside or on the triangle,
// row by row, with the span ends computed by exact integer floor/ceil division (no epsilon). Used by the
// builders (greedy insertion, RTIN); the verifier (terrain_error.cpp) deliberately uses its own, different code.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "terrain/detail/row_error.hpp"

namespace meshlod::terrain_detail {

inline std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  // Fast paths for the axis-aligned and 45-degree edges of RTIN triangles (b is positive here).
  if (b == 1) return a;
  if (a == 0) return 0;
  if (a == b) return 1;
  if (a == -b) return -1;
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

/// The largest |h - plane| over the valid samples of a triangle and where it is. Vertices are integer grid
/// points; heights come from a row-major array of `stride` columns.
struct TriangleScan {
  double error = 0.0;
  std::int64_t x = -1, y = -1;  ///< sample of the largest error (-1: none above 0)
  /// With a mask: the triangle holds a no-data sample (inside, on an edge or at a corner), and then a valid
  /// sample that is not a corner, preferably one beside a no-data sample in its row (-1: none). Splitting at it
  /// shrinks the no-data part of the triangulation towards the no-data cells themselves.
  bool has_invalid = false;
  std::int64_t split_x = -1, split_y = -1;
};

/// The outer frame of a grid (columns 0 and xmax, rows 0 and ymax), for scans that must leave it out: a tile of a
/// tiled triangulation fixes its frame's vertices beforehand, so its samples are neither errors nor candidates.
struct ScanFrame {
  std::int64_t xmax = 0, ymax = 0;
};

/// The rows of a triangle with integer grid vertices, top to bottom, and the plane through its corners. Each row's
/// span of samples inside or on the triangle comes from exact integer arithmetic; the plane at (x, y) is
/// base(y) + x * dzdx(), the expression every scan of the builders evaluates (so they agree to the bit).
class TriangleRows {
 public:
  /// Vertices in either orientation (they are stored counter-clockwise in (x, y)).
  TriangleRows(std::int64_t x0, std::int64_t y0, double z0, std::int64_t x1, std::int64_t y1, double z1,
               std::int64_t x2, std::int64_t y2, double z2) {
    std::int64_t area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
    if (area < 0) {  // make it counter-clockwise in (x, y)
      std::swap(x1, x2);
      std::swap(y1, y2);
      std::swap(z1, z2);
      area = -area;
    }
    xs_[0] = x0, xs_[1] = x1, xs_[2] = x2;
    ys_[0] = y0, ys_[1] = y1, ys_[2] = y2;
    z0_ = z0;
    degenerate_ = area == 0;
    if (degenerate_) return;
    slopes(x0, y0, z0, x1, y1, z1, x2, y2, z2, area, dzdx_, dzdy_);
    ymin_ = std::min({y0, y1, y2}), ymax_ = std::max({y0, y1, y2});
    xmin_ = std::min({x0, x1, x2}), xmax_ = std::max({x0, x1, x2});
    // Inside edge a->b: (bx - ax) * (y - ay) - (by - ay) * (x - ax) >= 0, i.e. dy * (x - ax) <= dx * (y - ay).
    // With rhs = dx * (y - ay) and D = |dy| > 0 the bound is x <= ax + floor(rhs / D) when dy > 0 and
    // x >= ax - floor(rhs / D) when dy < 0 (ceil(-t) = -floor(t)). f = floor(rhs / D) is stepped from row to row
    // like Bresenham's line (quotient and remainder), so no division happens inside the row loop.
    for (int i = 0; i < 3; ++i) {
      const std::int64_t ax = xs_[i], ay = ys_[i], bx = xs_[(i + 1) % 3], by = ys_[(i + 1) % 3];
      const std::int64_t dx = bx - ax, dy = by - ay;
      Edge& e = edges_[i];
      e.ax = ax;
      if (dy == 0) {
        e.side = 0;
        e.d = 1;
        e.r = e.step_r = 0;
        // The condition is rhs >= 0, checked per row below.
        e.step_f = dx;
        e.f = dx * (ymin_ - ay);
        continue;
      }
      e.side = dy > 0 ? 1 : -1;
      e.d = dy > 0 ? dy : -dy;
      const std::int64_t rhs = dx * (ymin_ - ay);
      if (dx == 0 || dx == e.d || dx == -e.d) {
        e.f = dx == 0 ? 0 : (dx > 0 ? ymin_ - ay : ay - ymin_);  // rhs / D exactly
      } else {
        e.f = floor_div(rhs, e.d);
      }
      e.r = rhs - e.f * e.d;
      e.step_f = floor_div(dx, e.d);
      e.step_r = dx - e.step_f * e.d;
    }
  }

  /// The plane z = z0 + (x - x0) * dzdx + (y - y0) * dzdy through three vertices, counter-clockwise with twice
  /// the area `area` > 0 (Cramer's rule). Every builder's plane comes from here, so they agree to the bit.
  static void slopes(std::int64_t x0, std::int64_t y0, double z0, std::int64_t x1, std::int64_t y1, double z1,
                     std::int64_t x2, std::int64_t y2, double z2, std::int64_t area, double& dzdx, double& dzdy) {
    const double inv = 1.0 / static_cast<double>(area);
    const double e1x = static_cast<double>(x1 - x0), e1y = static_cast<double>(y1 - y0), e1z = z1 - z0;
    const double e2x = static_cast<double>(x2 - x0), e2y = static_cast<double>(y2 - y0), e2z = z2 - z0;
    dzdx = (e1z * e2y - e2z * e1y) * inv;
    dzdy = (e2z * e1x - e1z * e2x) * inv;
  }

  /// Zero area: no rows.
  [[nodiscard]] bool degenerate() const { return degenerate_; }
  [[nodiscard]] std::int64_t ymin() const { return ymin_; }
  [[nodiscard]] std::int64_t ymax() const { return ymax_; }
  [[nodiscard]] std::int64_t xmin() const { return xmin_; }
  [[nodiscard]] std::int64_t xmax() const { return xmax_; }
  /// Corner i (0..2) of the counter-clockwise triangle.
  [[nodiscard]] std::int64_t corner_x(int i) const { return xs_[i]; }
  [[nodiscard]] std::int64_t corner_y(int i) const { return ys_[i]; }
  [[nodiscard]] bool is_corner(std::int64_t x, std::int64_t y) const {
    return (x == xs_[0] && y == ys_[0]) || (x == xs_[1] && y == ys_[1]) || (x == xs_[2] && y == ys_[2]);
  }
  [[nodiscard]] double dzdx() const { return dzdx_; }
  [[nodiscard]] double dzdy() const { return dzdy_; }
  [[nodiscard]] double z0() const { return z0_; }
  /// The plane at (x, y) is base(y) + x * dzdx().
  [[nodiscard]] double base(std::int64_t y) const { return plane_base(z0_, y - ys_[0], xs_[0], dzdx_, dzdy_); }
  /// base() from the corner 0's (x0, z0), the row's offset from y0 and the plane's slopes.
  [[nodiscard]] static double plane_base(double z0, std::int64_t dy, std::int64_t x0, double dzdx, double dzdy) {
    return z0 + static_cast<double>(dy) * dzdy - static_cast<double>(x0) * dzdx;
  }

  /// The span lo..hi of the next row (ymin() first, one call per row up to ymax()); lo > hi when it is empty.
  void next_span(std::int64_t& lo, std::int64_t& hi) {
    lo = xmin_, hi = xmax_;
    for (Edge& e : edges_) {
      if (e.side == 0) {
        if (e.f < 0) lo = hi + 1;
        e.f += e.step_f;
        continue;
      }
      if (e.side > 0) {
        hi = std::min(hi, e.ax + e.f);
      } else {
        lo = std::max(lo, e.ax - e.f);
      }
      // The carry without a branch: it follows the edge's slope, which the branch predictor cannot.
      e.r += e.step_r;
      const std::int64_t carry = e.r >= e.d ? 1 : 0;
      e.f += e.step_f + carry;
      e.r -= carry * e.d;
    }
  }

 private:
  struct Edge {
    std::int64_t ax = 0, d = 1, f = 0, r = 0, step_f = 0, step_r = 0;
    int side = 0;  // +1: upper bound on x, -1: lower bound, 0: horizontal edge (f holds rhs itself)
  };
  std::int64_t xs_[3] = {}, ys_[3] = {};
  double z0_ = 0.0, dzdx_ = 0.0, dzdy_ = 0.0;
  std::int64_t ymin_ = 0, ymax_ = -1, xmin_ = 0, xmax_ = -1;
  bool degenerate_ = true;
  Edge edges_[3];
};

/// The first column of lo..hi whose sample_error() is `error` (hi if none is).
template <typename Height>
std::int64_t locate_error(const Height* row, std::int64_t lo, std::int64_t hi, double base, double dzdx, double error) {
  std::int64_t x = lo;
  while (x < hi && sample_error(row[x], base, x, dzdx) != error) ++x;
  return x;
}

/// A vertex can only win through rounding (the plane passes through it): no candidate then.
inline void clear_if_corner(const TriangleRows& rows, TriangleScan& scan) {
  for (int i = 0; i < 3; ++i) {
    if (scan.x == rows.corner_x(i) && scan.y == rows.corner_y(i)) {
      scan.error = 0.0;
      scan.x = scan.y = -1;
    }
  }
}

/// Scans triangle (x0,y0,z0), (x1,y1,z1), (x2,y2,z2) in either orientation. `valid` is null (all valid) or one
/// byte per sample. Degenerate (zero-area) triangles scan nothing. With `give_up_above`, the scan stops after the
/// first row whose error exceeds it (for callers that only ask "within a tolerance?"): error is then above it but
/// not necessarily the maximum, and the sample is not located. With `skip_frame`, samples on that frame are not
/// scanned (neither error, candidate nor no-data). Of several samples with the largest error, the first in
/// row-major order is reported.
template <typename Height>
TriangleScan scan_triangle(const Height* heights, const std::uint8_t* valid, std::int64_t stride, std::int64_t x0,
                           std::int64_t y0, double z0, std::int64_t x1, std::int64_t y1, double z1, std::int64_t x2,
                           std::int64_t y2, double z2,
                           double give_up_above = std::numeric_limits<double>::infinity(),
                           const ScanFrame* skip_frame = nullptr) {
  TriangleScan best;
  TriangleRows rows(x0, y0, z0, x1, y1, z1, x2, y2, z2);
  if (rows.degenerate()) return best;
  // The plane's terms as locals: the row loop then keeps them in registers.
  const double dzdx = rows.dzdx(), dzdy = rows.dzdy(), z0c = rows.z0();
  const std::int64_t x0c = rows.corner_x(0), y0c = rows.corner_y(0);
  bool boundary_split = false;
  std::int64_t best_lo = 0, best_hi = 0;  // span and plane offset of the row holding the worst sample
  double best_base = 0.0;
  for (std::int64_t y = rows.ymin(); y <= rows.ymax(); ++y) {
    std::int64_t lo = 0, hi = 0;
    rows.next_span(lo, hi);
    if (skip_frame != nullptr) {
      if (y == 0 || y == skip_frame->ymax) continue;
      lo = std::max<std::int64_t>(lo, 1);
      hi = std::min(hi, skip_frame->xmax - 1);
    }
    if (lo > hi) continue;
    const Height* row = heights + y * stride;
    const double base = TriangleRows::plane_base(z0c, y - y0c, x0c, dzdx, dzdy);
    if (valid == nullptr) {
      // Locating the worst sample is left to the end: only the row holding it is scanned twice.
      const double m = row_max_error(row, lo, hi, base, dzdx);
      if (m > best.error) {
        best.error = m;
        best.y = y;
        best_lo = lo;
        best_hi = hi;
        best_base = base;
        if (m > give_up_above) {
          best.x = best.y = -1;
          return best;
        }
      }
    } else {
      const std::uint8_t* vrow = valid + y * stride;
      for (std::int64_t x = lo; x <= hi; ++x) {
        if (!vrow[x]) {
          best.has_invalid = true;
          continue;
        }
        if (!rows.is_corner(x, y) && (best.split_x < 0 || !boundary_split)) {
          const bool beside_invalid = (x > lo && !vrow[x - 1]) || (x < hi && !vrow[x + 1]);
          if (best.split_x < 0 || beside_invalid) {
            best.split_x = x;
            best.split_y = y;
            boundary_split = beside_invalid;
          }
        }
        const double err = sample_error(row[x], base, x, dzdx);
        if (err > best.error) {
          best.error = err;
          best.x = x;
          best.y = y;
        }
      }
      if (best.error > give_up_above) return best;
    }
  }
  if (valid == nullptr && best.y >= 0) {
    best.x = locate_error(heights + best.y * stride, best_lo, best_hi, best_base, dzdx, best.error);
  }
  clear_if_corner(rows, best);
  return best;
}

/// scan_triangle(heights, nullptr, stride, ..., infinity, skip_frame) for a triangle with a small bounding box, to
/// the bit (error, sample, tie-breaking): every sample of the box is tested against the three edges, whose integer
/// edge functions are stepped along the row. The many triangles of a few samples each of a fine level then pay
/// neither the rows' exact divisions nor a set-up per row.
template <typename Height>
TriangleScan scan_small_triangle(const Height* heights, std::int64_t stride, std::int64_t x0, std::int64_t y0,
                                 double z0, std::int64_t x1, std::int64_t y1, double z1, std::int64_t x2,
                                 std::int64_t y2, double z2, const ScanFrame* skip_frame = nullptr) {
  TriangleScan best;
  std::int64_t area = (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
  if (area < 0) {  // counter-clockwise, as TriangleRows makes it
    std::swap(x1, x2);
    std::swap(y1, y2);
    std::swap(z1, z2);
    area = -area;
  }
  if (area == 0) return best;
  double dzdx = 0.0, dzdy = 0.0;
  TriangleRows::slopes(x0, y0, z0, x1, y1, z1, x2, y2, z2, area, dzdx, dzdy);
  std::int64_t xmin = std::min({x0, x1, x2}), xmax = std::max({x0, x1, x2});
  std::int64_t ymin = std::min({y0, y1, y2}), ymax = std::max({y0, y1, y2});
  if (skip_frame != nullptr) {
    xmin = std::max<std::int64_t>(xmin, 1), xmax = std::min(xmax, skip_frame->xmax - 1);
    ymin = std::max<std::int64_t>(ymin, 1), ymax = std::min(ymax, skip_frame->ymax - 1);
  }
  // Inside or on edge a -> b: (bx - ax) * (y - ay) - (by - ay) * (x - ax) >= 0 (exact: each product is below
  // width * height < 2^32), the condition the rows' spans solve exactly.
  const std::int64_t dx0 = x1 - x0, dy0 = y1 - y0, dx1 = x2 - x1, dy1 = y2 - y1, dx2 = x0 - x2, dy2 = y0 - y2;
  for (std::int64_t y = ymin; y <= ymax; ++y) {
    std::int64_t e0 = dx0 * (y - y0) - dy0 * (xmin - x0);
    std::int64_t e1 = dx1 * (y - y1) - dy1 * (xmin - x1);
    std::int64_t e2 = dx2 * (y - y2) - dy2 * (xmin - x2);
    const Height* row = heights + y * stride;
    const double base = TriangleRows::plane_base(z0, y - y0, x0, dzdx, dzdy);
    for (std::int64_t x = xmin; x <= xmax; ++x, e0 -= dy0, e1 -= dy1, e2 -= dy2) {
      if ((e0 | e1 | e2) < 0) continue;
      const double err = sample_error(row[x], base, x, dzdx);
      if (err > best.error) {
        best.error = err;
        best.x = x;
        best.y = y;
      }
    }
  }
  for (const auto& [cx, cy] : {std::pair{x0, y0}, {x1, y1}, {x2, y2}}) {
    if (best.x == cx && best.y == cy) return {};  // as clear_if_corner()
  }
  return best;
}

}  // namespace meshlod::terrain_detail
