#include <numbers>

#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/geometry/icp.hpp"

namespace meshlod::cli {
namespace {

const char* stop_name(geometry::IcpStop stop) {
  switch (stop) {
    case geometry::IcpStop::converged: return "converged";
    case geometry::IcpStop::max_iterations: return "max_iterations";
    case geometry::IcpStop::too_few_pairs: return "too_few_pairs";
  }
  return "unknown";
}

}  // namespace

Action add_register_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string moving, fixed, output;
    std::string metric = "point-to-plane";
    geometry::IcpSettings settings;
    bool keep_boundary = false;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand(
      "register", "Rigidly align MOVING onto FIXED by ICP; write the moved mesh, print the transform and residual");
  command->add_option("MOVING", options->moving, "Mesh (or point cloud) to move")->required();
  command->add_option("FIXED", options->fixed, "Reference mesh")->required();
  command->add_option("OUT", options->output, "MOVING after the transform")->required();
  command->add_option("--metric", options->metric, "Error minimized per pair")
      ->check(CLI::IsMember({"point-to-point", "point-to-plane"}));
  command->add_option("--iterations", options->settings.max_iterations, "Maximum iterations")
      ->check(CLI::Range(1, 100000));
  command->add_option("--tolerance", options->settings.tolerance,
                      "Stop when an update rotates less than this (radians) and moves less than this x the diagonal")
      ->check(CLI::PositiveNumber);
  command->add_option("--reject-factor", options->settings.rejection_factor,
                      "Reject pairs farther than this x the median pair distance (0: keep all)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--max-distance", options->settings.max_distance,
                      "Reject pairs farther than this, relative to FIXED's bounding-box diagonal (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--keep-boundary-pairs", options->keep_boundary,
                    "Keep pairs whose FIXED vertex is on its boundary (rejected by default: partial overlap)");
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  return [options] {
    geometry::IcpSettings settings = options->settings;
    settings.metric = options->metric == "point-to-point" ? geometry::IcpMetric::point_to_point
                                                          : geometry::IcpMetric::point_to_plane;
    settings.reject_boundary = !options->keep_boundary;
    IndexedMesh moving = read_input(options->moving, options->common, /*keep_polygons=*/true);
    const IndexedMesh fixed = read_input(options->fixed, options->common, /*keep_polygons=*/true);
    const geometry::IcpResult r = geometry::icp(moving, fixed, settings);
    for (Vec3& p : moving.positions) p = r.transform * p;
    for (Vec3& n : moving.normals) n = r.transform.linear() * n;
    for (Vec3& n : moving.corner_normals.values) n = r.transform.linear() * n;
    write_mesh(moving, options->output, options->write);
    const Eigen::Matrix4d m = r.transform.matrix();
    if (options->common.json) {
      Json j;
      j["moving"] = options->moving;
      j["fixed"] = options->fixed;
      j["output"] = options->output;
      j["metric"] = options->metric;
      Json rows = Json::array();
      for (int i = 0; i < 4; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2), m(i, 3)});
      j["transform"] = rows;
      j["rotation_degrees"] = Eigen::AngleAxisd(r.transform.linear()).angle() * 180 / std::numbers::pi;
      j["translation"] = to_json(r.transform.translation());
      j["iterations"] = r.iterations;
      j["stop_reason"] = stop_name(r.stop);
      j["converged"] = r.stop == geometry::IcpStop::converged;
      j["rms"] = r.rms;
      j["plane_rms"] = r.plane_rms;
      j["points"] = r.points;
      j["inliers"] = r.inliers;
      Json history = Json::array();
      for (const geometry::IcpIteration& it : r.history) history.push_back({{"rms", it.rms}, {"inliers", it.inliers}});
      j["history"] = history;
      j["seconds"] = r.seconds;
      print_json(j);
    }
    if (!options->common.json && !options->common.quiet) {
      for (int i = 0; i < 4; ++i) {
        print_line(options->common, fmt::format("  [{:>13.9f} {:>13.9f} {:>13.9f} {:>13.9f}]", m(i, 0), m(i, 1),
                                                m(i, 2), m(i, 3)));
      }
    }
    print_line(options->common,
               fmt::format("{} -> {}: {} ICP {} after {} iterations, residual rms {:.6g} over {} of {} points, "
                           "{:.3f} s",
                           options->moving, options->output, options->metric, stop_name(r.stop), r.iterations, r.rms,
                           r.inliers, r.points, r.seconds));
    return static_cast<int>(r.stop == geometry::IcpStop::too_few_pairs ? kFailure : kSuccess);
  };
}

}  // namespace meshlod::cli
