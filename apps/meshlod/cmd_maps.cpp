#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/io/atomic_file.hpp"
#include "meshlod/maps/chart_uvs.hpp"
#include "meshlod/maps/dk_hierarchy.hpp"
#include "meshlod/maps/orientation.hpp"
#include "meshlod/maps/remesh.hpp"
#include "meshlod/maps/verified_remesh.hpp"
#include "meshlod/metrics/compare.hpp"

namespace meshlod::cli {
namespace {

// The --features file: "e A B" tags the mesh edge between vertices A and B, "v A" tags vertex A (0-based);
// '#' starts a comment. Throws IoError naming the line of a malformed entry.
void read_features(const std::string& path, maps::HierarchySettings& settings) {
  std::ifstream in(path);
  if (!in) throw IoError(path, {}, "cannot open the features file");
  std::string line;
  std::uint64_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::string kind;
    if (!(fields >> kind)) continue;
    long long a = -1, b = -1;
    const bool ok = kind == "e" ? static_cast<bool>(fields >> a >> b) : kind == "v" && static_cast<bool>(fields >> a);
    std::string rest;
    if (!ok || (fields >> rest) || a < 0 || a > 0xfffffffe || (kind == "e" && (b < 0 || b > 0xfffffffe))) {
      throw IoError(path, {.line = number, .byte_offset = std::nullopt}, "expected 'e A B' or 'v A' with vertex indices");
    }
    if (kind == "e") {
      settings.feature_edges.push_back({static_cast<Index>(a), static_cast<Index>(b)});
    } else {
      settings.feature_vertices.push_back(static_cast<Index>(a));
    }
  }
}

// Π as text: one line per original vertex, "base_face b0 b1 b2" (-1 0 0 0 for a vertex no face uses).
std::string parameter_text(const maps::Hierarchy& h) {
  std::string text = "# meshlod maps parameterization: per original vertex, base_face b0 b1 b2\n";
  for (const maps::DomainPoint& p : h.parameter) {
    if (p.face == kInvalidIndex) {
      text += "-1 0 0 0\n";
    } else {
      text += fmt::format("{} {:.17g} {:.17g} {:.17g}\n", p.face, p.barycentric[0], p.barycentric[1], p.barycentric[2]);
    }
  }
  return text;
}

}  // namespace

