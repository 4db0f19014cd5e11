// AVX2 build of row_max_error() for long rows, chosen once at run time (the library is compiled for the baseline
// x86-64, which has SSE2 only). Same expression per lane as sample_error(), so the same bits as the other paths.
#include "terrain/detail/row_error.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define MESHLOD_ROW_ERROR_AVX2 1
#endif

namespace meshlod::terrain_detail {

#if defined(MESHLOD_ROW_ERROR_AVX2)
namespace {

__attribute__((target("avx2"))) double row_max_error_avx2(const double* row, std::int64_t lo, std::int64_t hi,
                                                          double base, double dzdx) {
  const __m256d magnitude = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d vbase = _mm256_set1_pd(base), vdzdx = _mm256_set1_pd(dzdx), eight = _mm256_set1_pd(8.0);
  const double x0 = static_cast<double>(lo);
  __m256d xa = _mm256_set_pd(x0 + 3.0, x0 + 2.0, x0 + 1.0, x0);
  __m256d xb = _mm256_add_pd(xa, _mm256_set1_pd(4.0));
  __m256d ma = _mm256_setzero_pd(), mb = _mm256_setzero_pd();
  std::int64_t x = lo;
  for (; x + 7 <= hi; x += 8) {
    const __m256d za = _mm256_add_pd(vbase, _mm256_mul_pd(xa, vdzdx));
    const __m256d zb = _mm256_add_pd(vbase, _mm256_mul_pd(xb, vdzdx));
    ma = _mm256_max_pd(_mm256_and_pd(magnitude, _mm256_sub_pd(_mm256_loadu_pd(row + x), za)), ma);
    mb = _mm256_max_pd(_mm256_and_pd(magnitude, _mm256_sub_pd(_mm256_loadu_pd(row + x + 4), zb)), mb);
    xa = _mm256_add_pd(xa, eight);
    xb = _mm256_add_pd(xb, eight);
  }
  ma = _mm256_max_pd(ma, mb);
  const __m128d m2 = _mm_max_pd(_mm256_castpd256_pd128(ma), _mm256_extractf128_pd(ma, 1));
  double m = std::max(_mm_cvtsd_f64(m2), _mm_cvtsd_f64(_mm_unpackhi_pd(m2, m2)));
  if (x <= hi) m = std::max(m, row_max_error(row, x, hi, base, dzdx, false));
  return m;
}

__attribute__((target("avx2"))) double block_max_error_avx2(const double* heights, std::int64_t stride,
                                                            std::int64_t rows, const std::int64_t* lo,
                                                            const std::int64_t* hi, const double* base,
                                                            std::int64_t x0, double dzdx) {
  const __m256d magnitude = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
  const __m256d vdzdx = _mm256_set1_pd(dzdx);
  const double x = static_cast<double>(x0);
  const __m256d xa = _mm256_set_pd(x + 3.0, x + 2.0, x + 1.0, x), xb = _mm256_add_pd(xa, _mm256_set1_pd(4.0));
  const __m256d za_slope = _mm256_mul_pd(xa, vdzdx), zb_slope = _mm256_mul_pd(xb, vdzdx);
  const __m256i ia = _mm256_set_epi64x(x0 + 3, x0 + 2, x0 + 1, x0), ib = _mm256_add_epi64(ia, _mm256_set1_epi64x(4));
  __m256d m = _mm256_setzero_pd();
  for (std::int64_t k = 0; k < rows; ++k) {
    if (lo[k] > hi[k]) continue;
    // Lane j is in the piece when lo <= x0 + j <= hi: masked lanes are neither loaded nor counted.
    const __m256i vlo = _mm256_set1_epi64x(lo[k] - 1), vhi = _mm256_set1_epi64x(hi[k] + 1);
    const __m256i mask_a = _mm256_and_si256(_mm256_cmpgt_epi64(ia, vlo), _mm256_cmpgt_epi64(vhi, ia));
    const __m256i mask_b = _mm256_and_si256(_mm256_cmpgt_epi64(ib, vlo), _mm256_cmpgt_epi64(vhi, ib));
    const double* row = heights + k * stride + x0;
    const __m256d vbase = _mm256_set1_pd(base[k]);
    const __m256d za = _mm256_add_pd(vbase, za_slope), zb = _mm256_add_pd(vbase, zb_slope);
    const __m256d ea = _mm256_and_pd(magnitude, _mm256_sub_pd(_mm256_maskload_pd(row, mask_a), za));
    const __m256d eb = _mm256_and_pd(magnitude, _mm256_sub_pd(_mm256_maskload_pd(row + 4, mask_b), zb));
    m = _mm256_max_pd(_mm256_and_pd(ea, _mm256_castsi256_pd(mask_a)), m);
    m = _mm256_max_pd(_mm256_and_pd(eb, _mm256_castsi256_pd(mask_b)), m);
  }
  const __m128d m2 = _mm_max_pd(_mm256_castpd256_pd128(m), _mm256_extractf128_pd(m, 1));
  return std::max(_mm_cvtsd_f64(m2), _mm_cvtsd_f64(_mm_unpackhi_pd(m2, m2)));
}

bool has_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}

}  // namespace
#endif

double row_max_error_wide(const double* row, std::int64_t lo, std::int64_t hi, double base, double dzdx) {
#if defined(MESHLOD_ROW_ERROR_AVX2)
  static const bool avx2 = has_avx2();
  if (avx2) return row_max_error_avx2(row, lo, hi, base, dzdx);
#endif
  return row_max_error(row, lo, hi, base, dzdx, false);
}

double block_max_error(const double* heights, std::int64_t stride, std::int64_t rows, const std::int64_t* lo,
                       const std::int64_t* hi, const double* base, std::int64_t x0, double dzdx) {
#if defined(MESHLOD_ROW_ERROR_AVX2)
  static const bool avx2 = has_avx2();
  if (avx2) return block_max_error_avx2(heights, stride, rows, lo, hi, base, x0, dzdx);
#endif
  return block_max_error_by_rows(heights, stride, rows, lo, hi, base, x0, dzdx);
}

double block_max_error_by_rows(const double* heights, std::int64_t stride, std::int64_t rows, const std::int64_t* lo,
                               const std::int64_t* hi, const double* base, std::int64_t x0, double dzdx) {
  double m = 0.0;
  for (std::int64_t k = 0; k < rows; ++k) {
    const std::int64_t a = std::max(lo[k], x0), b = std::min(hi[k], x0 + 7);
    if (a <= b) m = std::max(m, row_max_error(heights + k * stride, a, b, base[k], dzdx));
  }
  return m;
}

Avx2RowLoops avx2_row_loops() {
#if defined(MESHLOD_ROW_ERROR_AVX2)
  if (has_avx2()) return {row_max_error_avx2, block_max_error_avx2};
#endif
  return {nullptr, nullptr};
}

}  // namespace meshlod::terrain_detail
