// The builders' exact rasteriser (src/terrain/detail): its vectorised row loops against the plain expression, and
// whole-triangle scans against a brute-force search over the bounding box, and the block-pruned scan against the
// plain one.
#include "terrain/detail/triangle_raster.hpp"

#include <bit>
#include <cmath>

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "terrain/detail/pruned_scan.hpp"

namespace meshlod::terrain_detail {
namespace {

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

/// Every path of the row loops over columns lo..hi, each beside the plain expression's bits: the dispatching ones,
/// the SSE2 fallback, and the AVX2 loop itself where the processor has it (on an AVX2 machine the dispatch never
/// takes the fallback, so it is called by name).
void expect_row_loops_agree(const double* row, std::int64_t lo, std::int64_t hi, double base, double dzdx) {
  double expected = 0.0;
  for (std::int64_t x = lo; x <= hi; ++x) expected = std::max(expected, sample_error(row[x], base, x, dzdx));
  SCOPED_TRACE(testing::Message() << "columns " << lo << ".." << hi);
  EXPECT_EQ(bits(row_max_error(row, lo, hi, base, dzdx)), bits(expected));
  EXPECT_EQ(bits(row_max_error(row, lo, hi, base, dzdx, false)), bits(expected));
  EXPECT_EQ(bits(row_max_error_wide(row, lo, hi, base, dzdx)), bits(expected));
  if (const auto avx2 = avx2_row_loops().row) {
    EXPECT_EQ(bits(avx2(row, lo, hi, base, dzdx)), bits(expected));
  }
}

/// block_max_error() (the dispatch), its per-row fallback and the AVX2 loop where the processor has it, each beside
/// the plain expression's bits.
void expect_block_loops_agree(const std::vector<double>& grid, std::int64_t stride, std::int64_t rows,
                              const std::int64_t* lo, const std::int64_t* hi, const double* base, std::int64_t x0,
                              double dzdx) {
  double expected = 0.0;
  for (std::int64_t k = 0; k < rows; ++k) {
    const std::int64_t a = std::max(lo[k], x0), b = std::min(hi[k], x0 + 7);
    for (std::int64_t x = a; x <= b; ++x) {
      expected = std::max(expected, sample_error(grid[static_cast<std::size_t>(k * stride + x)], base[k], x, dzdx));
    }
  }
  const double* heights = grid.data();
  EXPECT_EQ(bits(block_max_error(heights, stride, rows, lo, hi, base, x0, dzdx)), bits(expected));
  EXPECT_EQ(bits(block_max_error_by_rows(heights, stride, rows, lo, hi, base, x0, dzdx)), bits(expected));
  if (const auto avx2 = avx2_row_loops().block) {
    EXPECT_EQ(bits(avx2(heights, stride, rows, lo, hi, base, x0, dzdx)), bits(expected));
  }
}

TEST(TriangleRaster, RowLoopsGiveTheBitsOfTheScalarExpression) {
  // Every length from 1 to past the wide (AVX2) threshold, at odd offsets, so every tail path is taken.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> height(-500.0, 3000.0), slope(-40.0, 40.0);
  std::vector<double> row(400);
  for (double& h : row) h = height(rng);
  for (std::int64_t len = 1; len <= 3 * kWideRow + 5; ++len) {
    for (std::int64_t lo : {0, 1, 3, 7}) {
      const double base = height(rng), dzdx = slope(rng) / 7.0;
      expect_row_loops_agree(row.data(), lo, lo + len - 1, base, dzdx);
    }
  }
}

TEST(TriangleRaster, RowLoopsReadNothingPastAPieceAtTheEndOfTheAllocation) {
  // Each row is allocated to exactly its last column, so a load past the piece overruns the heap block (ASan).
  // Every width 1..16 and past the wide threshold, so every vector body and tail ends at the last element.
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> height(-500.0, 3000.0), slope(-40.0, 40.0);
  for (std::int64_t len = 1; len <= 3 * kWideRow + 5; ++len) {
    for (std::int64_t lo : {0, 1, 3, 5}) {
      std::vector<double> row(static_cast<std::size_t>(lo + len));
      for (double& h : row) h = height(rng);
      if (len % 3 == 0) row[static_cast<std::size_t>(lo + len / 2)] = std::nan("");
      expect_row_loops_agree(row.data(), lo, lo + len - 1, height(rng), slope(rng) / 7.0);
    }
  }
}

TEST(TriangleRaster, RowLoopsSkipANotANumberSampleAsTheScalarExpressionDoes) {
  // std::max(m, NaN) keeps m; the vector maxima must too, in every lane, or the worst-sample rescan goes astray.
  std::vector<double> row(3 * kWideRow, 1.0);
  for (std::size_t at = 8; at < row.size(); ++at) {
    std::vector<double> r = row;
    r[at - 8] = 9.0;  // the worst sample, in the NaN's lane (8 apart: the same lane of the SSE2 and AVX2 loops)
    r[at] = std::numeric_limits<double>::quiet_NaN();
    const auto hi = static_cast<std::int64_t>(r.size()) - 1;
    EXPECT_EQ(row_max_error(r.data(), 0, hi, 0.0, 0.0), 9.0) << at;
    EXPECT_EQ(row_max_error(r.data(), 0, hi, 0.0, 0.0, false), 9.0) << at;
    EXPECT_EQ(row_max_error_wide(r.data(), 0, hi, 0.0, 0.0), 9.0) << at;
    if (const auto avx2 = avx2_row_loops().row) {
      EXPECT_EQ(avx2(r.data(), 0, hi, 0.0, 0.0), 9.0) << at;
    }
  }
}

TEST(TriangleRaster, ScanFindsTheWorstSampleOfEveryTriangle) {
  const std::int64_t w = 160, h = 120;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> height(0.0, 100.0);
  std::vector<double> grid(static_cast<std::size_t>(w * h));
  for (double& z : grid) z = height(rng);
  std::uniform_int_distribution<std::int64_t> col(0, w - 1), row(0, h - 1);
  for (int trial = 0; trial < 300; ++trial) {
    std::int64_t xs[3], ys[3];
    double zs[3];
    for (int i = 0; i < 3; ++i) {
      xs[i] = col(rng);
      ys[i] = row(rng);
      zs[i] = grid[ys[i] * w + xs[i]];
    }
    const std::int64_t area = (xs[1] - xs[0]) * (ys[2] - ys[0]) - (ys[1] - ys[0]) * (xs[2] - xs[0]);
    const TriangleScan scan =
        scan_triangle(grid.data(), nullptr, w, xs[0], ys[0], zs[0], xs[1], ys[1], zs[1], xs[2], ys[2], zs[2]);
    if (area == 0) {
      EXPECT_EQ(scan.x, -1);
      continue;
    }
    // Brute force: every sample of the bounding box inside or on the triangle (integer edge functions), its
    // error against the plane through the corners by barycentric interpolation.
    const double sign = area > 0 ? 1.0 : -1.0;
    double worst = 0.0;
    double at_reported = -1.0;  // brute-force error at the sample the scan reports (-1: not inside)
    for (std::int64_t y = 0; y < h; ++y) {
      for (std::int64_t x = 0; x < w; ++x) {
        std::int64_t e[3];
        for (int i = 0; i < 3; ++i) {
          const int j = (i + 1) % 3;
          e[i] = (xs[j] - xs[i]) * (y - ys[i]) - (ys[j] - ys[i]) * (x - xs[i]);
        }
        const bool inside = area > 0 ? (e[0] >= 0 && e[1] >= 0 && e[2] >= 0) : (e[0] <= 0 && e[1] <= 0 && e[2] <= 0);
        if (!inside) continue;
        const double plane = (sign * static_cast<double>(e[1]) * zs[0] + sign * static_cast<double>(e[2]) * zs[1] +
                              sign * static_cast<double>(e[0]) * zs[2]) /
                             std::abs(static_cast<double>(area));
        const double err = std::abs(grid[y * w + x] - plane);
        worst = std::max(worst, err);
        if (x == scan.x && y == scan.y) at_reported = err;
      }
    }
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    EXPECT_NEAR(scan.error, worst, 1e-9);
    ASSERT_GE(scan.x, 0);
    EXPECT_NEAR(at_reported, worst, 1e-9) << "the reported sample is not the worst one inside the triangle";
  }
}

TEST(TriangleRaster, BlockLoopGivesTheBitsOfTheRowLoops) {
  // Pieces of random position and length in an 8-column block (empty ones too), some reaching past the block on
  // either side, a NaN sample in some rows (it never wins).
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> height(-500.0, 3000.0), slope(-40.0, 40.0);
  const std::int64_t stride = 13, rows = 6;
  std::vector<double> grid(static_cast<std::size_t>(stride * rows));
  std::uniform_int_distribution<std::int64_t> column(-2, 9);
  for (int trial = 0; trial < 500; ++trial) {
    for (double& z : grid) z = height(rng);
    if (trial % 4 == 0) grid[static_cast<std::size_t>(trial % static_cast<int>(grid.size()))] = std::nan("");
    const std::int64_t x0 = stride - 8;
    std::int64_t lo[rows], hi[rows];
    double base[rows];
    for (std::int64_t k = 0; k < rows; ++k) {
      lo[k] = x0 + column(rng);
      hi[k] = x0 + column(rng);
      base[k] = height(rng);
    }
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    expect_block_loops_agree(grid, stride, rows, lo, hi, base, x0, slope(rng));
  }
}

TEST(TriangleRaster, BlockLoopReadsNothingPastTheLastRowsPiece) {
  // The last block of a grid whose width is no multiple of 8: its columns run past the row, and in the last row
  // past the allocation, which ends at that row's last column (so a masked lane that is loaded overruns the heap
  // block under ASan). The last row's piece takes every start and width 1..16 that ends inside the row, at every
  // block offset; the rows above get random pieces (possibly empty), and some pieces hold a NaN sample.
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> height(-500.0, 3000.0), slope(-40.0, 40.0);
  const std::int64_t stride = 13, rows = 3;
  std::vector<double> grid(static_cast<std::size_t>(stride * rows));
  std::uniform_int_distribution<std::int64_t> column(0, stride - 1);
  int trial = 0;
  for (std::int64_t x0 = stride - 8; x0 < stride; ++x0) {
    for (std::int64_t first = std::max<std::int64_t>(0, x0 - 8); first <= x0 + 7; ++first) {
      for (std::int64_t width = 1; width <= 16 && first + width <= stride; ++width, ++trial) {
        for (double& z : grid) z = height(rng);
        std::int64_t lo[rows], hi[rows];
        double base[rows];
        for (std::int64_t k = 0; k + 1 < rows; ++k) {
          lo[k] = column(rng);
          hi[k] = column(rng);
          base[k] = height(rng);
        }
        lo[rows - 1] = first;
        hi[rows - 1] = first + width - 1;
        base[rows - 1] = height(rng);
        if (trial % 3 == 0) grid[static_cast<std::size_t>((rows - 1) * stride + first + width / 2)] = std::nan("");
        SCOPED_TRACE(testing::Message() << "block at " << x0 << ", last row's columns " << first << ".."
                                        << first + width - 1);
        expect_block_loops_agree(grid, stride, rows, lo, hi, base, x0, slope(rng));
      }
    }
  }
}

TEST(TriangleRaster, PrunedScanGivesThePlainScansResult) {
  // Smooth hills plus noise (most blocks of a large triangle lie far below its worst sample, so blocks are
  // skipped), and a quantised copy of heights 0 and 1 with corners at height 0 (many samples tie for the largest
  // error: the first in row-major order must win in both scans). Large triangles, with and without a frame.
  const std::int64_t w = 203, h = 171;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> noise(-0.5, 0.5);
  std::vector<double> hills(static_cast<std::size_t>(w * h)), steps(hills.size());
  for (std::int64_t y = 0; y < h; ++y) {
    for (std::int64_t x = 0; x < w; ++x) {
      const auto i = static_cast<std::size_t>(y * w + x);
      hills[i] = 80.0 * std::sin(0.045 * static_cast<double>(x)) * std::cos(0.03 * static_cast<double>(y)) + noise(rng);
      steps[i] = hills[i] > 20.0 ? 1.0 : 0.0;
    }
  }
  const ScanFrame frame{w - 1, h - 1};
  std::uniform_int_distribution<std::int64_t> col(0, w - 1), row(0, h - 1);
  for (const std::vector<double>* grid : {&hills, &steps}) {
    const HeightBlocks blocks(grid->data(), w, h);
    PrunedScanScratch scratch;
    for (int trial = 0; trial < 400; ++trial) {
      std::int64_t xs[3], ys[3];
      double zs[3];
      for (int i = 0; i < 3; ++i) {
        xs[i] = col(rng);
        ys[i] = row(rng);
        zs[i] = grid == &steps ? 0.0 : (*grid)[static_cast<std::size_t>(ys[i] * w + xs[i])];
      }
      const ScanFrame* skip = trial % 3 == 0 ? &frame : nullptr;
      const TriangleScan plain = scan_triangle(grid->data(), nullptr, w, xs[0], ys[0], zs[0], xs[1], ys[1], zs[1],
                                               xs[2], ys[2], zs[2], std::numeric_limits<double>::infinity(), skip);
      const TriangleScan pruned = scan_triangle_pruned(grid->data(), blocks, scratch, xs[0], ys[0], zs[0], xs[1],
                                                       ys[1], zs[1], xs[2], ys[2], zs[2], skip);
      SCOPED_TRACE(testing::Message() << (grid == &steps ? "steps" : "hills") << " trial " << trial);
      EXPECT_EQ(pruned.error, plain.error);
      EXPECT_EQ(pruned.x, plain.x);
      EXPECT_EQ(pruned.y, plain.y);
    }
  }
}

TEST(TriangleRaster, SmallTriangleScanGivesThePlainScansResult) {
  // Triangles within boxes of up to 9 x 9 samples, degenerate and axis-aligned ones included, anywhere on the grid
  // (the frame too): on noisy hills, on 0/1 steps where many samples tie (the first in row-major order must win),
  // and with NaN samples (never reported).
  const std::int64_t w = 61, h = 47;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> noise(-0.5, 0.5);
  std::vector<double> hills(static_cast<std::size_t>(w * h)), steps(hills.size()), holes(hills.size());
  for (std::int64_t y = 0; y < h; ++y) {
    for (std::int64_t x = 0; x < w; ++x) {
      const auto i = static_cast<std::size_t>(y * w + x);
      hills[i] = 30.0 * std::sin(0.2 * static_cast<double>(x)) * std::cos(0.15 * static_cast<double>(y)) + noise(rng);
      steps[i] = hills[i] > 5.0 ? 1.0 : 0.0;
      holes[i] = i % 7 == 3 ? std::nan("") : hills[i];
    }
  }
  const ScanFrame frame{w - 1, h - 1};
  std::uniform_int_distribution<std::int64_t> col(0, w - 9), row(0, h - 9), offset(0, 8);
  for (const std::vector<double>* grid : {&hills, &steps, &holes}) {
    for (int trial = 0; trial < 3000; ++trial) {
      const std::int64_t left = col(rng), top = row(rng);
      std::int64_t xs[3], ys[3];
      double zs[3];
      for (int i = 0; i < 3; ++i) {
        xs[i] = left + offset(rng);
        ys[i] = top + (trial % 5 == 0 && i == 2 ? ys[1] - top : offset(rng));  // a horizontal edge
        zs[i] = grid == &steps ? 0.0 : hills[static_cast<std::size_t>(ys[i] * w + xs[i])];
      }
      const ScanFrame* skip = trial % 3 == 0 ? &frame : nullptr;
      const TriangleScan plain = scan_triangle(grid->data(), nullptr, w, xs[0], ys[0], zs[0], xs[1], ys[1], zs[1],
                                               xs[2], ys[2], zs[2], std::numeric_limits<double>::infinity(), skip);
      const TriangleScan small = scan_small_triangle(grid->data(), w, xs[0], ys[0], zs[0], xs[1], ys[1], zs[1], xs[2],
                                                     ys[2], zs[2], skip);
      SCOPED_TRACE(testing::Message() << (grid == &steps ? "steps" : grid == &holes ? "holes" : "hills") << " trial "
                                      << trial);
      EXPECT_EQ(bits(small.error), bits(plain.error));
      EXPECT_EQ(small.x, plain.x);
      EXPECT_EQ(small.y, plain.y);
    }
  }
}

}  // namespace
}  // namespace meshlod::terrain_detail
