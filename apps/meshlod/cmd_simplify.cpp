#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/metrics/attribute_error.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/simplify/out_of_core.hpp"
#include "meshlod/simplify/simplify.hpp"

namespace meshlod::cli {
namespace {

const char* stop_reason_name(StopReason reason) {
  switch (reason) {
    case StopReason::target_faces: return "target_faces";
    case StopReason::target_ratio: return "target_ratio";
    case StopReason::max_error: return "max_error";
    case StopReason::no_legal_collapse: return "no_legal_collapse";
    case StopReason::cancelled: return "cancelled";
  }
  return "unknown";
}

const char* reject_reason_name(RejectReason reason) {
  switch (reason) {
    case RejectReason::flip: return "flip";
    case RejectReason::degenerate: return "degenerate";
    case RejectReason::link_condition: return "link_condition";
    case RejectReason::boundary: return "boundary";
    case RejectReason::locked: return "locked";
    case RejectReason::observer: return "observer";
    case RejectReason::seam: return "seam";
    case RejectReason::count_: break;
  }
  return "unknown";
}

// An option that only some simplification paths read, with those paths: the --method names, and "out-of-core" for
// --out-of-core (clustering, then pair on its result). Given explicitly to any other path it is refused, not ignored.
struct MethodOption {
  CLI::Option* option;
  std::vector<std::string> paths;
};

std::string describe_path(const std::string& path, bool first) {
  if (path == "out-of-core") return "--out-of-core";
  return first ? "--method " + path : path;
}

// "--method qem", "--method qem or halfedge", "--method pair or --out-of-core", ...
std::string describe_paths(const std::vector<std::string>& paths) {
  std::string text;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (i > 0) text += i + 1 == paths.size() ? " or " : ", ";
    text += describe_path(paths[i], i == 0);
  }
  return text;
}

// The usage error for the first option of `options` given on the command line that `path` does not read; empty if
// there is none.
std::string inapplicable_option_error(const std::vector<MethodOption>& options, const std::string& path) {
  for (const MethodOption& o : options) {
    if (o.option->count() == 0 || std::find(o.paths.begin(), o.paths.end(), path) != o.paths.end()) continue;
    return fmt::format("meshlod simplify: {} is for {} only (got {})", o.option->get_name(), describe_paths(o.paths),
                       describe_path(path, true));
  }
  return {};
}

// --out-of-core: the input is streamed, never loaded (quadric clustering, then pair contraction on its result).
int run_out_of_core_simplify(const std::string& input, const std::string& output, const OutOfCoreSettings& settings,
                             const CommonOptions& common, const WriteOptions& write) {
  IndexedMesh mesh;
  const OutOfCoreResult r = simplify_out_of_core(input, mesh, settings);
  write_mesh(mesh, output, write);
  Json j;
  j["input"] = input;
  j["output"] = output;
  j["method"] = "out-of-core";
  j["input_vertices"] = r.input_vertices;
  j["input_faces"] = r.input_faces;
  j["occupied_cells"] = r.occupied_cells;
  j["clustered_faces"] = r.clustered_faces;
  j["output_vertices"] = r.output_vertices;
  j["output_faces"] = r.output_faces;
  j["collapses"] = r.in_core.collapses;
  j["stop_reason"] = stop_reason_name(r.stop_reason);
  j["error"] = r.error;
  j["error_absolute"] = r.error_absolute;
  j["cell_size"] = r.cell_size;
  j["time_ms"] = r.time_ms;
  j["threads"] = settings.simplify.threads;
  j["throughput"] = r.triangles_per_second;
  j["peak_rss_bytes"] = r.peak_rss_bytes;
  j["streaming_peak_bytes"] = r.streaming_peak_bytes;
  j["stages_ms"] = {{"vertices", r.vertices_ms}, {"grid", r.grid_ms}, {"faces", r.faces_ms},
                    {"representatives", r.representatives_ms}, {"in_core", r.in_core_ms}};
  print_line(common, fmt::format("{} -> {}: {} -> {} -> {} faces in {:.1f} ms ({:.2f} M triangles/s, peak RSS {:.0f} MB; "
                                 "out-of-core; stopped: {})",
                                 input, output, r.input_faces, r.clustered_faces, r.output_faces, r.time_ms,
                                 r.triangles_per_second * 1e-6, static_cast<double>(r.peak_rss_bytes) / 1e6,
                                 stop_reason_name(r.stop_reason)));
  print_line(common, fmt::format("  error: {:.3e} of the diagonal (clustering cell diagonal + pair contraction)", r.error));
  if (common.json) print_json(j);
  return static_cast<int>(kSuccess);
}

}  // namespace

