// Raster readers: PNG (gray, Mapbox terrain-RGB, Terrarium) through stb_image, and a hand-written ESRI ASCII grid
// parser. Every reader checks the declared size against RasterReadOptions::max_samples (and, for text, against
// what the file can possibly hold) before allocating.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <string_view>

#include <fmt/format.h>

#include "io/detail/file_buffer.hpp"
#include "meshlod/io/atomic_file.hpp"
#include "meshlod/terrain/height_field.hpp"
#include "terrain/detail/raster_gdal.hpp"

// stb_image's functions are made static to this file so that another module defining STB_IMAGE_IMPLEMENTATION
// cannot collide with it at link time.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_NO_STDIO
#define STBI_FAILURE_USERMSG
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#endif
#if __has_include(<stb/stb_image.h>)
#include <stb/stb_image.h>
#else
#include <stb_image.h>
#endif
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace meshlod {
namespace {

bool has_png_magic(std::span<const std::byte> data) {
  static constexpr unsigned char kMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return data.size() >= 8 && std::memcmp(data.data(), kMagic, 8) == 0;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// ---------------------------------------------------------------------------------------------------------------
// PNG

struct StbFree {
  void operator()(void* p) const { stbi_image_free(p); }
};

HeightField read_png(std::span<const std::byte> data, const std::string& name, const RasterReadOptions& options,
                     RasterEncoding encoding) {
  if (!has_png_magic(data)) throw IoError(name, {.line = {}, .byte_offset = 0}, "not a PNG file (bad signature)");
  if (data.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw IoError(name, {}, "PNG file larger than 2 GiB");
  }
  const auto* bytes = reinterpret_cast<const stbi_uc*>(data.data());
  const int length = static_cast<int>(data.size());
  int w = 0, h = 0, channels = 0;
  if (stbi_info_from_memory(bytes, length, &w, &h, &channels) == 0) {
    throw IoError(name, {}, fmt::format("unreadable PNG header: {}", stbi_failure_reason()));
  }
  if (w <= 0 || h <= 0) throw IoError(name, {}, "PNG has no pixels");
  const std::uint64_t samples = static_cast<std::uint64_t>(w) * static_cast<std::uint64_t>(h);
  if (samples > options.max_samples) {
    throw IoError(name, {}, fmt::format("PNG of {} x {} samples exceeds the limit of {}", w, h, options.max_samples));
  }
  const bool is_16 = stbi_is_16_bit_from_memory(bytes, length) != 0;
  const bool has_alpha = channels == 2 || channels == 4;
  if ((encoding == RasterEncoding::mapbox || encoding == RasterEncoding::terrarium) && channels < 3) {
    throw IoError(name, {}, fmt::format("{} encoding needs an RGB PNG, this one has {} channel(s)",
                                        encoding_name(encoding), channels));
  }
  if ((encoding == RasterEncoding::mapbox || encoding == RasterEncoding::terrarium) && is_16) {
    throw IoError(name, {}, fmt::format("{} encoding needs 8-bit channels, this PNG has 16", encoding_name(encoding)));
  }

  HeightField field(static_cast<std::size_t>(w), static_cast<std::size_t>(h));
  field.geo = GeoReference{.origin_x = 0.0, .origin_y = 0.0, .cell_x = 1.0, .cell_y = -1.0};
  int got_w = 0, got_h = 0, got_channels = 0;
  const double scale = options.z_scale, offset = options.z_offset;
  const std::size_t n = field.size();
  auto heights = field.heights();
  if (is_16) {
    std::unique_ptr<stbi_us, StbFree> pixels(
        stbi_load_16_from_memory(bytes, length, &got_w, &got_h, &got_channels, 0));
    if (!pixels || got_w != w || got_h != h) {
      throw IoError(name, {}, fmt::format("corrupt PNG data: {}", stbi_failure_reason()));
    }
    for (std::size_t i = 0; i < n; ++i) {
      const stbi_us* p = pixels.get() + i * static_cast<std::size_t>(got_channels);
      heights[i] = p[0] * scale + offset;
    }
    if (has_alpha) {
      for (std::size_t i = 0; i < n; ++i) {
        if (pixels.get()[i * static_cast<std::size_t>(got_channels) + static_cast<std::size_t>(got_channels - 1)] ==
            0) {
          field.set_valid(i % field.width(), i / field.width(), false);
        }
      }
    }
    return field;
  }
  std::unique_ptr<stbi_uc, StbFree> pixels(stbi_load_from_memory(bytes, length, &got_w, &got_h, &got_channels, 0));
  if (!pixels || got_w != w || got_h != h) {
    throw IoError(name, {}, fmt::format("corrupt PNG data: {}", stbi_failure_reason()));
  }
  const auto stride = static_cast<std::size_t>(got_channels);
  for (std::size_t i = 0; i < n; ++i) {
    const stbi_uc* p = pixels.get() + i * stride;
    double value = 0.0;
    switch (encoding) {
      case RasterEncoding::mapbox: value = -10000.0 + (p[0] * 65536.0 + p[1] * 256.0 + p[2]) * 0.1; break;
      case RasterEncoding::terrarium: value = p[0] * 256.0 + p[1] + p[2] / 256.0 - 32768.0; break;
      default: value = p[0]; break;
    }
    heights[i] = value * scale + offset;
  }
  if (has_alpha) {
    for (std::size_t i = 0; i < n; ++i) {
      if (pixels.get()[i * stride + stride - 1] == 0) field.set_valid(i % field.width(), i / field.width(), false);
    }
  }
  return field;
}

// ---------------------------------------------------------------------------------------------------------------
// ESRI ASCII grid
//
//   ncols 4            header: keyword value, one per line, any order, case-insensitive;
//   nrows 3            xllcorner|xllcenter, yllcorner|yllcenter, cellsize (or dx and dy), NODATA_value optional
//   xllcorner 0.0
//   yllcorner 0.0
//   cellsize 10
//   NODATA_value -9999
//   1 2 3 4            nrows lines of ncols numbers, northernmost row first (line breaks are not significant)

class TextCursor {
 public:
  TextCursor(std::string_view text, const std::string& name) : text_(text), name_(name) {}

  // Skips blanks and line breaks, counting lines. Returns false at the end.
  bool skip_space() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') {
        return true;
      }
      ++pos_;
    }
    return false;
  }
  std::string_view token() {
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    return text_.substr(begin, pos_ - begin);
  }
  [[nodiscard]] char peek() const { return text_[pos_]; }
  [[nodiscard]] std::size_t line() const { return line_; }
  [[nodiscard]] std::size_t remaining() const { return text_.size() - pos_; }
  [[noreturn]] void fail(const std::string& reason) const { fail_at(line_, reason); }
  [[noreturn]] void fail_at(std::size_t line, const std::string& reason) const {
    throw IoError(name_, {.line = line, .byte_offset = {}}, reason);
  }

  double number(std::string_view tok, std::string_view what) const {
    double value = 0.0;
    const char* first = tok.data();
    const char* last = tok.data() + tok.size();
    if (!tok.empty() && *first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || ptr != last || tok.empty()) {
      fail(fmt::format("{}: '{}' is not a number", what, tok.substr(0, 40)));
    }
    if (!std::isfinite(value)) fail(fmt::format("{}: '{}' is not finite", what, tok.substr(0, 40)));
    return value;
  }

 private:
  std::string_view text_;
  const std::string& name_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
};

