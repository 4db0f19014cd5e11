#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/geometry/smoothing.hpp"

namespace meshlod::cli {

Action add_smooth_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    std::string method = "taubin";
    std::string solver = "ldlt";
    geometry::SmoothingSettings settings;
    bool cotangent = false, move_boundary = false;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("smooth", "Smooth vertex positions (Laplacian, Taubin, implicit flow)");
  command->add_option("IN", options->input, "Input mesh file")->required();
  command->add_option("OUT", options->output, "Output mesh file")->required();
  command->add_option("--method", options->method,
                      "laplacian (uniform), cotangent (Laplacian with cotangent weights), taubin (lambda|mu), "
                      "implicit (mean-curvature flow)")
      ->check(CLI::IsMember({"laplacian", "cotangent", "taubin", "implicit"}));
  command->add_option("--iterations", options->settings.iterations, "Steps (taubin: lambda|mu pairs)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--lambda", options->settings.lambda, "Explicit step in (0, 1]");
  command->add_option("--mu", options->settings.mu, "Taubin's negative step (< -lambda)");
  command->add_option("--time-step", options->settings.time_step,
                      "Implicit step, relative to the squared bounding-box diagonal");
  command->add_flag("--cotangent-weights", options->cotangent, "Use cotangent weights (taubin, implicit: default)");
  command->add_option("--solver", options->solver, "Implicit solver")->check(CLI::IsMember({"ldlt", "cg"}));
  command->add_flag("--move-boundary", options->move_boundary, "Let boundary vertices move too");
  command->add_flag("--preserve-volume", options->settings.preserve_volume,
                    "Implicit on closed meshes: rescale to keep the volume");
  command->add_option("--fix", options->settings.fixed_vertices, "Vertex indices to keep in place");
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  return [options] {
    IndexedMesh mesh = read_input(options->input, options->common);
    geometry::SmoothingSettings settings = options->settings;
    const std::string& m = options->method;
    settings.method = m == "taubin"     ? geometry::SmoothingMethod::taubin
                      : m == "implicit" ? geometry::SmoothingMethod::implicit
                                        : geometry::SmoothingMethod::laplacian;
    settings.weight = (m == "cotangent" || m == "implicit" || options->cotangent) ? geometry::LaplacianWeight::cotangent
                                                                                  : geometry::LaplacianWeight::uniform;
    settings.solver =
        options->solver == "cg" ? geometry::SparseSolver::conjugate_gradient : geometry::SparseSolver::ldlt;
    settings.fix_boundary = !options->move_boundary;
    const geometry::SmoothingResult r = geometry::smooth(mesh, settings);
    write_mesh(mesh, options->output, options->write);
    if (options->common.json) {
      Json j;
      j["input"] = options->input;
      j["output"] = options->output;
      j["method"] = m;
      j["weights"] = settings.weight == geometry::LaplacianWeight::cotangent ? "cotangent" : "uniform";
      j["iterations"] = r.iterations;
      j["fixed_vertices"] = r.fixed_vertices;
      j["max_displacement"] = r.max_displacement;
      j["volume_before"] = r.volume_before;
      j["volume_after"] = r.volume_after;
      j["solver_iterations"] = r.solver_iterations;
      j["seconds"] = r.seconds;
      print_json(j);
    }
    print_line(options->common,
               fmt::format("{} -> {}: {} {} iterations, {} fixed vertices, max displacement {:.4g} of the diagonal, "
                           "volume {:.6g} -> {:.6g}, {:.3f} s",
                           options->input, options->output, r.iterations, m, r.fixed_vertices, r.max_displacement,
                           r.volume_before, r.volume_after, r.seconds));
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
