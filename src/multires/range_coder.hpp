#pragma once

// An adaptive binary range coder (the carry-propagating scheme of LZMA: 32-bit range, 11-bit probabilities,
// shift-5 adaptation) with uniform symbols and an Exp-Golomb-like adaptive integer model on top.
// Private to the .pm format.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace meshlod::detail {

inline constexpr std::uint32_t kTop = 1u << 24;
inline constexpr int kProbBits = 11;
inline constexpr std::uint16_t kProbInit = 1u << (kProbBits - 1);

class RangeEncoder {
 public:
  void bit(std::uint16_t& p, unsigned b) {
    const std::uint32_t bound = (range_ >> kProbBits) * p;
    if (b == 0) {
      range_ = bound;
      p = static_cast<std::uint16_t>(p + (((1u << kProbBits) - p) >> 5));
    } else {
      low_ += bound;
      range_ -= bound;
      p = static_cast<std::uint16_t>(p - (p >> 5));
    }
    normalize();
  }
  /// v in [0, total), total in [1, 2^16].
  void uniform_small(std::uint32_t v, std::uint32_t total) {
    range_ /= total;
    low_ += static_cast<std::uint64_t>(v) * range_;
    normalize();
  }
  /// v in [0, total), any 32-bit total.
  void uniform(std::uint32_t v, std::uint32_t total) {
    if (total <= (1u << 16)) return uniform_small(v, total);
    uniform_small(v >> 16, ((total - 1) >> 16) + 1);
    uniform_small(v & 0xFFFFu, 1u << 16);
  }
  std::vector<std::uint8_t> finish() {
    for (int i = 0; i < 5; ++i) shift_low();
    return std::move(out_);
  }

 private:
  void normalize() {
    while (range_ < kTop) {
      range_ <<= 8;
      shift_low();
    }
  }
  void shift_low() {
    if (static_cast<std::uint32_t>(low_) < 0xFF000000u || (low_ >> 32) != 0) {
      const auto carry = static_cast<std::uint8_t>(low_ >> 32);
      std::uint8_t temp = cache_;
      do {
        out_.push_back(static_cast<std::uint8_t>(temp + carry));
        temp = 0xFF;
      } while (--cache_size_ != 0);
      cache_ = static_cast<std::uint8_t>(low_ >> 24);
    }
    ++cache_size_;
    low_ = (low_ & 0x00FFFFFFu) << 8;
  }
  std::uint64_t low_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  std::uint8_t cache_ = 0;
  std::uint64_t cache_size_ = 1;
  std::vector<std::uint8_t> out_;
};

class RangeDecoder {
 public:
  RangeDecoder(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {
    for (int i = 0; i < 5; ++i) code_ = (code_ << 8) | next();
  }
  unsigned bit(std::uint16_t& p) {
    const std::uint32_t bound = (range_ >> kProbBits) * p;
    unsigned b;
    if (code_ < bound) {
      range_ = bound;
      p = static_cast<std::uint16_t>(p + (((1u << kProbBits) - p) >> 5));
      b = 0;
    } else {
      code_ -= bound;
      range_ -= bound;
      p = static_cast<std::uint16_t>(p - (p >> 5));
      b = 1;
    }
    normalize();
    return b;
  }
  std::uint32_t uniform_small(std::uint32_t total) {
    range_ /= total;
    std::uint32_t v = code_ / range_;
    if (v >= total) {
      corrupt_ = true;
      v = total - 1;
    }
    code_ -= v * range_;
    normalize();
    return v;
  }
  std::uint32_t uniform(std::uint32_t total) {
    if (total <= (1u << 16)) return uniform_small(total);
    const std::uint32_t hi = uniform_small(((total - 1) >> 16) + 1);
    const std::uint32_t v = (hi << 16) | uniform_small(1u << 16);
    if (v >= total) {
      corrupt_ = true;
      return total - 1;
    }
    return v;
  }
  /// True when the decoder read past its input or met an impossible symbol.
  [[nodiscard]] bool failed() const { return overrun_ || corrupt_; }

 private:
  std::uint32_t next() {
    if (p_ == end_) {
      overrun_ = true;
      return 0;
    }
    return *p_++;
  }
  void normalize() {
    while (range_ < kTop) {
      range_ <<= 8;
      code_ = (code_ << 8) | next();
    }
  }
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  std::uint32_t code_ = 0;
  std::uint32_t range_ = 0xFFFFFFFFu;
  bool overrun_ = false;
  bool corrupt_ = false;
};

/// Adaptive code of an unsigned integer: its bit length (0..32) through a 6-level bit tree, then the two bits
/// under the leading one adaptively (per length), the rest uniformly.
struct UIntModel {
  std::array<std::uint16_t, 64> length_tree;
  std::array<std::array<std::uint16_t, 4>, 33> high;
  UIntModel() {
    length_tree.fill(kProbInit);
    for (auto& h : high) h.fill(kProbInit);
  }
  static unsigned length_of(std::uint32_t v) {
    unsigned n = 0;
    while (v != 0) {
      ++n;
      v >>= 1;
    }
    return n;
  }
  void encode(RangeEncoder& rc, std::uint32_t v) {
    const unsigned n = length_of(v);
    unsigned node = 1;
    for (int i = 5; i >= 0; --i) {
      const unsigned b = (n >> i) & 1u;
      rc.bit(length_tree[node], b);
      node = (node << 1) | b;
    }
    if (n <= 1) return;
    int rest = static_cast<int>(n) - 1;  // bits under the leading one
    unsigned ctx = 1;
    for (int k = 0; k < 2 && rest > 0; ++k) {
      --rest;
      const unsigned b = (v >> rest) & 1u;
      rc.bit(high[n][ctx], b);
      ctx = 2 + b;
    }
    if (rest > 0) {
      const std::uint32_t low = v & ((1u << rest) - 1u);
      if (rest <= 16) rc.uniform_small(low, 1u << rest);
      else rc.uniform(low, 1u << rest);
    }
  }
  std::uint32_t decode(RangeDecoder& rc) {
    unsigned node = 1;
    for (int i = 0; i < 6; ++i) node = (node << 1) | rc.bit(length_tree[node]);
    const unsigned n = node - 64;
    if (n == 0) return 0;
    if (n > 32) return 0xFFFFFFFFu;  // corrupt; the caller's range checks reject it
    std::uint32_t v = 1;
    int rest = static_cast<int>(n) - 1;
    unsigned ctx = 1;
    for (int k = 0; k < 2 && rest > 0; ++k) {
      --rest;
      const unsigned b = rc.bit(high[n][ctx]);
      v = (v << 1) | b;
      ctx = 2 + b;
    }
    if (rest > 0) {
      const std::uint32_t low = rest <= 16 ? rc.uniform_small(1u << rest) : rc.uniform(1u << rest);
      v = (v << rest) | low;
    }
    return v;
  }
};

inline std::uint32_t zigzag(std::int64_t v) {
  return static_cast<std::uint32_t>(v < 0 ? ((-v) << 1) - 1 : v << 1);
}
inline std::int64_t unzigzag(std::uint32_t u) {
  return (u & 1u) ? -static_cast<std::int64_t>((u + 1) >> 1) : static_cast<std::int64_t>(u >> 1);
}

}  // namespace meshlod::detail