bool starts_numeric(char c) { return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.'; }

HeightField read_ascii_grid(std::span<const std::byte> data, const std::string& name,
                            const RasterReadOptions& options) {
  const std::string_view text(reinterpret_cast<const char*>(data.data()), data.size());
  TextCursor in(text, name);
  std::optional<double> ncols, nrows, xll, yll, cellsize, dx, dy, nodata;
  bool x_is_center = false, y_is_center = false;
  while (in.skip_space() && !starts_numeric(in.peek())) {
    const std::string key = lower(in.token());
    const std::size_t key_line = in.line();
    if (!in.skip_space() || in.line() != key_line) {
      in.fail_at(key_line, fmt::format("header keyword '{}' has no value", key.substr(0, 40)));
    }
    const std::string_view value_token = in.token();
    const double value = in.number(value_token, key);
    auto set = [&](std::optional<double>& slot) {
      if (slot) in.fail(fmt::format("header keyword '{}' given twice", key));
      slot = value;
    };
    auto set_count = [&](std::optional<double>& slot) {
      if (value < 1 || value != std::floor(value) || value > 1e12) {
        in.fail(fmt::format("{} must be a positive integer", key));
      }
      set(slot);
    };
    if (key == "ncols") set_count(ncols);
    else if (key == "nrows") set_count(nrows);
    else if (key == "xllcorner") set(xll);
    else if (key == "xllcenter") { set(xll); x_is_center = true; }
    else if (key == "yllcorner") set(yll);
    else if (key == "yllcenter") { set(yll); y_is_center = true; }
    else if (key == "cellsize") set(cellsize);
    else if (key == "dx") set(dx);
    else if (key == "dy") set(dy);
    else if (key == "nodata_value") set(nodata);
    else in.fail(fmt::format("unknown header keyword '{}'", key.substr(0, 40)));
  }
  if (!ncols || !nrows) in.fail("header lacks ncols or nrows");
  if (!xll || !yll) in.fail("header lacks xllcorner/xllcenter or yllcorner/yllcenter");
  if (!cellsize && !(dx && dy)) in.fail("header lacks cellsize (or dx and dy)");
  const auto w = static_cast<std::uint64_t>(*ncols);
  const auto h = static_cast<std::uint64_t>(*nrows);
  const double step_x = cellsize ? *cellsize : *dx;
  const double step_y = cellsize ? *cellsize : *dy;
  if (!(step_x > 0) || !(step_y > 0)) in.fail("cell size must be positive");
  if (w > options.max_samples / h) {
    in.fail(fmt::format("grid of {} x {} samples exceeds the limit of {}", w, h, options.max_samples));
  }
  // Every sample takes at least two bytes ("0 "), so a header may not promise more than the file can hold.
  if (w * h > in.remaining() / 2 + 1) {
    in.fail(fmt::format("header declares {} x {} samples but only {} bytes follow", w, h, in.remaining()));
  }

  HeightField field(static_cast<std::size_t>(w), static_cast<std::size_t>(h));
  // Row 0 is the north edge; sample centres sit half a cell inside the lower-left corner.
  const double x0 = *xll + (x_is_center ? 0.0 : 0.5 * step_x);
  const double y_south = *yll + (y_is_center ? 0.0 : 0.5 * step_y);
  field.geo = GeoReference{.origin_x = x0,
                           .origin_y = y_south + static_cast<double>(h - 1) * step_y,
                           .cell_x = step_x,
                           .cell_y = -step_y};
  auto heights = field.heights();
  for (std::size_t i = 0; i < heights.size(); ++i) {
    if (!in.skip_space()) {
      in.fail(fmt::format("truncated: expected {} samples, found {}", heights.size(), i));
    }
    const double v = in.number(in.token(), fmt::format("sample {} (row {}, column {})", i, i / w, i % w));
    if (nodata && v == *nodata) {
      field.set_valid(i % w, i / w, false);
    } else {
      heights[i] = v * options.z_scale + options.z_offset;
    }
  }
  if (in.skip_space()) in.fail(fmt::format("unexpected content after the {} samples", heights.size()));
  return field;
}

// An ESRI grid keeps its coordinate system in a sidecar .prj file (WKT). A geographic one (GEOGCS in ESRI's
// WKT 1, GEOGCRS or GEOGRAPHICCRS in WKT 2) makes x, y longitude/latitude degrees; anything else, or no sidecar,
// leaves them in the grid's own units. Only the first keyword is read, so the size of the sidecar does not matter.
bool sidecar_prj_is_geographic(const std::filesystem::path& grid) {
  for (const char* ext : {".prj", ".PRJ"}) {
    std::filesystem::path prj = grid;
    prj.replace_extension(ext);
    std::ifstream in(prj, std::ios::binary);
    if (!in) continue;
    char head[64] = {};
    in.read(head, sizeof head - 1);
    std::string_view text(head, static_cast<std::size_t>(in.gcount()));
    if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // a UTF-8 byte order mark
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
    std::string keyword;
    for (const char c : text) {
      if (!std::isalpha(static_cast<unsigned char>(c))) break;
      keyword += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    }
    return keyword == "GEOGCS" || keyword == "GEOGCRS" || keyword == "GEOGRAPHICCRS";
  }
  return false;
}

}  // namespace

