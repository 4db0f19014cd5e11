// meshlod terrain: raster height field -> triangle mesh (greedy Delaunay insertion or RTIN), and --check to
// verify any mesh against a raster. Documented in docs/TERRAIN.md.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <sys/resource.h>

#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/io/atomic_file.hpp"
#include "meshlod/terrain/greedy_insertion.hpp"
#include "meshlod/terrain/quantized_mesh.hpp"
#include "meshlod/terrain/rtin.hpp"
#include "meshlod/terrain/terrain_error.hpp"
#include "meshlod/terrain/tiled_terrain.hpp"

namespace meshlod::cli {
namespace {

struct TerrainOptions {
  CommonOptions common;
  std::string first, second;  // IN OUT, or MESH RASTER with --check
  bool check = false;
  std::optional<double> max_error;
  std::optional<std::size_t> faces;
  std::string method = "delaunay";
  std::string encoding;
  double z_scale = 1.0;
  double z_offset = 0.0;
  bool backfill = false;
  std::string sequence;
  std::string format;  // empty: by OUT's extension (.terrain -> quantized-mesh)
  bool normals = false;
  bool lon_lat = false;
  std::optional<std::size_t> tile_size;
  std::size_t threads = 0;
  WriteOptions write;
};

// The process's peak resident memory so far, MiB.
double peak_memory_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // KiB on Linux
}

bool is_quantized_mesh_path(const std::string& path) {
  return std::filesystem::path(path).extension() == ".terrain";
}

Json rectangle_json(const TileRectangle& r) {
  return {{"west", r.west}, {"south", r.south}, {"east", r.east}, {"north", r.north}, {"geographic", r.is_geographic}};
}

RasterReadOptions raster_options(const TerrainOptions& o) {
  RasterReadOptions r;
  if (o.encoding == "gray") r.encoding = RasterEncoding::gray;
  if (o.encoding == "mapbox") r.encoding = RasterEncoding::mapbox;
  if (o.encoding == "terrarium") r.encoding = RasterEncoding::terrarium;
  r.z_scale = o.z_scale;
  r.z_offset = o.z_offset;
  return r;
}

HeightField read_field(const std::string& path, const TerrainOptions& o) {
  HeightField field = read_height_field(path, raster_options(o));
  if (o.lon_lat) field.geo.is_geographic = true;
  if (o.backfill) {
    std::size_t side = 2;
    while (side + 1 < std::max(field.width(), field.height())) side *= 2;
    field = field.extended(side + 1, side + 1);
  }
  return field;
}

// The largest measured error that still meets `tolerance`. The error is measured by interpolating in the raster's
// world coordinates, so a tolerance the triangulation met exactly can measure a few ulps of the heights above it
// (5.0000000004 m on a DEM built at 5 m): that is rounding, not a broken promise. Computed once per command (the
// height range is a pass over the grid).
double allowed_error(double tolerance, const HeightField& field) {
  const auto [lo, hi] = field.height_range();
  return tolerance + 1e-9 * std::max({1.0, std::abs(lo), std::abs(hi), tolerance});
}

Json error_json(const TerrainErrorReport& r) {
  return {{"max_error", r.max_error},         {"rms_error", r.rms_error},
          {"mean_error", r.mean_error},       {"covered_samples", r.covered_samples},
          {"uncovered_samples", r.uncovered_samples}, {"nodata_samples", r.nodata_samples},
          {"worst_column", r.worst_column},   {"worst_row", r.worst_row}};
}

int run_check(const TerrainOptions& o) {
  const HeightField field = read_field(o.second, o);
  // A quantized-mesh tile carries no rectangle: it is taken to cover the raster's extent.
  const IndexedMesh mesh = is_quantized_mesh_path(o.first)
                               ? quantized_mesh_to_mesh(read_quantized_mesh(o.first), raster_rectangle(field))
                               : read_input(o.first, o.common);
  const TerrainErrorReport r = measure_terrain_error(mesh, field);
  const bool failed = o.max_error && r.max_error > allowed_error(*o.max_error, field);
  Json j;
  j["mesh"] = o.first;
  j["raster"] = o.second;
  j["width"] = field.width();
  j["height"] = field.height();
  j["faces"] = mesh.face_count();
  j["vertices"] = mesh.vertex_count();
  j.update(error_json(r));
  if (o.max_error) j["within_max_error"] = !failed;
  print_line(o.common, fmt::format("{} against {} ({} x {}): {} faces, max vertical error {:.6g} at column {}, "
                                   "row {}; RMS {:.6g}; {} samples uncovered, {} no-data",
                                   o.first, o.second, field.width(), field.height(), mesh.face_count(), r.max_error,
                                   r.worst_column, r.worst_row, r.rms_error, r.uncovered_samples, r.nodata_samples));
  if (o.common.json) print_json(j);
  return failed ? static_cast<int>(kFailure) : static_cast<int>(kSuccess);
}

// The smallest tolerance whose RTIN has at most `faces` triangles (bisection on count_faces, O(output) each).
double rtin_tolerance_for_faces(const RtinModel& model, std::size_t faces) {
  double lo = 0.0, hi = 1.0;
  while (model.count_faces(hi) > faces && hi < 1e12) hi *= 2.0;
  if (model.count_faces(lo) <= faces) return lo;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (model.count_faces(mid) <= faces ? hi : lo) = mid;
  }
  return hi;
}

