#include <iostream>
#include <numbers>

#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/geometry/parameterization.hpp"

namespace meshlod::cli {
namespace {

Json distortion_json(const geometry::ParameterizationDistortion& d) {
  Json j;
  j["angle_mean"] = d.angle_mean;
  j["angle_max"] = d.angle_max;
  j["area_mean"] = d.area_mean;
  j["area_max"] = d.area_max;
  j["conformal"] = d.conformal_energy;
  j["mips"] = d.mips_energy;
  j["arap"] = d.arap_energy;
  j["flipped_triangles"] = d.flipped_triangles;
  return j;
}

}  // namespace

Action add_param_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    std::string method = "lscm";
    std::string weights = "mean-value";
    std::string boundary = "circle";
    geometry::ParameterizationSettings settings;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command =
      app.add_subcommand("param", "Parameterize a disk-like mesh (Tutte, LSCM, ARAP): write UVs, report distortion");
  command->add_option("IN", options->input, "Input mesh file (a topological disk)")->required();
  command->add_option("OUT", options->output, "Output mesh file with UVs (.obj, .ply, .gltf, .glb)")->required();
  command->add_option("--method", options->method, "tutte (fixed convex boundary), lscm (conformal, free boundary), "
                                                   "arap (as-rigid-as-possible, free boundary)")
      ->check(CLI::IsMember({"tutte", "lscm", "arap"}));
  command->add_option("--weights", options->weights, "tutte: edge weights")
      ->check(CLI::IsMember({"uniform", "cotangent", "mean-value"}));
  command->add_option("--boundary", options->boundary, "tutte: boundary polygon")
      ->check(CLI::IsMember({"circle", "square"}));
  command->add_option("--iterations", options->settings.max_iterations, "arap: maximum local/global iterations")
      ->check(CLI::Range(1, 100000));
  command->add_option("--tolerance", options->settings.tolerance, "arap: stop at this relative energy decrease")
      ->check(CLI::PositiveNumber);
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  return [options] {
    const FileFormat format = options->write.format != FileFormat::automatic ? options->write.format
                                                                             : format_from_path(options->output);
    if (format == FileFormat::off || format == FileFormat::stl || format == FileFormat::automatic) {
      std::cerr << "meshlod: error: " << options->output
                << ": the output must be OBJ, PLY or glTF (the formats that store UVs)\n";
      return static_cast<int>(kUsageError);
    }
    geometry::ParameterizationSettings settings = options->settings;
    const std::string& m = options->method;
    settings.method = m == "tutte" ? geometry::ParameterizationMethod::tutte
                      : m == "arap" ? geometry::ParameterizationMethod::arap
                                    : geometry::ParameterizationMethod::lscm;
    settings.weight = options->weights == "uniform"     ? geometry::TutteWeight::uniform
                      : options->weights == "cotangent" ? geometry::TutteWeight::cotangent
                                                        : geometry::TutteWeight::mean_value;
    settings.boundary =
        options->boundary == "square" ? geometry::BoundaryShape::square : geometry::BoundaryShape::circle;
    IndexedMesh mesh = read_input(options->input, options->common);
    const geometry::ParameterizationResult r = geometry::parameterize(mesh, settings);
    write_mesh(mesh, options->output, options->write);
    const geometry::ParameterizationDistortion& d = r.distortion;
    if (options->common.json) {
      Json j;
      j["input"] = options->input;
      j["output"] = options->output;
      j["method"] = m;
      if (settings.method == geometry::ParameterizationMethod::tutte) {
        j["weights"] = options->weights;
        j["boundary"] = options->boundary;
      } else {
        j["pinned"] = {r.pinned[0], r.pinned[1]};
      }
      j["vertices"] = r.vertices;
      j["faces"] = r.faces;
      j["boundary_vertices"] = r.boundary_vertices;
      j["iterations"] = r.iterations;
      j["flipped_triangles"] = d.flipped_triangles;
      j["distortion"] = distortion_json(d);
      j["seconds"] = r.seconds;
      print_json(j);
    }
    constexpr double kDegrees = 180 / std::numbers::pi;
    print_line(options->common,
               fmt::format("{} -> {}: {} on {} vertices, {} faces: angle error mean {:.3f} max {:.3f} deg, area "
                           "|log| mean {:.4f}, mips {:.4f}, {} flipped triangles, {:.3f} s",
                           options->input, options->output, m, r.vertices, r.faces, d.angle_mean * kDegrees,
                           d.angle_max * kDegrees, d.area_mean, d.mips_energy, d.flipped_triangles, r.seconds));
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