HeightField read_height_field_from_memory(std::span<const std::byte> data, const std::string& name_for_errors,
                                          const RasterReadOptions& options) {
  RasterEncoding encoding = options.encoding;
  if (encoding == RasterEncoding::automatic) {
    encoding = has_png_magic(data) ? RasterEncoding::gray : RasterEncoding::ascii_grid;
  }
  if (data.empty()) throw IoError(name_for_errors, {}, "empty file");
  if (encoding == RasterEncoding::ascii_grid) return read_ascii_grid(data, name_for_errors, options);
  return read_png(data, name_for_errors, options, encoding);
}

HeightField read_height_field(const std::filesystem::path& path, const RasterReadOptions& options) {
  const io_detail::FileBuffer buffer = io_detail::FileBuffer::read(path);
  RasterReadOptions resolved = options;
  if (resolved.encoding == RasterEncoding::automatic) {
    const std::string ext = lower(path.extension().string());
    if (ext == ".asc") {
      resolved.encoding = RasterEncoding::ascii_grid;
    } else if (ext == ".png" || has_png_magic(buffer.bytes())) {
      resolved.encoding = RasterEncoding::gray;
    } else {
#ifdef MESHLOD_HAVE_GDAL
      return terrain_detail::read_gdal_raster(path, options);
#else
      throw IoError(path.string(), {},
                    "unknown raster format (expected .png or .asc; GeoTIFF and other GDAL rasters need meshlod "
                    "built with GDAL: install libgdal-dev and reconfigure)");
#endif
    }
  }
  HeightField field = read_height_field_from_memory(buffer.bytes(), path.string(), resolved);
  if (resolved.encoding == RasterEncoding::ascii_grid && sidecar_prj_is_geographic(path)) {
    field.geo.is_geographic = true;
  }
  return field;
}

