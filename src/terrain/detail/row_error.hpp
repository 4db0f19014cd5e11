#pragma once

// The inner loop of the terrain builders' exact rasteriser: the largest |height - plane| along one row span.
// Every path evaluates sample_error()'s expression with the same IEEE operations in the same order (no fused
// multiply-add: x is an exact integer in every lane), so the SSE2, AVX2 and scalar loops give the same bits and a
// mesh does not depend on the processor it was built on. A new sample is maxpd's first operand: maxpd returns its
// second when either is NaN, so a NaN sample leaves the running maximum as std::max(m, NaN) does.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace meshlod::terrain_detail {

/// |h - plane| at column x of a row whose plane is base + x * dzdx.
template <typename Height>
inline double sample_error(Height h, double base, std::int64_t x, double dzdx) {
  return std::abs(static_cast<double>(h) - (base + static_cast<double>(x) * dzdx));
}

/// row_max_error() for long double-precision rows: AVX2 (4 lanes, two accumulators) when the processor has it,
/// else the SSE2 loop. Not inline: the AVX2 code is compiled for that target alone and chosen at run time.
double row_max_error_wide(const double* row, std::int64_t lo, std::int64_t hi, double base, double dzdx);

/// The largest sample_error() over the pieces of `rows` consecutive rows of one 8-column block: row k (0-based)
/// starts at heights + k * stride, spans columns max(lo[k], x0)..min(hi[k], x0 + 7) (empty when lo > hi there)
/// and has plane offset base[k]. AVX2 (8 lanes per row, no reduction per row) when the processor has it, else
/// row_max_error() per piece; both give the same bits. Columns outside a piece are never read.
double block_max_error(const double* heights, std::int64_t stride, std::int64_t rows, const std::int64_t* lo,
                       const std::int64_t* hi, const double* base, std::int64_t x0, double dzdx);

/// block_max_error() on processors without AVX2: row_max_error() per piece, clamped to the block.
double block_max_error_by_rows(const double* heights, std::int64_t stride, std::int64_t rows, const std::int64_t* lo,
                               const std::int64_t* hi, const double* base, std::int64_t x0, double dzdx);

/// The AVX2 loops that row_max_error_wide() and block_max_error() choose at run time, for tests that compare them
/// with the fallbacks on any machine; both null where the processor or the build lacks AVX2.
struct Avx2RowLoops {
  double (*row)(const double* row, std::int64_t lo, std::int64_t hi, double base, double dzdx);
  double (*block)(const double* heights, std::int64_t stride, std::int64_t rows, const std::int64_t* lo,
                  const std::int64_t* hi, const double* base, std::int64_t x0, double dzdx);
};
Avx2RowLoops avx2_row_loops();

/// Rows at least this long go to row_max_error_wide() (shorter ones do not repay the call).
inline constexpr std::int64_t kWideRow = 32;

/// The largest sample_error() over columns lo..hi (lo <= hi) of a row. Two SSE2 lanes times two accumulators
/// (independent running maxima, so the samples pipeline) where available.
template <typename Height>
inline double row_max_error(const Height* row, std::int64_t lo, std::int64_t hi, double base, double dzdx,
                            bool allow_wide = true) {
  std::int64_t x = lo;
  double m = 0.0;
#if defined(__SSE2__)
  if constexpr (std::is_same_v<Height, double>) {
    if (allow_wide && hi - lo + 1 >= kWideRow) return row_max_error_wide(row, lo, hi, base, dzdx);
    const __m128d magnitude = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffLL));
    const __m128d vbase = _mm_set1_pd(base), vdzdx = _mm_set1_pd(dzdx), four = _mm_set1_pd(4.0);
    __m128d xa = _mm_set_pd(static_cast<double>(x + 1), static_cast<double>(x));
    __m128d xb = _mm_add_pd(xa, _mm_set1_pd(2.0));
    __m128d ma = _mm_setzero_pd(), mb = _mm_setzero_pd();
    for (; x + 3 <= hi; x += 4) {
      const __m128d za = _mm_add_pd(vbase, _mm_mul_pd(xa, vdzdx));
      const __m128d zb = _mm_add_pd(vbase, _mm_mul_pd(xb, vdzdx));
      ma = _mm_max_pd(_mm_and_pd(magnitude, _mm_sub_pd(_mm_loadu_pd(row + x), za)), ma);
      mb = _mm_max_pd(_mm_and_pd(magnitude, _mm_sub_pd(_mm_loadu_pd(row + x + 2), zb)), mb);
      xa = _mm_add_pd(xa, four);
      xb = _mm_add_pd(xb, four);
    }
    ma = _mm_max_pd(ma, mb);
    m = std::max(_mm_cvtsd_f64(ma), _mm_cvtsd_f64(_mm_unpackhi_pd(ma, ma)));
  }
#else
  (void)allow_wide;
#endif
  for (; x <= hi; ++x) m = std::max(m, sample_error(row[x], base, x, dzdx));
  return m;
}

}  // namespace meshlod::terrain_detail
