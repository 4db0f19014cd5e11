#include <optional>

#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/hausdorff_certificate.hpp"

namespace meshlod::cli {
namespace {

Json distance_json(const OneSidedDistance& d, double diagonal) {
  Json j;
  j["max"] = d.max;
  j["mean"] = d.mean;
  j["rms"] = d.rms;
  j["max_relative"] = diagonal > 0 ? d.max / diagonal : 0.0;
  j["mean_relative"] = diagonal > 0 ? d.mean / diagonal : 0.0;
  j["rms_relative"] = diagonal > 0 ? d.rms / diagonal : 0.0;
  j["samples"] = d.samples;
  return j;
}

std::string distance_line(const char* label, const OneSidedDistance& d, double diagonal) {
  const double scale = diagonal > 0 ? 100.0 / diagonal : 0.0;
  return fmt::format("  {}: max {:.6g} ({:.4f}%)  mean {:.6g} ({:.4f}%)  rms {:.6g} ({:.4f}%)  [{} samples]", label,
                     d.max, d.max * scale, d.mean, d.mean * scale, d.rms, d.rms * scale, d.samples);
}

Json certificate_json(const HausdorffCertificate& c, double threshold, double diagonal) {
  const auto relative = [diagonal](double d) { return diagonal > 0 ? d / diagonal : 0.0; };
  const auto one_sided = [&](const OneSidedCertificate& o) {
    Json j;
    j["upper_bound"] = o.upper_bound;
    j["lower_bound"] = o.lower_bound;
    j["unproved"] = o.unproved;
    j["evaluations"] = o.evaluations;
    return j;
  };
  Json j;
  j["threshold"] = threshold;
  j["threshold_relative"] = relative(threshold);
  j["within"] = c.is_within;
  j["upper_bound"] = c.upper_bound;
  j["upper_bound_relative"] = relative(c.upper_bound);
  j["lower_bound"] = c.lower_bound;
  j["lower_bound_relative"] = relative(c.lower_bound);
  j["a_to_b"] = one_sided(c.a_to_b);
  j["b_to_a"] = one_sided(c.b_to_a);
  return j;
}

/// Writes `mesh` with its per-vertex distances as a PLY scalar property named "distance".
void write_distance_mesh(IndexedMesh mesh, std::vector<float> distance, const std::string& path) {
  mesh.channels.push_back({"distance", std::move(distance)});
  // Only PLY carries a named per-vertex scalar, whatever the extension says.
  write_mesh(mesh, path, {.format = FileFormat::ply});
}

}  // namespace

Action add_compare_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string a, b;
    CompareSettings settings;
    std::string a_errors, b_errors;
    double max_hausdorff = -1;
    double certify = -1;
    HausdorffCertificateSettings certificate;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command =
      app.add_subcommand("compare", "Hausdorff, mean and RMS distance between two surfaces, both ways (Metro)");
  command->add_option("A", options->a, "First mesh (its bounding-box diagonal is the unit of relative figures)")
      ->required();
  command->add_option("B", options->b, "Second mesh")->required();
  command->add_option("--samples", options->settings.samples,
                      "Area samples per surface (0: automatic, max(1e6, 2 x triangles))");
  command->add_option("--seed", options->settings.seed, "Seed of the sample positions");
  command->add_option("--threads", options->settings.threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
  command->add_flag_function(
      "--no-vertices", [&s = options->settings](std::int64_t) { s.include_vertices = false; },
      "Do not add the vertices to the samples");
  command->add_option("--a-errors", options->a_errors, "Write A with a per-vertex 'distance' property (PLY)");
  command->add_option("--b-errors", options->b_errors, "Write B with a per-vertex 'distance' property (PLY)");
  command->add_option("--max-hausdorff", options->max_hausdorff,
                      "Exit with status 1 if the Hausdorff distance relative to A's diagonal exceeds this");
  command->add_option("--certify", options->certify,
                      "Also try to prove the Hausdorff distance is at most this, relative to A's diagonal (exit "
                      "status 1 if not proved)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--certify-depth", options->certificate.max_depth,
                      "Deepest 1:4 split of a triangle when certifying (at most 12: along an undecided crease "
                      "each level doubles the pieces)")
      ->check(CLI::Range(0, 12));
  add_common_flags(*command, options->common);
  return [options] {
    const IndexedMesh a = read_input(options->a, options->common);
    const IndexedMesh b = read_input(options->b, options->common);
    CompareSettings settings = options->settings;
    settings.per_vertex_error = !options->a_errors.empty() || !options->b_errors.empty();
    ProgressBar bar(options->common, "compare");
    settings.progress = bar.callback();
    CompareResult result = compare(a, b, settings);
    if (!options->a_errors.empty()) write_distance_mesh(a, std::move(result.a_vertex_distance), options->a_errors);
    if (!options->b_errors.empty()) write_distance_mesh(b, std::move(result.b_vertex_distance), options->b_errors);
    const double relative = result.diagonal > 0 ? result.hausdorff / result.diagonal : 0.0;
    std::optional<HausdorffCertificate> certificate;
    const double threshold = options->certify * result.diagonal;
    if (options->certify >= 0) {
      HausdorffCertificateSettings certify_settings = options->certificate;
      certify_settings.threads = settings.threads;
      certificate = certify_hausdorff_within(a, b, threshold, certify_settings);
    }
    if (options->common.json) {
      Json j;
      j["a"] = options->a;
      j["b"] = options->b;
      j["a_to_b"] = distance_json(result.a_to_b, result.diagonal);
      j["b_to_a"] = distance_json(result.b_to_a, result.diagonal);
      j["hausdorff"] = result.hausdorff;
      j["hausdorff_relative"] = relative;
      j["diagonal"] = result.diagonal;
      j["samples"] = result.samples;
      j["seed"] = settings.seed;
      if (certificate) j["certificate"] = certificate_json(*certificate, threshold, result.diagonal);
      print_json(j);
    }
    print_line(options->common, fmt::format("{} vs {} (diagonal of A {:.6g}, {} area samples per surface)",
                                            options->a, options->b, result.diagonal, result.samples));
    print_line(options->common, distance_line("A->B", result.a_to_b, result.diagonal));
    print_line(options->common, distance_line("B->A", result.b_to_a, result.diagonal));
    print_line(options->common, fmt::format("  Hausdorff: {:.6g} ({:.4f}% of the diagonal)", result.hausdorff,
                                            100 * relative));
    if (certificate) {
      const double scale = result.diagonal > 0 ? 100.0 / result.diagonal : 0.0;
      print_line(options->common,
                 fmt::format("  certified: Hausdorff {} {:.6g} ({:.4f}%): between {:.6g} ({:.4f}%) and {:.6g} "
                             "({:.4f}%)",
                             certificate->is_within ? "<=" : "not proved <=", threshold, threshold * scale,
                             certificate->lower_bound, certificate->lower_bound * scale, certificate->upper_bound,
                             certificate->upper_bound * scale));
      if (!certificate->is_within) return static_cast<int>(kFailure);
    }
    if (options->max_hausdorff >= 0 && relative > options->max_hausdorff) return static_cast<int>(kFailure);
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
