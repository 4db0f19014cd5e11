#include "terrain/detail/pruned_scan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace meshlod::terrain_detail {

namespace {

// Below this many samples in its bounding box a triangle is scanned row by row: bounding its few blocks would
// cost more than it saves.
constexpr std::int64_t kPruneFromSamples = 4 * HeightBlocks::kSide * HeightBlocks::kSide;
// At most this many samples in its bounding box, a triangle is scanned sample by sample over the box
// (scan_small_triangle): cheaper than the rows' set-up.
constexpr std::int64_t kSmallBoxSamples = 64;

}  // namespace

HeightBlocks::HeightBlocks(const double* heights, std::int64_t width, std::int64_t height)
    : columns_((width + kSide - 1) / kSide), width_(width), height_(height) {
  const std::int64_t rows = (height + kSide - 1) / kSide;
  low_.assign(static_cast<std::size_t>(columns_ * rows), std::numeric_limits<double>::infinity());
  high_.assign(low_.size(), -std::numeric_limits<double>::infinity());
  for (std::int64_t y = 0; y < height; ++y) {
    const double* row = heights + y * width;
    double* low = low_.data() + (y / kSide) * columns_;
    double* high = high_.data() + (y / kSide) * columns_;
    for (std::int64_t bx = 0; bx < columns_; ++bx) {
      const std::int64_t end = std::min(width, (bx + 1) * kSide);
      double lo = low[bx], hi = high[bx];
      // Comparisons are false for NaN, so a NaN sample changes nothing (the scans never report one either).
      for (std::int64_t x = bx * kSide; x < end; ++x) {
        lo = row[x] < lo ? row[x] : lo;
        hi = row[x] > hi ? row[x] : hi;
      }
      low[bx] = lo;
      high[bx] = hi;
    }
  }
  for (std::size_t b = 0; b < low_.size(); ++b) {
    if (low_[b] <= high_[b]) magnitude_ = std::max({magnitude_, std::abs(low_[b]), std::abs(high_[b])});
  }
}