// One triangulation of `field` at `tolerance` (or at --faces), with what the JSON reports about it.
struct TerrainBuild {
  IndexedMesh mesh;
  double tolerance = 0.0, bound = 0.0, time_ms = 0.0;
  std::string stop_reason;
  std::size_t tiles_x = 1, tiles_y = 1, rounds = 1;
};

TerrainBuild build_terrain(const HeightField& field, const TerrainOptions& o, double tolerance) {
  TerrainBuild b;
  b.tolerance = tolerance;
  if (o.tile_size) {
    TiledTerrainSettings settings;
    settings.method = o.method == "delaunay" ? TerrainMethod::delaunay : TerrainMethod::quadtree;
    settings.max_error = tolerance;
    settings.tile_size = *o.tile_size;
    settings.threads = o.threads;
    TiledTerrainResult result = tiled_triangulate(field, settings);
    b.mesh = std::move(result.mesh);
    b.time_ms = result.time_ms;
    b.bound = result.bound;
    b.stop_reason = "max_error";
    b.tiles_x = result.tiles_x;
    b.tiles_y = result.tiles_y;
    b.rounds = result.rounds;
  } else if (o.method == "delaunay") {
    GreedySettings settings;
    settings.max_error = o.max_error ? tolerance : 0.0;
    settings.max_faces = o.faces.value_or(0);
    settings.keep_sequence = !o.sequence.empty();
    GreedyResult result = greedy_insertion(field, settings);
    if (!o.sequence.empty()) result.sequence.save(o.sequence);
    b.mesh = std::move(result.mesh);
    b.time_ms = result.time_ms;
    b.bound = result.max_error;
    b.stop_reason = stop_reason_name(result.stop_reason);
  } else {
    const auto start = std::chrono::steady_clock::now();
    // --faces searches over tolerances, which needs the exact model; one tolerance builds faster.
    const RtinModel model = o.faces ? RtinModel(field) : RtinModel(field, RtinBorderErrors{}, tolerance);
    if (o.faces) b.tolerance = rtin_tolerance_for_faces(model, *o.faces);
    b.mesh = model.extract(b.tolerance, &b.bound);
    b.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    b.stop_reason = o.faces ? "max_faces" : "max_error";
  }
  return b;
}