void write_ascii_grid(const HeightField& field, const std::filesystem::path& path) {
  if (field.empty()) throw InvalidInput("write_ascii_grid: empty height field");
  if (std::abs(std::abs(field.geo.cell_x) - std::abs(field.geo.cell_y)) > 1e-12 * std::abs(field.geo.cell_x)) {
    throw InvalidInput("write_ascii_grid: ASCII grids need square cells");
  }
  const double cell = std::abs(field.geo.cell_x);
  const double south_row = field.geo.cell_y < 0 ? static_cast<double>(field.height() - 1) : 0.0;
  std::string out = fmt::format("ncols {}\nnrows {}\nxllcenter {:.17g}\nyllcenter {:.17g}\ncellsize {:.17g}\n",
                                field.width(), field.height(), field.geo.x(0), field.geo.y(south_row), cell);
  const bool has_nodata = !field.is_complete();
  if (has_nodata) out += "NODATA_value -99999\n";
  for (std::size_t y = 0; y < field.height(); ++y) {
    for (std::size_t x = 0; x < field.width(); ++x) {
      if (x) out += ' ';
      if (field.is_valid(x, y)) {
        fmt::format_to(std::back_inserter(out), "{}", field.at(x, y));
      } else {
        out += "-99999";
      }
    }
    out += '\n';
  }
  write_file_atomically(path, out);
}

}  // namespace meshlod
