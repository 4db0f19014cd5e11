#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/core/generators.hpp"

namespace meshlod::cli {

Action add_generate_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string shape, output;
    int resolution = 0;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand(
      "generate", "Write a built-in model: trefoil (the demo knot), icosphere, torus, cube, grid, holed-plate");
  command->add_option("SHAPE", options->shape, "Model name")
      ->required()
      ->check(CLI::IsMember({"trefoil", "icosphere", "torus", "cube", "grid", "holed-plate"}));
  command->add_option("OUT", options->output, "Output mesh file")->required();
  command->add_option("--resolution", options->resolution,
                      "Detail: trefoil segments, icosphere level, torus/grid/cube segments, holes of holed-plate "
                      "(0: the model's default)")
      ->check(CLI::Range(0, 100000));
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  return [options] {
    const int r = options->resolution;
    const std::string& s = options->shape;
    IndexedMesh mesh;
    if (s == "trefoil") mesh = generate::trefoil(r ? r : 400, r ? std::max(3, r / 8) : 48);
    if (s == "icosphere") mesh = generate::icosphere(r ? r : 5);
    if (s == "torus") mesh = generate::torus(r ? r : 64, r ? std::max(3, r / 2) : 32);
    if (s == "cube") mesh = generate::cube(r ? r : 8);
    if (s == "grid") mesh = generate::grid(r ? r : 32, r ? r : 32);
    if (s == "holed-plate") mesh = generate::holed_plate(r ? r : 3);
    write_mesh(mesh, options->output, options->write);
    if (options->common.json) {
      Json j;
      j["shape"] = s;
      j["output"] = options->output;
      j["vertices"] = mesh.vertex_count();
      j["faces"] = mesh.face_count();
      print_json(j);
    }
    print_line(options->common, fmt::format("{} -> {}: {} vertices, {} faces", s, options->output,
                                            mesh.vertex_count(), mesh.face_count()));
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