int run_build(const TerrainOptions& o) {
  if (o.max_error.has_value() == o.faces.has_value()) {
    std::fputs("meshlod terrain: give exactly one of --max-error and --faces\n", stderr);
    return static_cast<int>(kUsageError);
  }
  if (o.tile_size && (o.faces || !o.sequence.empty())) {
    std::fputs("meshlod terrain: --tile-size works with --max-error, without --faces and --sequence\n", stderr);
    return static_cast<int>(kUsageError);
  }
  const bool quantized = o.format == "quantized-mesh" || (o.format.empty() && is_quantized_mesh_path(o.second));
  if (o.normals && !quantized) {
    std::fputs("meshlod terrain: --normals is for quantized-mesh output (a .terrain OUT or --format quantized-mesh)\n",
               stderr);
    return static_cast<int>(kUsageError);
  }
  const HeightField field = read_field(o.first, o);
  const TileRectangle rectangle = raster_rectangle(field);
  const std::clock_t cpu_start = std::clock();
  const auto cpu_elapsed_ms = [&] { return 1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC; };
  TerrainBuild b = build_terrain(field, o, o.max_error.value_or(0.0));
  const double triangulation_cpu_ms = cpu_elapsed_ms();
  const double allowed = o.max_error ? allowed_error(*o.max_error, field) : 0.0;
  double time_ms = b.time_ms, cpu_ms = 0.0;
  IndexedMesh mesh;
  TerrainErrorReport r;  // of the output as written
  if (quantized) {
    // Quantization moves every vertex by up to half a step, which on steep slopes adds error the triangulation did
    // not see. That excess hardly depends on the triangulation, so a tile over the tolerance is built again with
    // the tolerance lowered by the excess measured (a few rounds at most), and the promise holds for the tile.
    const auto [lo, hi] = field.height_range();
    const QuantizedMeshSettings encoding{
        .rectangle = rectangle, .min_height = lo, .max_height = hi, .vertex_normals = o.normals};
    std::string bytes;
    for (int round = 0;; ++round) {
      bytes = encode_quantized_mesh(b.mesh, encoding);
      mesh = quantized_mesh_to_mesh(
          decode_quantized_mesh({reinterpret_cast<const std::byte*>(bytes.data()), bytes.size()}, o.second),
          rectangle);
      r = measure_terrain_error(mesh, field);
      if (!o.max_error || r.max_error <= allowed) break;
      const double excess = r.max_error - *o.max_error;
      if (round == 3 || b.tolerance - excess <= 0.0) break;
      b = build_terrain(field, o, b.tolerance - excess);
      time_ms += b.time_ms;
    }
    cpu_ms = cpu_elapsed_ms();
    write_file_atomically(o.second, bytes);
  } else {
    mesh = std::move(b.mesh);
    cpu_ms = cpu_elapsed_ms();
    write_mesh(mesh, o.second, o.write);
    r = measure_terrain_error(mesh, field);
  }
  const std::string& stop_reason = b.stop_reason;
  const double bound = b.bound;

  Json j;
  j["input"] = o.first;
  j["output"] = o.second;
  j["method"] = o.method;
  j["format"] = quantized ? "quantized-mesh" : "mesh";
  if (quantized) j["rectangle"] = rectangle_json(rectangle);
  j["width"] = field.width();
  j["height"] = field.height();
  j["faces"] = mesh.face_count();
  j["vertices"] = mesh.vertex_count();
  j["max_error"] = r.max_error;
  j["rms_error"] = r.rms_error;
  j["mean_error"] = r.mean_error;
  j["uncovered_samples"] = r.uncovered_samples;
  j["tolerance"] = o.max_error ? Json(*o.max_error) : Json(nullptr);
  j["build_tolerance"] = b.tolerance;  // below `tolerance` where a quantized-mesh tile needed rebuilding
  j["bound"] = bound;
  j["stop_reason"] = stop_reason;
  j["time_ms"] = time_ms;
  j["cpu_ms"] = cpu_ms;
  j["triangulation_cpu_ms"] = triangulation_cpu_ms;
  if (!o.sequence.empty()) j["sequence"] = o.sequence;
  if (o.tile_size) {
    j["tile_size"] = *o.tile_size;
    j["tiles"] = b.tiles_x * b.tiles_y;
    j["tiles_x"] = b.tiles_x;
    j["tiles_y"] = b.tiles_y;
    if (o.method == "quadtree") j["border_rounds"] = b.rounds;
  }
  j["peak_memory_mib"] = peak_memory_mib();
  print_line(o.common, fmt::format("{} ({} x {}) -> {}: {} faces, {} vertices in {:.1f} ms ({}; stopped: {})", o.first,
                                   field.width(), field.height(), o.second, mesh.face_count(), mesh.vertex_count(),
                                   time_ms, o.method, stop_reason));
  print_line(o.common, fmt::format("  verified vertical error: max {:.6g}, RMS {:.6g} (height units)", r.max_error,
                                   r.rms_error));
  if (o.common.json) print_json(j);
  // A tile whose quantization alone moves the surface by more than the tolerance is written (it is the closest
  // meshlod can do), but the promise of --max-error failed and scripts must see it.
  if (quantized && o.max_error && r.max_error > allowed) {
    std::fputs(fmt::format("meshlod terrain: {} measures a maximum error of {:.9g}, {:.3g} over the tolerance {:.9g}: "
                           "quantizing the tile's x, y alone moves the surface by more\n",
                           o.second, r.max_error, r.max_error - *o.max_error, *o.max_error)
                   .c_str(),
               stderr);
    return static_cast<int>(kFailure);
  }
  return static_cast<int>(kSuccess);
}

}  // namespace