Action add_simplify_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    std::string method = "qem";
    std::string representative = "quadric";
    SimplifySettings settings;
    bool measure = false;
    bool out_of_core = false;
    std::size_t cluster_faces = 0;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("simplify", "Reduce a triangle mesh to a target size or error");
  command->add_option("IN", options->input, "Input mesh file")->required();
  command->add_option("OUT", options->output, "Output mesh file")->required();
  auto* ratio = command->add_option("--ratio", options->settings.target_ratio, "Target fraction of the input faces")
                    ->check(CLI::Range(0.0, 1.0) & !CLI::IsMember({0.0}));
  auto* faces = command->add_option("--faces", options->settings.target_faces, "Target face count");
  auto* error = command->add_option("--max-error", options->settings.max_error,
                                    "Stop before a collapse whose error exceeds this (relative to the bounding-box "
                                    "diagonal unless --absolute-error)")
                    ->check(CLI::NonNegativeNumber);
  ratio->excludes(faces);
  command->add_flag("--absolute-error", options->settings.error_is_absolute,
                    "--max-error and --pair-distance are in mesh units");
  CLI::Option* method = command->add_option("--method", options->method, "Simplification method")
      ->check(CLI::IsMember({"qem", "halfedge", "vertex-removal", "triangle-collapse", "cluster", "pair"}));
  command->add_option("--cluster-representative", options->representative,
                      "Output vertex of a cluster cell: quadric (Lindstrom's optimal point) or graded (Rossignac-"
                      "Borrel's most important input vertex)")
      ->check(CLI::IsMember({"quadric", "graded"}));
  command->add_option("--feature-angle", options->settings.feature_angle,
                      "vertex-removal: dihedral angle in degrees above which an edge is a feature (180: none)")
      ->check(CLI::Range(0.0, 180.0));
  command->add_option("--pair-distance", options->settings.pair_distance,
                      "pair: also contract vertices closer than this, which may merge parts and close holes "
                      "(relative to the bounding-box diagonal unless --absolute-error; 0: edges only)")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--preserve-boundary", options->settings.preserve_boundary,
                    "Never move or remove boundary vertices");
  command->add_option("--boundary-weight", options->settings.boundary_weight,
                      "Weight of the boundary-preserving quadrics (0: borders erode freely)")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--preserve-volume", options->settings.preserve_volume,
                    "qem: place each new vertex so that the faces around the collapsed edge keep their volume "
                    "(Lindstrom-Turk's constraint): lower mean error, slower");
  command->add_option("--normal-weight", options->settings.normal_weight,
                      "qem, halfedge: weight of the per-vertex normals in the error metric (0: geometry only)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--color-weight", options->settings.color_weight,
                      "qem, halfedge: weight of the per-vertex colours in the error metric (0: geometry only)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--uv-weight", options->settings.uv_weight,
                      "qem, halfedge: weight of the per-vertex UVs in the error metric (0: geometry only)")
      ->check(CLI::NonNegativeNumber);
  command->add_option("--threads", options->settings.threads, "qem, halfedge: worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  command->add_flag("--measure", options->measure,
                    "Measure the result against the input with compare (Hausdorff, mean, RMS) and check validity");
  command->add_flag("--out-of-core", options->out_of_core,
                    "Stream a binary PLY too large for memory: quadric clustering, then pair contraction");
  command->add_option("--cluster-faces", options->cluster_faces,
                      "--out-of-core: faces of the clustered mesh (default 2 x the target, within "
                      "[min(target, 4M), max(target, 4M)])");
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  // Which paths read each option (src/simplify/: the SimplifySettings fields each method's code reads; out-of-core
  // reads the pair stage's); the options not listed (targets, --max-error, --absolute-error) apply to all, and so
  // does --threads: a resource limit, not a result (issue 3's contract lists it for every method), read by qem and
  // halfedge and reported as `threads` by all.
  const auto option = [command](const std::string& name) { return command->get_option(name); };
  const std::vector<MethodOption> method_options = {
      {option("--preserve-volume"), {"qem"}},
      {option("--normal-weight"), {"qem", "halfedge"}},
      {option("--color-weight"), {"qem", "halfedge"}},
      {option("--uv-weight"), {"qem", "halfedge"}},
      {option("--feature-angle"), {"vertex-removal"}},
      {option("--cluster-representative"), {"cluster"}},
      {option("--pair-distance"), {"pair", "out-of-core"}},
      {option("--preserve-boundary"),
       {"qem", "halfedge", "vertex-removal", "triangle-collapse", "pair", "out-of-core"}},  // all but cluster
      {option("--boundary-weight"), {"qem", "halfedge", "triangle-collapse", "pair", "out-of-core"}},
      {option("--cluster-faces"), {"out-of-core"}},
  };
  return [options, method, error, method_options, option] {
    // A unit flag with no value to apply it to would pass silently and leave a script's error stop relative.
    if (options->settings.error_is_absolute && error->count() == 0 && option("--pair-distance")->count() == 0) {
      std::fputs("meshlod simplify: --absolute-error needs --max-error or --pair-distance\n", stderr);
      return static_cast<int>(kUsageError);
    }
    const std::string refused =
        inapplicable_option_error(method_options, options->out_of_core ? "out-of-core" : options->method);
    if (!refused.empty()) {
      std::fputs((refused + "\n").c_str(), stderr);
      return static_cast<int>(kUsageError);
    }
    if (options->out_of_core) {
      if (method->count() > 0 || options->measure) {
        std::fputs("meshlod simplify: --out-of-core runs clustering then pair: no --method, no --measure\n", stderr);
        return static_cast<int>(kUsageError);
      }
      return run_out_of_core_simplify(options->input, options->output,
                                      {.simplify = options->settings, .cluster_faces = options->cluster_faces},
                                      options->common, options->write);
    }
    IndexedMesh mesh = read_input(options->input, options->common);
    SimplifySettings settings = options->settings;
    settings.method = options->method == "halfedge"            ? SimplifyMethod::halfedge
                      : options->method == "vertex-removal"    ? SimplifyMethod::vertex_removal
                      : options->method == "triangle-collapse" ? SimplifyMethod::triangle_collapse
                      : options->method == "cluster"           ? SimplifyMethod::cluster
                      : options->method == "pair"              ? SimplifyMethod::pair
                                                               : SimplifyMethod::qem;
    settings.cluster_representative =
        options->representative == "graded" ? ClusterRepresentative::graded : ClusterRepresentative::quadric;
    const IndexedMesh original = options->measure ? mesh : IndexedMesh{};
    ProgressBar bar(options->common, "simplify");
    settings.progress = bar.callback();
    const SimplifyResult result = simplify(mesh, settings);
    write_mesh(mesh, options->output, options->write);

    Json j;
    j["input"] = options->input;
    j["output"] = options->output;
    j["method"] = options->method;
    j["input_vertices"] = result.input_vertices;
    j["input_faces"] = result.input_faces;
    j["output_vertices"] = result.output_vertices;
    j["output_faces"] = result.output_faces;
    j["collapses"] = result.collapses;
    Json rejected = Json::object();
    for (std::size_t r = 0; r < result.rejected.size(); ++r) {
      rejected[reject_reason_name(static_cast<RejectReason>(r))] = result.rejected[r];
    }
    j["rejected"] = rejected;
    j["stop_reason"] = stop_reason_name(result.stop_reason);
    j["error"] = result.error;
    j["error_absolute"] = result.error_absolute;
    j["time_ms"] = result.time_ms;
    j["threads"] = settings.threads;
    print_line(options->common,
               fmt::format("{} -> {}: {} -> {} faces, {} -> {} vertices in {:.1f} ms ({}; stopped: {})",
                           options->input, options->output, result.input_faces, result.output_faces,
                           result.input_vertices, result.output_vertices, result.time_ms, options->method,
                           stop_reason_name(result.stop_reason)));
    print_line(options->common, fmt::format("  quadric error reached: {:.3e} of the diagonal ({:.6g} units)",
                                            result.error, result.error_absolute));
    if (options->measure) {
      const CompareResult distance = compare(original, mesh);
      const MeshInfo info = mesh_info(mesh, &original);
      const double d = distance.diagonal > 0 ? distance.diagonal : 1.0;
      j["measured"] = {{"hausdorff", distance.hausdorff / d},
                       {"mean", std::max(distance.a_to_b.mean, distance.b_to_a.mean) / d},
                       {"rms", std::max(distance.a_to_b.rms, distance.b_to_a.rms) / d},
                       {"samples", distance.samples},
                       {"manifold", info.manifold},
                       {"genus", info.genus ? Json(*info.genus) : Json(nullptr)},
                       {"degenerate_faces", info.degenerate_faces},
                       {"flipped_faces", *info.flipped_faces}};
      print_line(options->common,
                 fmt::format("  measured (relative to the diagonal): Hausdorff {:.3e}, mean {:.3e}, RMS {:.3e}",
                             distance.hausdorff / d, std::max(distance.a_to_b.mean, distance.b_to_a.mean) / d,
                             std::max(distance.a_to_b.rms, distance.b_to_a.rms) / d));
      print_line(options->common,
                 fmt::format("  validity: {}, genus {}, {} degenerate faces, {} flipped faces",
                             info.manifold ? "manifold" : "NOT manifold",
                             info.genus ? std::to_string(*info.genus) : "n/a", info.degenerate_faces,
                             *info.flipped_faces));
      const AttributeErrorResult attributes = attribute_error(original, mesh);
      Json attribute_json = Json::object();
      for (const auto& [name, e] : {std::pair{"normal", attributes.normal}, std::pair{"color", attributes.color},
                                    std::pair{"uv", attributes.uv}}) {
        if (e.samples == 0) continue;
        attribute_json[name] = {{"max", e.max}, {"mean", e.mean}};
        print_line(options->common, fmt::format("  {} deviation from the input: max {:.3g}, mean {:.3g}{}", name,
                                                e.max, e.mean, name == std::string("normal") ? " degrees" : ""));
      }
      if (!attribute_json.empty()) j["measured"]["attributes"] = attribute_json;
    }
    if (options->common.json) print_json(j);
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
