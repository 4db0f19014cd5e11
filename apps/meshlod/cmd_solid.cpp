#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/metrics/self_intersections.hpp"
#include "meshlod/solid/reconstruct_solid.hpp"

namespace meshlod::cli {
namespace {

/// The file of level k when several levels are written: OUT with "_<k>" before its extension (".off" when OUT has
/// none).
std::string level_path(const std::string& prefix, int level) {
  const std::filesystem::path path(prefix);
  const std::string extension = path.has_extension() ? path.extension().string() : ".off";
  std::filesystem::path stem = path;
  if (path.has_extension()) stem.replace_extension();
  return fmt::format("{}_{}{}", stem.string(), level, extension);
}

}  // namespace

Action add_solid_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    int depth = 0;
    std::vector<int> levels;
    std::string method = "mc";
    std::size_t samples = 0;
    int threads = 0;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand(
      "solid", "Multiresolution approximation of a closed solid by an octree, with a guaranteed error bound");
  command->add_option("IN", options->input, "Input mesh: a closed solid (triangles or polygons)")->required();
  command->add_option("OUT", options->output,
                      "Output mesh file for one level; for several, a prefix: level k goes to OUT with _k before "
                      "its extension")
      ->required();
  command->add_option("--depth", options->depth, "Octree depth m (finest cells: root side / 2^m)")
      ->required()
      ->check(CLI::Range(1, 16));
  command->add_option("--levels", options->levels, "Levels k to reconstruct, 1 <= k <= m (default: m)")
      ->delimiter(',')
      ->check(CLI::Range(1, 16));
  command->add_option("--method", options->method, "mc: marching cubes; planar: dual contouring, planar faces merged")
      ->check(CLI::IsMember({"mc", "planar"}));
  command->add_option("--samples", options->samples,
                      "Area samples per surface when measuring max_error (0: automatic, as compare)");
  command->add_option("--threads", options->threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  return [options] {
    std::vector<int> levels = options->levels.empty() ? std::vector<int>{options->depth} : options->levels;
    std::sort(levels.begin(), levels.end());
    levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
    if (levels.back() > options->depth) {
      std::cerr << fmt::format("meshlod: error: --levels: level {} is deeper than the octree (--depth {})\n",
                               levels.back(), options->depth);
      return static_cast<int>(kUsageError);
    }
    const IndexedMesh input = read_input(options->input, options->common, /*keep_polygons=*/true);
    const auto start = std::chrono::steady_clock::now();
    const solid::SolidOctree octree(input, {.depth = options->depth});
    const double octree_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const solid::SolidMethod method =
        options->method == "planar" ? solid::SolidMethod::planar : solid::SolidMethod::marching_cubes;

    Json j;
    j["input"] = options->input;
    j["method"] = options->method;
    j["depth"] = options->depth;
    j["epsilon"] = octree.finest_diagonal();
    j["input_faces"] = input.face_count();
    j["reoriented_faces"] = octree.reoriented_faces();
    j["octree_seconds"] = octree_seconds;
    j["levels"] = Json::array();
    print_line(options->common, fmt::format("{}: octree of depth {} in {:.3f} s, epsilon {:.6g}", options->input,
                                            options->depth, octree_seconds, octree.finest_diagonal()));
    for (int k : levels) {
      const solid::SolidLevel p = solid::reconstruct_solid(octree, k, {.method = method, .threads = options->threads});
      const std::string path = levels.size() == 1 ? options->output : level_path(options->output, k);
      write_mesh(p.mesh, path, options->write);
      const MeshInfo info = mesh_info(p.mesh);
      const std::size_t self_intersections = find_self_intersections(p.mesh, 0).pairs;
      const CompareResult distance = compare(input, p.mesh, {.samples = options->samples, .threads = options->threads});
      Json level;
      level["level"] = k;
      level["output"] = path;
      level["octree_nodes"] = p.octree_nodes;
      level["grey_cells"] = p.grey_cells;
      level["faces"] = p.mesh.face_count();
      level["vertices"] = p.mesh.vertex_count();
      level["error_bound"] = p.error_bound;
      level["max_error"] = distance.hausdorff;
      level["within_bound"] = distance.hausdorff <= p.error_bound;
      level["genus"] = info.genus ? Json(*info.genus) : Json(nullptr);
      level["components"] = info.components;
      level["manifold"] = info.manifold;
      level["closed"] = info.closed;
      level["self_intersections"] = self_intersections;
      level["seconds"] = p.seconds;
      j["levels"].push_back(level);
      print_line(options->common,
                 fmt::format("  level {}: {} octree nodes, {} faces, max error {:.6g} (bound {:.6g}), genus {}, "
                             "{} components, {}, {} self-intersecting face pairs, {:.3f} s -> {}",
                             k, p.octree_nodes, p.mesh.face_count(), distance.hausdorff, p.error_bound,
                             info.genus ? std::to_string(*info.genus) : std::string("-"), info.components,
                             info.manifold && info.closed ? "closed manifold" : "NOT a closed manifold",
                             self_intersections, p.seconds, path));
    }
    if (options->common.json) print_json(j);
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
