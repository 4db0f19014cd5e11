#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/core/repair.hpp"

namespace meshlod::cli {

Action add_repair_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    RepairSettings settings;
    double weld = 0;
    bool weld_absolute = false;
    bool no_weld = false, keep_degenerate = false, keep_duplicates = false, keep_unreferenced = false,
         no_orient = false;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand(
      "repair", "Weld vertices, drop degenerate, duplicate and unreferenced elements, orient, make manifold");
  command->add_option("IN", options->input, "Input mesh file")->required();
  command->add_option("OUT", options->output, "Output mesh file")->required();
  command->add_option("--weld", options->weld,
                      "Weld vertices closer than this, relative to the bounding-box diagonal (0: identical only)")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--weld-absolute", options->weld_absolute, "--weld is in mesh units instead");
  command->add_flag("--no-weld", options->no_weld, "Do not weld vertices");
  command->add_flag("--keep-degenerate", options->keep_degenerate, "Keep faces that repeat a vertex");
  command->add_flag("--keep-duplicates", options->keep_duplicates, "Keep faces that repeat an earlier face");
  command->add_flag("--keep-unreferenced", options->keep_unreferenced, "Keep vertices no face uses");
  command->add_flag("--no-orient", options->no_orient, "Do not make face orientations consistent");
  command->add_flag("--manifold", options->settings.make_manifold,
                    "Split non-manifold vertices and edges by duplicating vertices");
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  return [options] {
    IndexedMesh mesh = read_input(options->input, options->common);
    RepairSettings settings = options->settings;
    settings.weld_tolerance =
        options->no_weld ? -1.0
                         : (options->weld_absolute ? options->weld : options->weld * mesh.bounding_box().diagonal());
    settings.remove_degenerate = !options->keep_degenerate;
    settings.remove_duplicates = !options->keep_duplicates;
    settings.remove_unreferenced = !options->keep_unreferenced;
    settings.orient = !options->no_orient;
    const std::size_t vertices_before = mesh.vertex_count(), faces_before = mesh.face_count();
    const RepairReport report = repair(mesh, settings);
    write_mesh(mesh, options->output, options->write);
    if (options->common.json) {
      Json j;
      j["input"] = options->input;
      j["output"] = options->output;
      j["input_vertices"] = vertices_before;
      j["input_faces"] = faces_before;
      j["output_vertices"] = mesh.vertex_count();
      j["output_faces"] = mesh.face_count();
      j["welded_vertices"] = report.welded_vertices;
      j["degenerate_faces"] = report.degenerate_faces;
      j["duplicate_faces"] = report.duplicate_faces;
      j["unreferenced_vertices"] = report.unreferenced_vertices;
      j["flipped_faces"] = report.flipped_faces;
      j["split_vertices"] = report.split_vertices;
      print_json(j);
    }
    print_line(options->common,
               fmt::format("{} -> {}: {} -> {} vertices, {} -> {} faces", options->input, options->output,
                           vertices_before, mesh.vertex_count(), faces_before, mesh.face_count()));
    print_line(options->common,
               fmt::format("  welded {}, removed {} degenerate and {} duplicate faces and {} unreferenced vertices, "
                           "flipped {} faces, split {} vertices",
                           report.welded_vertices, report.degenerate_faces, report.duplicate_faces,
                           report.unreferenced_vertices, report.flipped_faces, report.split_vertices));
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
