#include "meshlod/terrain/height_field.hpp"

#include <algorithm>
#include <limits>

#include <fmt/format.h>

namespace meshlod {

HeightField::HeightField(std::size_t width, std::size_t height, double fill) : width_(width), height_(height) {
  if (width == 0 || height == 0) throw InvalidInput("HeightField: width and height must be positive");
  if (width > std::numeric_limits<std::size_t>::max() / height) throw InvalidInput("HeightField: size overflows");
  heights_.assign(width * height, fill);
}

void HeightField::set_valid(std::size_t x, std::size_t y, bool is_valid_sample) {
  if (valid_.empty()) {
    if (is_valid_sample) return;
    valid_.assign(heights_.size(), 1);
  }
  valid_[y * width_ + x] = is_valid_sample ? 1 : 0;
  if (!is_valid_sample) heights_[y * width_ + x] = 0.0;
}

std::size_t HeightField::invalid_count() const {
  return static_cast<std::size_t>(std::count(valid_.begin(), valid_.end(), std::uint8_t{0}));
}

std::pair<HeightField::Height, HeightField::Height> HeightField::height_range() const {
  Height lo = std::numeric_limits<Height>::infinity();
  Height hi = -lo;
  for (std::size_t i = 0; i < heights_.size(); ++i) {
    if (!valid_.empty() && valid_[i] == 0) continue;
    lo = std::min(lo, heights_[i]);
    hi = std::max(hi, heights_[i]);
  }
  if (lo > hi) return {0.0, 0.0};
  return {lo, hi};
}

HeightField HeightField::extended(std::size_t new_width, std::size_t new_height) const {
  if (new_width < width_ || new_height < height_) throw InvalidInput("HeightField::extended: cannot shrink");
  HeightField out(new_width, new_height);
  out.geo = geo;
  for (std::size_t y = 0; y < new_height; ++y) {
    const std::size_t sy = std::min(y, height_ - 1);
    for (std::size_t x = 0; x < new_width; ++x) {
      const std::size_t sx = std::min(x, width_ - 1);
      out.at(x, y) = at(sx, sy);
      if (!is_valid(sx, sy)) out.set_valid(x, y, false);
    }
  }
  return out;
}

const char* encoding_name(RasterEncoding encoding) {
  switch (encoding) {
    case RasterEncoding::automatic: return "automatic";
    case RasterEncoding::gray: return "gray";
    case RasterEncoding::mapbox: return "mapbox";
    case RasterEncoding::terrarium: return "terrarium";
    case RasterEncoding::ascii_grid: return "ascii_grid";
  }
  return "unknown";
}

}  // namespace meshlod
