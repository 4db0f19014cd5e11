// Writes a binary PLY of a fine, bumpy closed torus with about N triangles, streamed straight to disk (a 4 MiB
// buffer: memory does not grow with N), for the out-of-core benchmark (bench/out_of_core.sh).
//
//   make_big_ply OUT.ply TRIANGLES [--big-endian]
//
// The torus is a grid of M × m quads (M ≈ 3m, 2 triangles each; TRIANGLES rounded to 2·M·m), positions float,
// faces "list uchar int". The tube radius carries a few sine bumps and a small hash noise, so that the surface has
// detail at every scale a simplifier keeps. Self-contained (no meshlod): `c++ -O2 -std=c++20 make_big_ply.cpp`.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

class Output {
 public:
  Output(const char* path, bool big_endian) : file_(std::fopen(path, "wb")), swap_(big_endian != (std::endian::native == std::endian::big)) {
    if (file_ == nullptr) {
      std::perror(path);
      std::exit(1);
    }
    buffer_.reserve(kBuffer);
  }
  ~Output() {
    flush();
    if (std::fclose(file_) != 0) {
      std::perror("close");
      std::exit(1);
    }
  }
  void text(const std::string& s) { bytes(s.data(), s.size()); }
  template <typename T>
  void value(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (swap_) {
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    bytes(b, sizeof(T));
  }

 private:
  static constexpr std::size_t kBuffer = std::size_t{4} << 20;
  void bytes(const void* p, std::size_t n) {
    if (buffer_.size() + n > kBuffer) flush();
    const auto* c = static_cast<const unsigned char*>(p);
    buffer_.insert(buffer_.end(), c, c + n);
  }
  void flush() {
    if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
      std::perror("write");
      std::exit(1);
    }
    buffer_.clear();
  }
  std::FILE* file_;
  bool swap_;
  std::vector<unsigned char> buffer_;
};

// A deterministic value in [-1, 1] per grid vertex.
double noise(std::uint64_t i, std::uint64_t j) {
  std::uint64_t h = (i * 0x9E3779B97F4A7C15ull) ^ (j * 0xC2B2AE3D27D4EB4Full);
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return static_cast<double>(h >> 11) / static_cast<double>(std::uint64_t{1} << 52) - 1.0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: make_big_ply OUT.ply TRIANGLES [--big-endian]\n");
    return 2;
  }
  const double triangles = std::strtod(argv[2], nullptr);
  const bool big_endian = argc > 3 && std::string(argv[3]) == "--big-endian";
  const auto minor = static_cast<std::uint64_t>(std::max(3.0, std::round(std::sqrt(triangles / 6.0))));
  const auto major = static_cast<std::uint64_t>(std::max(3.0, std::round(triangles / (2.0 * static_cast<double>(minor)))));
  const std::uint64_t nv = major * minor, nf = 2 * nv;
  if (nv >= (std::uint64_t{1} << 31)) {
    std::fprintf(stderr, "too many vertices for int indices\n");
    return 2;
  }
  Output out(argv[1], big_endian);
  out.text("ply\nformat " + std::string(big_endian ? "binary_big_endian" : "binary_little_endian") +
           " 1.0\ncomment bumpy torus by bench/make_big_ply\nelement vertex " + std::to_string(nv) +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " + std::to_string(nf) +
           "\nproperty list uchar int vertex_indices\nend_header\n");
  const double pi = std::acos(-1.0);
  const double big_r = 1.0, small_r = 0.35;
  for (std::uint64_t i = 0; i < major; ++i) {
    const double u = 2 * pi * static_cast<double>(i) / static_cast<double>(major);
    for (std::uint64_t j = 0; j < minor; ++j) {
      const double v = 2 * pi * static_cast<double>(j) / static_cast<double>(minor);
      const double r = small_r * (1.0 + 0.08 * std::sin(7 * u) * std::sin(5 * v) + 0.03 * std::sin(40 * u + 3 * v) +
                                  0.002 * noise(i, j));
      const double ring = big_r + r * std::cos(v);
      out.value(static_cast<float>(ring * std::cos(u)));
      out.value(static_cast<float>(ring * std::sin(u)));
      out.value(static_cast<float>(r * std::sin(v)));
    }
  }
  for (std::uint64_t i = 0; i < major; ++i) {
    const std::uint64_t i1 = (i + 1) % major;
    for (std::uint64_t j = 0; j < minor; ++j) {
      const std::uint64_t j1 = (j + 1) % minor;
      const auto a = static_cast<std::int32_t>(i * minor + j), b = static_cast<std::int32_t>(i1 * minor + j);
      const auto c = static_cast<std::int32_t>(i1 * minor + j1), d = static_cast<std::int32_t>(i * minor + j1);
      out.value(std::uint8_t{3}), out.value(a), out.value(b), out.value(c);
      out.value(std::uint8_t{3}), out.value(a), out.value(c), out.value(d);
    }
  }
  std::printf("%llu vertices, %llu triangles\n", static_cast<unsigned long long>(nv), static_cast<unsigned long long>(nf));
  return 0;
}
