// A large synthetic height field for bench/terrain_large.sh: ridged fractal value noise (10 octaves, lattice 4096
// down to 8 samples) as a 16-bit grayscale PNG written row by row, so a 16,385^2 raster needs no memory beyond a row.
// Usage: ridged_raster OUT.png [SIDE=16385]. Deterministic (the lattice values are a hash of their position).
#include <png.h>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>
static double lattice(long x, long y, int o) {
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^ static_cast<std::uint64_t>(o) * 0x165667B19E3779F9ull;
  h ^= h >> 33; h *= 0xff51afd7ed558ccdull; h ^= h >> 33; h *= 0xc4ceb9fe1a85ec53ull; h ^= h >> 33;
  return static_cast<double>(h >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}
static double noise(double x, double y, int o) {
  const long ix = static_cast<long>(std::floor(x)), iy = static_cast<long>(std::floor(y));
  double fx = x - ix, fy = y - iy;
  fx = fx * fx * (3 - 2 * fx); fy = fy * fy * (3 - 2 * fy);
  const double a = lattice(ix, iy, o), b = lattice(ix + 1, iy, o), c = lattice(ix, iy + 1, o), d = lattice(ix + 1, iy + 1, o);
  return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
}
int main(int argc, char** argv) {
  const long n = argc > 2 ? std::atol(argv[2]) : 16385;
  FILE* f = std::fopen(argv[1], "wb");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_compression_level(png, 1);
  png_set_IHDR(png, info, n, n, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  std::vector<unsigned char> row(2 * n);
  for (long y = 0; y < n; ++y) {
    for (long x = 0; x < n; ++x) {
      double z = 0, amp = 1, freq = 1.0 / 4096.0, weight = 1;
      for (int o = 0; o < 10; ++o) {
        double r = 1.0 - std::abs(noise(x * freq, y * freq, o));  // ridged
        r *= r * weight;
        weight = std::min(1.0, std::max(0.0, r * 2));
        z += r * amp;
        amp *= 0.5;
        freq *= 2;
      }
      const long v = std::lround(std::min(65535.0, std::max(0.0, z * 32000.0)));
      row[2 * x] = static_cast<unsigned char>(v >> 8);
      row[2 * x + 1] = static_cast<unsigned char>(v & 255);
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  std::fclose(f);
}