Action add_maps_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string input, output, features, base_output, param_output, param_uv_output;
    double tolerance = 0;
    int uniform_levels = -1;
    int max_level = 12;
    maps::HierarchySettings settings;
    WriteOptions write;
  };
  auto options = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand(
      "maps", "MAPS: parameterize over a coarse base domain and remesh with subdivision connectivity");
  command->add_option("IN", options->input, "Input mesh file (a closed or bounded manifold)")->required();
  command->add_option("OUT", options->output, "Output remesh file")->required();
  command->add_option("--tolerance", options->tolerance,
                                        "Adaptive remesh: the bound on the distance of the original vertices to the "
                                        "remesh, relative to the largest side of the bounding box")
                        ->check(CLI::PositiveNumber);
  command->add_option("--uniform-levels", options->uniform_levels,
                                      "Uniform remesh: 1:4 subdivision levels of the base domain instead")
                      ->check(CLI::Range(0, 10));
  command->add_option("--max-level", options->max_level, "Adaptive remesh: deepest subdivision level")
      ->check(CLI::Range(0, 16));
  command->add_option("--feature-angle", options->settings.feature_angle_degrees,
                      "Edges whose face normals differ by more than this many degrees are features (0: none)")
      ->check(CLI::Range(0.0, 180.0));
  CLI::Option* cone_option = command->add_option("--max-normal-cone", options->settings.max_normal_cone_degrees,
                      "Keep a vertex whose 1-ring bends by more than this many degrees from its mean normal "
                      "(default 75, then 60 and 45 while an adaptive remesh misses the bound; 90 or more: "
                      "no stopping rule)")
      ->check(CLI::Range(1.0, 180.0));
  command->add_option("--features", options->features,
                      "File of user features: lines 'e A B' (edge) and 'v A' (vertex), 0-based vertex indices");
  command->add_option("--base", options->base_output, "Also write the base domain to this mesh file");
  command->add_option("--param", options->param_output,
                      "Also write the parameterization: one line per original vertex, base_face b0 b1 b2");
  command->add_option("--param-uv", options->param_uv_output,
                      "Also write the input mesh with corner UVs: each base triangle a chart of an atlas in the "
                      "unit square (.obj, .gltf, .glb)");
  add_write_flags(*command, options->write);
  add_common_flags(*command, options->common);
  return [options, cone_option] {
    const bool is_uniform = options->uniform_levels >= 0;
    if (!is_uniform && !(options->tolerance > 0)) {
      std::fputs("meshlod maps: give --tolerance EPS (adaptive) or --uniform-levels M\n", stderr);
      return static_cast<int>(kUsageError);
    }
    if (!options->param_uv_output.empty()) {
      const FileFormat format = options->write.format != FileFormat::automatic
                                    ? options->write.format
                                    : format_from_path(options->param_uv_output);
      if (format != FileFormat::obj && format != FileFormat::gltf && format != FileFormat::glb) {
        std::fprintf(stderr, "meshlod maps: %s: --param-uv must be OBJ or glTF (the formats that store corner UVs)\n",
                     options->param_uv_output.c_str());
        return static_cast<int>(kUsageError);
      }
    }
    const auto start = std::chrono::steady_clock::now();
    IndexedMesh mesh = read_input(options->input, options->common);
    // Faces listed with random windings are re-oriented first; only a non-orientable surface is refused.
    const std::size_t reoriented = mesh.is_triangle_mesh() ? maps::orient_for_hierarchy(mesh) : 0;
    if (!options->features.empty()) read_features(options->features, options->settings);
    // Without --max-normal-cone, an adaptive remesh that misses the bound is retried keeping every original
    // triangle in a star of the base (HierarchySettings::keep_triangles_in_stars), then also with narrower cones
    // (a larger base where the surface bends); the first to meet it is kept, else the one nearest to it.
    struct Attempt {
      double cone;
      bool keeps_triangles_in_stars;
    };
    const std::vector<Attempt> attempts =
        is_uniform || cone_option->count() > 0
            ? std::vector<Attempt>{{options->settings.max_normal_cone_degrees, false}}
            : std::vector<Attempt>{{75, false}, {75, true}, {60, true}, {45, true}, {30, true}};
    // An adaptive remesh is measured against the input (compare(), as `meshlod compare` does) and rebuilt with a
    // tighter internal tolerance while its distance exceeds the bound (maps::verified_adaptive_remesh). The check
    // samples each surface twice per input face, from 25,000 up to an eighth of compare()'s default 10^6; a
    // remesh that passes it is measured at the default, which is also the measurement reported below.
    // A remesh the check passes is then proved within the bound (certify_hausdorff_within()), and measured at
    // compare()'s default only where that proof fails. The check measures every input vertex exactly
    // (max_vertex_error) since it is the measurement kept with a certified remesh.
    const CompareSettings check{.samples = std::clamp<std::size_t>(2 * mesh.face_count(), 25000, 125000),
                                .threads = 0,
                                .per_vertex_error = true};
    const CompareSettings measure{.threads = 0, .per_vertex_error = true};
    maps::Hierarchy h;
    maps::VerifiedRemeshResult r;
    Attempt kept = attempts.front();
    for (const Attempt& attempt : attempts) {
      maps::HierarchySettings settings = options->settings;
      settings.max_normal_cone_degrees = attempt.cone;
      settings.keep_triangles_in_stars = attempt.keeps_triangles_in_stars;
      maps::Hierarchy hierarchy = maps::build_hierarchy(mesh, settings);
      maps::VerifiedRemeshResult remesh;
      if (is_uniform) {  // one attempt, nothing to verify
        remesh.remesh = maps::uniform_remesh(mesh, hierarchy, options->uniform_levels);
        remesh.rounds = 1;
      } else {
        remesh = maps::verified_adaptive_remesh(
            mesh, hierarchy,
            {.remesh = {.tolerance = options->tolerance, .max_level = options->max_level},
             .check = check,
             .confirm = measure,
             .certificate = {.threads = 0}});
      }
      if (&attempt == &attempts.front() || remesh.distances.hausdorff < r.distances.hausdorff) {
        h = std::move(hierarchy);
        r = std::move(remesh);
        kept = attempt;
      }
      if (r.is_verified) break;
    }
    const double cone = kept.cone;
    const double time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    write_mesh(r.remesh.mesh, options->output, options->write);
    if (!options->base_output.empty()) write_mesh(h.base, options->base_output, options->write);
    if (!options->param_output.empty()) write_file_atomically(options->param_output, parameter_text(h));
    std::optional<maps::ChartUvs> uvs;
    if (!options->param_uv_output.empty()) {
      uvs = maps::chart_uvs(mesh, h);
      write_mesh(uvs->mesh, options->param_uv_output, options->write);
    }

    // Measured, not estimated: Metro distances between the input and the remesh, relative to B.
    const CompareResult c = is_uniform ? compare(mesh, r.remesh.mesh, measure) : r.distances;
    const double b = maps::largest_box_side(mesh);
    float vertex_max = 0;
    for (const float d : c.a_vertex_distance) vertex_max = std::max(vertex_max, d);
    const double measured = is_uniform ? c.hausdorff : r.measured_distance();
    const double max_error = b > 0 ? measured / b : 0;
    const double vertex_error = b > 0 ? vertex_max / b : 0;
    if (options->common.json) {
      Json j;
      j["input"] = options->input;
      j["output"] = options->output;
      j["mode"] = is_uniform ? "uniform" : "adaptive";
      j["input_vertices"] = mesh.vertex_count();
      j["input_faces"] = mesh.face_count();
      j["reoriented_faces"] = reoriented;
      j["max_normal_cone"] = cone;
      j["triangles_in_stars"] = kept.keeps_triangles_in_stars;
      j["levels"] = h.levels;
      j["base_vertices"] = h.base.vertex_count();
      j["base_faces"] = h.base.face_count();
      j["feature_edges"] = h.feature_edges;
      j["fixed_vertices"] = h.fixed_vertices;
      j["folded_triangles"] = h.folded_triangles;
      j["output_vertices"] = r.remesh.mesh.vertex_count();
      j["output_faces"] = r.remesh.mesh.face_count();
      j["subdivision_levels"] = r.remesh.max_level;
      if (is_uniform) {
        j["tolerance"] = nullptr;
        j["remesh_tolerance"] = nullptr;
        j["bound_met"] = r.remesh.is_bound_met;
      } else {
        j["tolerance"] = options->tolerance;
        j["remesh_tolerance"] = r.remesh_tolerance;
        j["bound_met"] = r.is_verified;
      }
      j["bound_certified"] = r.is_certified;
      if (r.is_certified) {
        j["max_error_bound"] = b > 0 ? r.certificate.upper_bound / b : 0;
      } else {
        j["max_error_bound"] = nullptr;
      }
      j["remesh_rounds"] = r.rounds;
      j["max_error"] = max_error;
      j["max_vertex_error"] = vertex_error;
      j["hausdorff"] = measured;
      j["box_side"] = b;
      j["approximate_points"] = r.remesh.approximate_points;
      if (uvs) {
        j["uv_gutter"] = uvs->atlas.reach();
        j["uv_straddling_faces"] = uvs->straddling_faces;
        j["uv_overreaching_faces"] = uvs->overreaching_faces;
        j["uv_unplaced_faces"] = uvs->unplaced_faces;
        j["uv_flipped_faces"] = uvs->flipped_faces;
      }
      j["hierarchy_ms"] = h.seconds * 1000;
      j["remesh_ms"] = r.remesh.seconds * 1000;
      j["time_ms"] = time_ms;
      print_json(j);
    }
    print_line(options->common,
               fmt::format("{} -> {}: {} levels, base {} faces, remesh {} faces ({}), max error {:.4g} of B "
                           "(vertices {:.4g}), {:.0f} ms",
                           options->input, options->output, h.levels, h.base.face_count(), r.remesh.mesh.face_count(),
                           is_uniform ? fmt::format("uniform x{}", options->uniform_levels)
                                      : fmt::format("tolerance {:g}", options->tolerance),
                           max_error, vertex_error, time_ms));
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
