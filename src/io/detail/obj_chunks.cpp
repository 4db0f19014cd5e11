#include "io/detail/obj_chunks.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>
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
  // A newline mask per 64 bytes; each newline found (one per ~25 bytes in a mesh file) classifies its line. Lines
  // of the same statement come in long runs, so the branches of classify_line are predicted; the loop over a mask's
  // newlines ends after a varying count, mispredicted about once per mask: 64 bytes a mask rather than 16 made the
  // count 25-30 % faster on a 233 MB file.
  const __m128i newline = _mm_set1_epi8('\n');
  const auto newlines_at = [&](std::size_t at) {
    const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + at));
    return static_cast<std::uint64_t>(static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(bytes, newline))));
  };
  for (; i + 64 <= n; i += 64) {
    std::uint64_t mask =
        newlines_at(i) | newlines_at(i + 16) << 16 | newlines_at(i + 32) << 32 | newlines_at(i + 48) << 48;
    while (mask != 0) {
      const auto j = static_cast<std::size_t>(std::countr_zero(mask));
      mask &= mask - 1;
      ++c.newlines;
      classify_line(p + i + j + 1, end, c);
    }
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
