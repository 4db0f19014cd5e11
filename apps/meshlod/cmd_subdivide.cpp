#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/geometry/subdivision.hpp"

namespace meshlod::cli {

Action add_subdivide_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    std::string scheme = "loop";
    geometry::SubdivisionSettings settings;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("subdivide", "Subdivide a mesh (Loop, butterfly, Catmull-Clark, Doo-Sabin, sqrt3)");
  command->add_option("IN", options->input, "Input mesh file")->required();
  command->add_option("OUT", options->output, "Output mesh file")->required();
  command->add_option("--scheme", options->scheme, "Subdivision scheme")
      ->check(CLI::IsMember({"loop", "butterfly", "catmull-clark", "doo-sabin", "sqrt3"}));
  command->add_option("--iterations", options->settings.iterations, "Subdivision steps")->check(CLI::Range(0, 12));
  command->add_option("--crease-angle", options->settings.crease_angle_degrees,
                      "loop, catmull-clark: edges with a dihedral angle above this (degrees) stay sharp");
  command->add_flag("--limit", options->settings.limit_positions, "loop: move the vertices to the limit surface");
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  return [options] {
    using geometry::SubdivisionScheme;
    const std::string& s = options->scheme;
    geometry::SubdivisionSettings settings = options->settings;
    settings.scheme = s == "butterfly"       ? SubdivisionScheme::butterfly
                      : s == "catmull-clark" ? SubdivisionScheme::catmull_clark
                      : s == "doo-sabin"     ? SubdivisionScheme::doo_sabin
                      : s == "sqrt3"         ? SubdivisionScheme::sqrt3
                                             : SubdivisionScheme::loop;
    const bool polygons = settings.scheme == SubdivisionScheme::catmull_clark ||
                          settings.scheme == SubdivisionScheme::doo_sabin;
    IndexedMesh mesh = read_input(options->input, options->common, /*keep_polygons=*/polygons);
    const geometry::SubdivisionResult r = geometry::subdivide(mesh, settings);
    write_mesh(mesh, options->output, options->write);
    if (options->common.json) {
      Json j;
      j["input"] = options->input;
      j["output"] = options->output;
      j["scheme"] = s;
      j["iterations"] = r.iterations;
      j["input_vertices"] = r.vertices_before;
      j["input_faces"] = r.faces_before;
      j["output_vertices"] = r.vertices_after;
      j["output_faces"] = r.faces_after;
      j["crease_edges"] = r.crease_edges;
      j["seconds"] = r.seconds;
      print_json(j);
    }
    print_line(options->common, fmt::format("{} -> {}: {} x{}: {} -> {} vertices, {} -> {} faces, {:.3f} s",
                                            options->input, options->output, s, r.iterations, r.vertices_before,
                                            r.vertices_after, r.faces_before, r.faces_after, r.seconds));
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
