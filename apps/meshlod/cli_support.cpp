#include "cli_support.hpp"

#include <unistd.h>

#include <cstdio>
#include <iostream>

namespace meshlod::cli {

void add_common_flags(CLI::App& command, CommonOptions& options) {
  command.add_flag("--json", options.json, "Print one JSON object on stdout (keys in docs/CLI.md)");
  command.add_flag("-q,--quiet", options.quiet, "Print nothing but errors (and the JSON object with --json)");
}

void print_json(const Json& object) { std::cout << object.dump() << '\n'; }

void print_line(const CommonOptions& options, const std::string& line) {
  if (!options.quiet && !options.json) std::cout << line << '\n';
}

void print_warning(const CommonOptions& options, const std::string& line) {
  if (!options.quiet) std::cerr << "meshlod: warning: " << line << '\n';
}

Json to_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

IndexedMesh read_input(const std::string& path, const CommonOptions& options, bool keep_polygons) {
  ReadOptions read;
  read.keep_polygons = keep_polygons;
  read.warn = [&](const std::string& message) { print_warning(options, path + ": " + message); };
  return read_mesh(path, read);
}

void add_write_flags(CLI::App& command, WriteOptions& options) {
  command.add_flag_function(
      "--ascii", [&options](std::int64_t) { options.binary = false; }, "Write PLY and STL as text instead of binary");
  command.add_flag("--big-endian", options.big_endian, "Write binary PLY big-endian");
  command.add_option("--precision", options.precision, "Significant digits in text formats (0: shortest exact)")
      ->check(CLI::Range(0, 17));
}

ProgressBar::ProgressBar(const CommonOptions& options, std::string label)
    : enabled_(!options.quiet && isatty(STDERR_FILENO) != 0),
      label_(std::move(label)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() {
  if (drawn_) std::fprintf(stderr, "\r\033[K");
}

std::function<bool(double)> ProgressBar::callback() {
  return [this](double fraction) {
    draw(fraction);
    return true;
  };
}

void ProgressBar::draw(double fraction) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  // Only work that lasts: wait a second before the first draw, then redraw at most 10 times a second.
  if (now - start_ < std::chrono::seconds(1) || now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  drawn_ = true;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(std::clamp(fraction, 0.0, 1.0) * kWidth);
  std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%", label_.c_str(), filled, "##############################",
               kWidth - filled, "", static_cast<int>(fraction * 100));
  std::fflush(stderr);
}

}  // namespace meshlod::cli
