#pragma once

// The exact largest error of a large triangle without visiting every sample: branch and bound over blocks of the
// grid. Each block of HeightBlocks::kSide x kSide samples keeps its lowest and highest height; with the plane's
// extremes over the block's rectangle (at its corners) they bound the error of every sample in it. The block of the
// largest bound is scanned first, then the others in grid order, each skipped while its bound is below the largest
// error found so far (a full sort or a heap of the blocks cost more than they saved). Greedy insertion rescans the
// large triangles of its first levels over and over, and in those most blocks lie far below the worst sample.
#include <cstdint>
#include <vector>

#include "terrain/detail/triangle_raster.hpp"

namespace meshlod::terrain_detail {

/// Lowest and highest height per block of a complete grid (NaN samples ignored, like the scans ignore them).
class HeightBlocks {
 public:
  static constexpr std::int64_t kSide = 8;

  HeightBlocks() = default;
  HeightBlocks(const double* heights, std::int64_t width, std::int64_t height);

  [[nodiscard]] std::int64_t columns() const { return columns_; }
  [[nodiscard]] double low(std::int64_t block) const { return low_[static_cast<std::size_t>(block)]; }
  [[nodiscard]] double high(std::int64_t block) const { return high_[static_cast<std::size_t>(block)]; }
  [[nodiscard]] std::int64_t width() const { return width_; }
  [[nodiscard]] std::int64_t height() const { return height_; }
  /// The largest |height| (it scales the rounding slack of the bounds).
  [[nodiscard]] double magnitude() const { return magnitude_; }

 private:
  std::vector<double> low_, high_;
  std::int64_t columns_ = 0, width_ = 0, height_ = 0;
  double magnitude_ = 0.0;
};

/// Buffers reused from one scan to the next.
struct PrunedScanScratch {
  struct Block {
    double bound;
    std::int64_t index;
  };
  std::vector<std::int64_t> lo, hi;
  std::vector<double> base;
  std::vector<Block> blocks;
};

/// scan_triangle(heights, nullptr, blocks.width(), ..., infinity, skip_frame) for a complete grid of
/// blocks.width() x blocks.height() samples, with the same result to the bit (error, sample, tie-breaking).
TriangleScan scan_triangle_pruned(const double* heights, const HeightBlocks& blocks, PrunedScanScratch& scratch,
                                  std::int64_t x0, std::int64_t y0, double z0, std::int64_t x1, std::int64_t y1,
                                  double z1, std::int64_t x2, std::int64_t y2, double z2,
                                  const ScanFrame* skip_frame = nullptr);

}  // namespace meshlod::terrain_detail
