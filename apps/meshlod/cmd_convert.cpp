#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"

namespace meshlod::cli {

Action add_convert_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    bool keep_polygons = false;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("convert", "Convert a mesh between OBJ, PLY, OFF, STL, glTF and GLB");
  command->add_option("IN", options->input, "Input mesh file")->required();
  command->add_option("OUT", options->output, "Output mesh file; its extension picks the format")->required();
  command->add_flag("--keep-polygons", options->keep_polygons, "Keep polygons instead of triangulating them");
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  return [options] {
    const IndexedMesh mesh = read_input(options->input, options->common, options->keep_polygons);
    write_mesh(mesh, options->output, options->write);
    if (options->common.json) {
      Json j;
      j["input"] = options->input;
      j["output"] = options->output;
      j["vertices"] = mesh.vertex_count();
      j["faces"] = mesh.face_count();
      print_json(j);
    }
    print_line(options->common, fmt::format("{} -> {}: {} vertices, {} faces", options->input, options->output,
                                            mesh.vertex_count(), mesh.face_count()));
    return kSuccess;
  };
}

}  // namespace meshlod::cli