TriangleScan scan_triangle_pruned(const double* heights, const HeightBlocks& blocks, PrunedScanScratch& scratch,
                                  std::int64_t x0, std::int64_t y0, double z0, std::int64_t x1, std::int64_t y1,
                                  double z1, std::int64_t x2, std::int64_t y2, double z2,
                                  const ScanFrame* skip_frame) {
  const std::int64_t stride = blocks.width();
  // Decided from the corners alone: the many small triangles of a fine level pay nothing for the pruning.
  const std::int64_t box = (std::max({x0, x1, x2}) - std::min({x0, x1, x2}) + 1) *
                           (std::max({y0, y1, y2}) - std::min({y0, y1, y2}) + 1);
  if (box <= kSmallBoxSamples) {
    return scan_small_triangle(heights, stride, x0, y0, z0, x1, y1, z1, x2, y2, z2, skip_frame);
  }
  if (box < kPruneFromSamples) {
    return scan_triangle(heights, nullptr, stride, x0, y0, z0, x1, y1, z1, x2, y2, z2,
                         std::numeric_limits<double>::infinity(), skip_frame);
  }
  TriangleRows rows(x0, y0, z0, x1, y1, z1, x2, y2, z2);
  if (rows.degenerate()) return {};
  constexpr std::int64_t side = HeightBlocks::kSide;
  const double dzdx = rows.dzdx(), dzdy = rows.dzdy();
  const std::int64_t ymin = rows.ymin(), n = rows.ymax() - ymin + 1;
  scratch.lo.resize(static_cast<std::size_t>(n));
  scratch.hi.resize(static_cast<std::size_t>(n));
  scratch.base.resize(static_cast<std::size_t>(n));
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t y = ymin + i;
    std::int64_t lo = 0, hi = 0;
    rows.next_span(lo, hi);
    if (skip_frame != nullptr) {
      if (y == 0 || y == skip_frame->ymax) hi = lo - 1;
      lo = std::max<std::int64_t>(lo, 1);
      hi = std::min(hi, skip_frame->xmax - 1);
    }
    scratch.lo[static_cast<std::size_t>(i)] = lo;
    scratch.hi[static_cast<std::size_t>(i)] = hi;
    scratch.base[static_cast<std::size_t>(i)] = rows.base(y);
  }

  // Bound of each block touched: the plane's extremes over the block's rectangle are at its corners. The slack
  // covers the rounding of both the scan's plane values and these (a few units in the last place of the largest
  // term, here about 90), so a block skipped cannot hold a sample the scan would find larger or equal.
  const double slack = 1e-14 * (std::abs(rows.z0()) + 2.0 * std::abs(dzdy) * static_cast<double>(blocks.height()) +
                                2.0 * std::abs(dzdx) * static_cast<double>(blocks.width()) + blocks.magnitude());
  const double step_x = dzdx * static_cast<double>(side - 1), step_y = dzdy * static_cast<double>(side - 1);
  const double low_x = std::min(0.0, step_x), high_x = std::max(0.0, step_x);
  const double low_y = std::min(0.0, step_y), high_y = std::max(0.0, step_y);
  scratch.blocks.clear();
  // Rows first..last of the scratch arrays are block row by's part of the triangle.
  const auto first_row = [&](std::int64_t by) { return std::max(by * side, ymin) - ymin; };
  const auto last_row = [&](std::int64_t by) { return std::min(by * side + side - 1, rows.ymax()) - ymin; };
  for (std::int64_t by = ymin / side; by <= rows.ymax() / side; ++by) {
    const std::int64_t first = first_row(by), last = last_row(by);
    std::int64_t lo = std::numeric_limits<std::int64_t>::max(), hi = -1;
    for (std::int64_t i = first; i <= last; ++i) {
      if (scratch.lo[static_cast<std::size_t>(i)] > scratch.hi[static_cast<std::size_t>(i)]) continue;
      lo = std::min(lo, scratch.lo[static_cast<std::size_t>(i)]);
      hi = std::max(hi, scratch.hi[static_cast<std::size_t>(i)]);
    }
    if (lo > hi) continue;
    const double corner_y = rows.base(by * side);
    for (std::int64_t bx = lo / side; bx <= hi / side; ++bx) {
      const std::int64_t b = by * blocks.columns() + bx;
      // A block on the grid's last row or column may be narrower: its rectangle is then smaller than the one
      // bounded, which only widens the bound.
      const double corner = corner_y + static_cast<double>(bx * side) * dzdx;
      const double plane_low = corner + low_x + low_y, plane_high = corner + high_x + high_y;
      const double bound = std::max(blocks.high(b) - plane_low, plane_high - blocks.low(b)) + slack;
      scratch.blocks.push_back({bound, b});
    }
  }
  TriangleScan best;
  std::int64_t best_lo = 0, best_hi = 0;
  double best_base = 0.0;
  // The block of the largest bound first (it usually holds an error close to the maximum), then the others in
  // order, each skipped while its bound is below the best error so far.
  if (scratch.blocks.empty()) return best;  // only frame samples
  const auto top = std::max_element(scratch.blocks.begin(), scratch.blocks.end(),
                                    [](const auto& p, const auto& q) { return p.bound < q.bound; });
  std::swap(*top, scratch.blocks.front());
  for (const auto& block : scratch.blocks) {
    if (block.bound < best.error) continue;
    const std::int64_t by = block.index / blocks.columns(), bx = block.index % blocks.columns();
    const std::int64_t first = first_row(by), last = last_row(by);
    const auto f = static_cast<std::size_t>(first);
    const double block_max = block_max_error(heights + (ymin + first) * stride, stride, last - first + 1,
                                             &scratch.lo[f], &scratch.hi[f], &scratch.base[f], bx * side, dzdx);
    // Most blocks scanned hold nothing as large as the best error: only the others are scanned row by row, to
    // find the row of their largest error.
    if (block_max < best.error || (block_max == best.error && !(block_max > 0.0))) continue;
    for (std::int64_t i = first; i <= last; ++i) {
      const std::int64_t lo = std::max(scratch.lo[static_cast<std::size_t>(i)], bx * side);
      const std::int64_t hi = std::min(scratch.hi[static_cast<std::size_t>(i)], bx * side + side - 1);
      if (lo > hi) continue;
      const std::int64_t y = ymin + i;
      const double base = scratch.base[static_cast<std::size_t>(i)];
      const double m = row_max_error(heights + y * stride, lo, hi, base, dzdx);
      // Of equal errors the first in row-major order wins, as in scan_triangle().
      if (m > best.error || (m == best.error && m > 0.0 && (y < best.y || (y == best.y && lo < best_lo)))) {
        best.error = m;
        best.y = y;
        best_lo = lo;
        best_hi = hi;
        best_base = base;
      }
    }
  }
  if (best.y >= 0) best.x = locate_error(heights + best.y * stride, best_lo, best_hi, best_base, dzdx, best.error);
  clear_if_corner(rows, best);
  return best;
}

}  // namespace meshlod::terrain_detail
