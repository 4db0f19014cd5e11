#pragma once

#include <chrono>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/io/mesh_io.hpp"

/// What every subcommand shares: the --json / --quiet flags, printing, the progress bar and exit codes.
namespace meshlod::cli {

using Json = nlohmann::ordered_json;

/// Exit codes, documented in docs/CLI.md.
enum ExitCode : int {
  kSuccess = 0,
  kFailure = 1,       ///< the command ran but its check failed (e.g. compare --max-hausdorff exceeded)
  kUsageError = 2,    ///< bad command line
  kIoError = 3,       ///< a file could not be read or written (missing, malformed, unwritable)
  kInvalidInput = 4,  ///< the mesh is unusable for the command (inconsistent, wrong topology)
  kCancelled = 5,     ///< interrupted
  kInternalError = 70,
};

/// Flags common to all subcommands.
struct CommonOptions {
  bool json = false;
  bool quiet = false;
};

/// Adds --json and --quiet to a subcommand.
void add_common_flags(CLI::App& command, CommonOptions& options);

/// Prints `object` as one line of JSON on stdout.
void print_json(const Json& object);

/// Prints a human-readable line on stdout unless quiet or json.
void print_line(const CommonOptions& options, const std::string& line);

/// Prints a remark on stderr unless quiet (reader warnings and the like).
void print_warning(const CommonOptions& options, const std::string& line);

Json to_json(const Vec3& v);

/// Reads a mesh file, passing reader warnings to print_warning. Throws IoError.
[[nodiscard]] IndexedMesh read_input(const std::string& path, const CommonOptions& options, bool keep_polygons = false);

/// Adds the output-encoding flags (--ascii, --big-endian, --precision) to a command that writes a mesh.
void add_write_flags(CLI::App& command, WriteOptions& options);

/// A progress bar on stderr, drawn only when stderr is a terminal, not quiet, and the work has lasted about a
/// second. Its callback takes a fraction in [0, 1] and always returns true (continue).
class ProgressBar {
 public:
  ProgressBar(const CommonOptions& options, std::string label);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  [[nodiscard]] std::function<bool(double)> callback();

 private:
  void draw(double fraction);

  bool enabled_;
  bool drawn_ = false;
  std::string label_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace meshlod::cli
