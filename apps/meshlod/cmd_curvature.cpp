#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/core/connectivity.hpp"
#include "meshlod/geometry/curvature.hpp"

namespace meshlod::cli {
namespace {

/// Summary statistics of a per-vertex scalar over the vertices faces use.
struct Statistics {
  double min = 0, max = 0, mean = 0, median = 0, rms = 0;
  std::size_t count = 0;
};

Statistics statistics(const std::vector<double>& values, const std::vector<bool>& used) {
  std::vector<double> v;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (used[i]) v.push_back(values[i]);
  }
  Statistics s;
  s.count = v.size();
  if (v.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double x : v) sum += x, sum2 += x * x;
  s.mean = sum / static_cast<double>(v.size());
  s.rms = std::sqrt(sum2 / static_cast<double>(v.size()));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  s.median = v[v.size() / 2];
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  s.min = *lo;
  s.max = *hi;
  return s;
}

}  // namespace

Action add_curvature_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    std::string kind = "mean";
    std::string method = "cotangent";
    std::string area = "mixed";
    std::string channel;
    int rings = 2;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand(
      "curvature", "Compute a per-vertex curvature, write it as a PLY property and print statistics");
  command->add_option("IN", options->input, "Input mesh file")->required();
  command->add_option("OUT", options->output, "Output mesh file (PLY keeps the scalar as a vertex property)")
      ->required();
  command->add_option("--kind", options->kind,
                      "gaussian (angle defect / area), mean (H), principal (writes k1 and k2), absolute (|k1|+|k2|)")
      ->check(CLI::IsMember({"gaussian", "mean", "principal", "absolute"}));
  command->add_option("--method", options->method, "Mean curvature discretization")
      ->check(CLI::IsMember({"cotangent", "edges"}));
  command->add_option("--area", options->area, "Vertex area for pointwise values")
      ->check(CLI::IsMember({"mixed", "barycentric"}));
  command->add_option("--rings", options->rings, "Neighbourhood of the quadric fit (principal, absolute)")
      ->check(CLI::Range(1, 8));
  command->add_option("--name", options->channel, "Property name (default: the kind; principal: k1, k2)");
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  return [options] {
    IndexedMesh mesh = read_input(options->input, options->common);
    const Connectivity topology(mesh);
    const auto area =
        options->area == "barycentric" ? geometry::VertexArea::barycentric : geometry::VertexArea::mixed_voronoi;
    std::vector<bool> used(mesh.vertex_count(), false);
    for (Index v : mesh.indices) used[v] = true;

    std::vector<std::pair<std::string, std::vector<double>>> outputs;
    const std::string& kind = options->kind;
    const std::string name = options->channel.empty() ? kind : options->channel;
    Json extra;
    if (kind == "gaussian") {
      const auto k = geometry::gaussian_curvature(mesh, topology, area);
      outputs.emplace_back(name, k.pointwise);
      extra["total_angle_defect"] = k.total_angle_defect;
      extra["total_geodesic_curvature"] = k.total_geodesic_curvature;
      extra["euler_characteristic"] = topology.euler_characteristic();
      extra["gauss_bonnet_error"] =
          k.total() - 2 * 3.14159265358979323846 * static_cast<double>(topology.euler_characteristic());
    } else if (kind == "mean") {
      const auto method = options->method == "edges" ? geometry::MeanCurvatureMethod::edges
                                                      : geometry::MeanCurvatureMethod::cotangent;
      outputs.emplace_back(name, geometry::mean_curvature(mesh, topology, method, area).pointwise);
    } else {
      const auto p = geometry::principal_curvatures(mesh, topology, {.rings = options->rings});
      if (kind == "principal") {
        outputs.emplace_back(options->channel.empty() ? "k1" : options->channel + "1", p.k1);
        outputs.emplace_back(options->channel.empty() ? "k2" : options->channel + "2", p.k2);
      } else {
        outputs.emplace_back(name, geometry::absolute_curvature(p));
      }
    }
    for (const auto& [channel_name, values] : outputs) {
      const std::string& output_name = channel_name;  // clang 14 cannot capture a structured binding
      std::erase_if(mesh.channels, [&](const NamedChannel& c) { return c.name == output_name; });
      NamedChannel channel{output_name, {}};
      channel.values.assign(values.begin(), values.end());
      mesh.channels.push_back(std::move(channel));
    }
    write_mesh(mesh, options->output, options->write);

    Json j;
    j["input"] = options->input;
    j["output"] = options->output;
    j["kind"] = kind;
    j["vertices"] = mesh.vertex_count();
    Json channels = Json::array();
    for (const auto& [channel_name, values] : outputs) {
      const Statistics s = statistics(values, used);
      Json c;
      c["name"] = channel_name;
      c["min"] = s.min;
      c["max"] = s.max;
      c["mean"] = s.mean;
      c["median"] = s.median;
      c["rms"] = s.rms;
      channels.push_back(c);
      print_line(options->common, fmt::format("{}: min {:.6g}  max {:.6g}  mean {:.6g}  median {:.6g}  rms {:.6g}",
                                              channel_name, s.min, s.max, s.mean, s.median, s.rms));
    }
    j["channels"] = channels;
    for (auto& [key, value] : extra.items()) j[key] = value;
    if (kind == "gaussian") {
      print_line(options->common,
                 fmt::format("Gauss-Bonnet: sum K + sum k_g = {:.12g}, 2*pi*chi = {:.12g} (chi = {})",
                             extra["total_angle_defect"].get<double>() + extra["total_geodesic_curvature"].get<double>(),
                             2 * 3.14159265358979323846 * static_cast<double>(topology.euler_characteristic()),
                             topology.euler_characteristic()));
    }
    if (options->common.json) print_json(j);
    print_line(options->common, fmt::format("{} -> {}: {} vertices", options->input, options->output,
                                            mesh.vertex_count()));
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
