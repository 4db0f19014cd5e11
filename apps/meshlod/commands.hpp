#pragma once

#include <functional>

#include <CLI/CLI.hpp>

/// One function per subcommand: it adds the subcommand and its options to `app` and returns the action that runs
/// it (returning an exit code) once the command line is parsed. Each lives in cmd_<name>.cpp.
namespace meshlod::cli {

using Action = std::function<int()>;

Action add_info_command(CLI::App& app);
Action add_convert_command(CLI::App& app);
Action add_compare_command(CLI::App& app);
Action add_repair_command(CLI::App& app);
Action add_generate_command(CLI::App& app);
Action add_simplify_command(CLI::App& app);
Action add_terrain_command(CLI::App& app);
Action add_curvature_command(CLI::App& app);
Action add_smooth_command(CLI::App& app);
Action add_subdivide_command(CLI::App& app);
Action add_pm_command(CLI::App& app);
Action add_maps_command(CLI::App& app);
Action add_solid_command(CLI::App& app);
Action add_param_command(CLI::App& app);
Action add_register_command(CLI::App& app);
Action add_lod_command(CLI::App& app);
Action add_mt_command(CLI::App& app);

}  // namespace meshlod::cli
