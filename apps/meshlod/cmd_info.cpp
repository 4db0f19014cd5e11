#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/metrics/mesh_info.hpp"

namespace meshlod::cli {
namespace {

template <typename T>
Json optional_json(const std::optional<T>& value) {
  return value ? Json(*value) : Json(nullptr);
}

Json info_json(const std::string& path, const MeshInfo& info) {
  Json j;
  j["file"] = path;
  j["vertices"] = info.vertices;
  j["faces"] = info.faces;
  j["triangles"] = info.triangles;
  j["polygons"] = info.polygons;
  j["edges"] = info.edges;
  j["components"] = info.components;
  j["boundary_edges"] = info.boundary_edges;
  j["boundary_loops"] = info.boundary_loops;
  j["nonmanifold_edges"] = info.nonmanifold_edges;
  j["nonmanifold_vertices"] = info.nonmanifold_vertices;
  j["inconsistent_edges"] = info.inconsistent_edges;
  j["degenerate_faces"] = info.degenerate_faces;
  j["duplicate_faces"] = info.duplicate_faces;
  j["unreferenced_vertices"] = info.unreferenced_vertices;
  j["euler_characteristic"] = info.euler_characteristic;
  j["genus"] = optional_json(info.genus);
  j["closed"] = info.closed;
  j["manifold"] = info.manifold;
  j["oriented"] = info.oriented;
  j["area"] = info.area;
  j["volume"] = optional_json(info.volume);
  j["bbox_min"] = info.bbox.is_empty() ? Json(nullptr) : to_json(info.bbox.min);
  j["bbox_max"] = info.bbox.is_empty() ? Json(nullptr) : to_json(info.bbox.max);
  j["diagonal"] = info.bbox.diagonal();
  j["flipped_faces"] = optional_json(info.flipped_faces);
  return j;
}

void print_info(const CommonOptions& options, const std::string& path, const MeshInfo& info) {
  print_line(options, fmt::format("{}: {} vertices, {} faces ({} triangles), {} edges, {} components", path,
                                  info.vertices, info.faces, info.triangles, info.edges, info.components));
  print_line(options, fmt::format("  topology: {}, {}, {}; Euler characteristic {}, genus {}",
                                  info.closed ? "closed" : fmt::format("open ({} boundary loops, {} boundary edges)",
                                                                       info.boundary_loops, info.boundary_edges),
                                  info.manifold ? "manifold"
                                                : fmt::format("non-manifold ({} edges, {} vertices)",
                                                              info.nonmanifold_edges, info.nonmanifold_vertices),
                                  info.oriented ? "oriented"
                                                : fmt::format("{} inconsistently oriented edges",
                                                              info.inconsistent_edges),
                                  info.euler_characteristic, info.genus ? std::to_string(*info.genus) : "n/a"));
  print_line(options, fmt::format("  defects: {} degenerate faces, {} duplicate faces, {} unreferenced vertices",
                                  info.degenerate_faces, info.duplicate_faces, info.unreferenced_vertices));
  if (info.flipped_faces) print_line(options, fmt::format("  flipped faces against the reference: {}", *info.flipped_faces));
  print_line(options, fmt::format("  area {:.6g}, volume {}, diagonal {:.6g}", info.area,
                                  info.volume ? fmt::format("{:.6g}", *info.volume) : "n/a", info.bbox.diagonal()));
  if (!info.bbox.is_empty()) {
    print_line(options, fmt::format("  bbox [{:.6g}, {:.6g}, {:.6g}] .. [{:.6g}, {:.6g}, {:.6g}]", info.bbox.min.x(),
                                    info.bbox.min.y(), info.bbox.min.z(), info.bbox.max.x(), info.bbox.max.y(),
                                    info.bbox.max.z()));
  }
}

}  // namespace

Action add_info_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string path;
    std::string reference;
    bool keep_polygons = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("info", "Counts, topology and validity of a mesh");
  command->add_option("FILE", options->path, "Mesh file")->required();
  command->add_option("--reference", options->reference,
                      "Also count faces flipped against this mesh (e.g. the original of a simplification)");
  command->add_flag("--keep-polygons", options->keep_polygons, "Count polygons as stored instead of triangulating");
  add_common_flags(*command, options->common);
  return [options] {
    const IndexedMesh mesh = read_input(options->path, options->common, options->keep_polygons);
    MeshInfo info;
    if (options->reference.empty()) {
      info = mesh_info(mesh);
    } else {
      const IndexedMesh reference = read_input(options->reference, options->common);
      info = mesh_info(mesh, &reference);
    }
    if (options->common.json) print_json(info_json(options->path, info));
    print_info(options->common, options->path, info);
    return kSuccess;
  };
}

}  // namespace meshlod::cli
