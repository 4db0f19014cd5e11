#include "io/detail/obj_chunks.hpp"

#include <algorithm>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace meshlod::io_detail {
namespace {

/// Counts the line starting at `p` (the first byte after a newline, or the text's start) by its statement.
void classify_line(const char* p, const char* end, ObjLineCounts& c) {
  if (end - p < 2) return;
  if (p[0] == 'v') {
    if (p[1] == ' ') {
      ++c.v;
    } else if (p[1] == 't') {
      ++c.vt;
    } else if (p[1] == 'n') {
      ++c.vn;
    }
  } else if (p[0] == 'f' && p[1] == ' ') {
    ++c.f;
  }
}

bool ends_in_continuation(const char* text, std::size_t newline) {
  return (newline >= 1 && text[newline - 1] == '\\') ||
         (newline >= 2 && text[newline - 1] == '\r' && text[newline - 2] == '\\');
}

}  // namespace

ObjLineCounts& ObjLineCounts::operator+=(const ObjLineCounts& other) {
  newlines += other.newlines;
  v += other.v;
  vt += other.vt;
  vn += other.vn;
  f += other.f;
  return *this;
}

ObjLineCounts count_obj_lines(std::span<const char> text) {
  ObjLineCounts c;
  const char* p = text.data();
  const std::size_t n = text.size();
  const char* end = p + n;
  classify_line(p, end, c);
  std::size_t i = 0;
#if defined(__SSE2__)
  // Per 16 newline candidates: compare the byte, the next and the one after against the statement letters, and
  // count matches in byte lanes (a comparison gives 0 or -1; subtracting it adds 1), summed before a lane can
  // overflow at 255.
  const __m128i newline = _mm_set1_epi8('\n'), letter_v = _mm_set1_epi8('v'), letter_f = _mm_set1_epi8('f');
  const __m128i space = _mm_set1_epi8(' '), letter_t = _mm_set1_epi8('t'), letter_n = _mm_set1_epi8('n');
  const auto lane_sum = [](__m128i lanes) {
    const __m128i sums = _mm_sad_epu8(lanes, _mm_setzero_si128());
    return static_cast<std::size_t>(_mm_cvtsi128_si32(sums)) +
           static_cast<std::size_t>(_mm_cvtsi128_si32(_mm_srli_si128(sums, 8)));
  };
  while (i + 18 <= n) {
    __m128i lines = _mm_setzero_si128(), vs = lines, vts = lines, vns = lines, fs = lines;
    const std::size_t stop = std::min(n - 17, i + 255 * 16);
    for (; i < stop; i += 16) {
      const __m128i at = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i));
      const __m128i next = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 1));
      const __m128i after = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i + 2));
      const __m128i is_newline = _mm_cmpeq_epi8(at, newline);
      const __m128i v_line = _mm_and_si128(is_newline, _mm_cmpeq_epi8(next, letter_v));
      const __m128i f_line = _mm_and_si128(is_newline, _mm_cmpeq_epi8(next, letter_f));
      const __m128i space_after = _mm_cmpeq_epi8(after, space);
      lines = _mm_sub_epi8(lines, is_newline);
      vs = _mm_sub_epi8(vs, _mm_and_si128(v_line, space_after));
      vts = _mm_sub_epi8(vts, _mm_and_si128(v_line, _mm_cmpeq_epi8(after, letter_t)));
      vns = _mm_sub_epi8(vns, _mm_and_si128(v_line, _mm_cmpeq_epi8(after, letter_n)));
      fs = _mm_sub_epi8(fs, _mm_and_si128(f_line, space_after));
    }
    c.newlines += lane_sum(lines);
    c.v += lane_sum(vs);
    c.vt += lane_sum(vts);
    c.vn += lane_sum(vns);
    c.f += lane_sum(fs);
  }
#endif
  for (; i < n; ++i) {
    if (p[i] != '\n') continue;
    ++c.newlines;
    classify_line(p + i + 1, end, c);
  }
  return c;
}

std::vector<std::span<const char>> split_obj_lines(std::span<const char> text, std::size_t parts) {
  std::vector<std::span<const char>> pieces;
  const char* p = text.data();
  const std::size_t n = text.size();
  std::size_t begin = 0;
  for (std::size_t k = 1; k < parts; ++k) {
    std::size_t cut = std::max(begin, n / parts * k);
    while (cut < n) {
      const void* found = std::memchr(p + cut, '\n', n - cut);
      if (found == nullptr) {
        cut = n;
        break;
      }
      const auto newline = static_cast<std::size_t>(static_cast<const char*>(found) - p);
      cut = newline + 1;
      if (!ends_in_continuation(p, newline)) break;
    }
    if (cut >= n) break;
    pieces.push_back(text.subspan(begin, cut - begin));
    begin = cut;
  }
  pieces.push_back(text.subspan(begin));
  return pieces;
}

}  // namespace meshlod::io_detail
