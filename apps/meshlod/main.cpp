// meshlod: the command-line tool. A thin layer over the public API: parse options into settings, call the
// library, print a summary or one JSON object. Errors become one line on stderr and a documented exit code.
#include <exception>
#include <iostream>
#include <map>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/core/error.hpp"

int main(int argc, char** argv) {
  using namespace meshlod::cli;
  CLI::App app{"meshlod: simplify triangle meshes and build multiresolution models", "meshlod"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "meshlod 0.1.0");
  std::map<const CLI::App*, Action> actions;
  // Grouped for --help: simplification and multiresolution, measurement and file handling, the other methods.
  for (auto add : {add_simplify_command, add_lod_command, add_pm_command, add_mt_command, add_info_command,
                   add_compare_command, add_repair_command, add_convert_command, add_generate_command,
                   add_terrain_command, add_solid_command, add_maps_command, add_curvature_command, add_smooth_command,
                   add_subdivide_command, add_param_command, add_register_command}) {
    const std::size_t before = app.get_subcommands({}).size();
    Action action = add(app);
    actions[app.get_subcommands({})[before]] = std::move(action);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kSuccess : kUsageError;
  }
  try {
    for (const auto& [command, action] : actions) {
      if (command->parsed()) return action();
    }
    return kUsageError;
  } catch (const meshlod::IoError& e) {
    std::cerr << "meshlod: error: " << e.what() << '\n';
    return kIoError;
  } catch (const meshlod::Cancelled&) {
    std::cerr << "meshlod: cancelled\n";
    return kCancelled;
  } catch (const meshlod::Error& e) {
    std::cerr << "meshlod: error: " << e.what() << '\n';
    return kInvalidInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "meshlod: error: out of memory\n";
    return kInternalError;
  } catch (const std::exception& e) {
    std::cerr << "meshlod: internal error: " << e.what() << '\n';
    return kInternalError;
  }
}