Action add_terrain_command(CLI::App& app) {
  auto o = std::make_shared<TerrainOptions>();
  CLI::App* command = app.add_subcommand(
      "terrain", "Triangulate a raster height field (PNG, terrain-RGB, Terrarium, ESRI .asc), or --check a mesh");
  command->add_option("IN", o->first, "Input raster (with --check: the mesh to verify)")->required();
  command->add_option("OUT", o->second, "Output mesh file (with --check: the raster)")->required();
  add_write_flags(*command, o->write);
  command->add_flag("--check", o->check, "Verify the mesh IN against the raster OUT: max and RMS vertical error");
  command->add_option("--max-error", o->max_error,
                      "Maximum vertical error, in height units (with --check: fail with exit code 1 above it)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--faces", o->faces, "Triangle budget (at most this many faces)")->check(CLI::PositiveNumber);
  command->add_option("--method", o->method, "delaunay (greedy insertion) or quadtree (RTIN, (2^k+1)^2 grids)")
      ->check(CLI::IsMember({"delaunay", "quadtree"}));
  command->add_option("--encoding", o->encoding, "PNG height encoding (default gray; .asc files are read as text)")
      ->check(CLI::IsMember({"gray", "mapbox", "terrarium"}));
  command->add_option("--z-scale", o->z_scale, "Height = decoded value * S + O");
  command->add_option("--z-offset", o->z_offset, "Height = decoded value * S + O");
  command->add_flag("--backfill", o->backfill,
                    "Extend the grid to the next (2^k+1)^2 square by repeating the last row and column");
  command->add_option("--sequence", o->sequence, "delaunay: also save the multiresolution insertion sequence here");
  command->add_option("--format", o->format, "mesh (any meshlod format, by extension) or quantized-mesh (Cesium "
                                              "terrain tile; the default for a .terrain OUT)")
      ->check(CLI::IsMember({"mesh", "quantized-mesh"}));
  command->add_flag("--normals", o->normals, "quantized-mesh: add the oct-encoded vertex normals extension");
  command->add_option("--tile-size", o->tile_size,
                      "Triangulate in square tiles of N cells with seamless borders, welded into one mesh (large "
                      "rasters; quadtree: a power of two dividing the grid's cells)")
      ->check(CLI::Range(std::size_t{2}, std::size_t{1} << 20));
  command->add_option("--threads", o->threads, "Worker threads for --tile-size (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--lon-lat", o->lon_lat,
                    "The raster's x, y are WGS84 longitude/latitude degrees (quantized-mesh header on the globe)");
  add_common_flags(*command, o->common);
  return [o] { return o->check ? run_check(*o) : run_build(*o); };
}

}  // namespace meshlod::cli
