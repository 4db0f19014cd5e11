#include <chrono>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/io/atomic_file.hpp"
#include "meshlod/io/gltf.hpp"
#include "meshlod/multires/lod_chain.hpp"

// meshlod lod IN OUT --levels ... — a discrete LOD chain, as separate files or one glTF with MSFT_lod.
namespace meshlod::cli {
namespace {

// OUT.ext → OUT_lod<k>.ext: one file per level.
std::filesystem::path lod_level_path(const std::filesystem::path& out, std::size_t k) {
  std::filesystem::path p = out;
  p.replace_filename(fmt::format("{}_lod{}{}", out.stem().string(), k, out.extension().string()));
  return p;
}

}  // namespace

Action add_lod_command(CLI::App& app) {
  struct Options {
    CommonOptions common;
    std::string input, output, levels, method = "qem";
    double pixel_error = 1.0;
    double viewport_height = 1080.0;
    std::size_t samples = 0;
    WriteOptions write;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = app.add_subcommand("lod", "Build a chain of levels of detail, each simplified from the previous one");
  c->add_option("IN", o->input, "Input mesh file")->required();
  c->add_option("OUT", o->output,
                "Output: a .gltf/.glb gets every level as MSFT_lod; any other extension one file per level "
                "(OUT_lod0.ext is the input, OUT_lod1.ext the first target, ...)")
      ->required();
  c->add_option("--levels", o->levels,
                "Comma-separated targets: a ratio (0.5 or r0.5), a face count (2000 or f2000) or an error "
                "relative to the bounding-box diagonal (e0.01)")
      ->required()
      ->check(CLI::Validator(
          [](std::string& text) {
            try {
              (void)parse_lod_targets(text);
              return std::string();
            } catch (const InvalidInput& e) {
              return std::string(e.what());
            }
          },
          "LEVELS"));
  c->add_option("--method", o->method, "Simplification method")->check(CLI::IsMember({"qem", "halfedge"}));
  c->add_option("--pixel-error", o->pixel_error, "Screen-coverage hints: tolerated error in pixels")
      ->check(CLI::PositiveNumber);
  c->add_option("--viewport-height", o->viewport_height, "Screen-coverage hints: viewport height in pixels")
      ->check(CLI::PositiveNumber);
  c->add_option("--samples", o->samples, "Area samples of each level's error measurement (0 = compare's default)");
  add_write_flags(*c, o->write);
  add_common_flags(*c, o->common);
  return [o] {
    const IndexedMesh mesh = read_input(o->input, o->common);
    LodChainSettings settings{.targets = parse_lod_targets(o->levels),
                              .pixel_error = o->pixel_error,
                              .viewport_height = o->viewport_height,
                              .measure_samples = o->samples};
    settings.simplify.method = o->method == "halfedge" ? SimplifyMethod::halfedge : SimplifyMethod::qem;
    const auto t0 = std::chrono::steady_clock::now();
    const LodChain chain = build_lod_chain(mesh, settings);
    const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    const FileFormat format = format_from_path(o->output);
    const bool gltf = format == FileFormat::gltf || format == FileFormat::glb;
    std::vector<std::string> files;
    if (gltf) {
      std::vector<IndexedMesh> meshes;
      std::vector<double> coverage;
      for (const LodLevel& level : chain.levels) {
        meshes.push_back(level.mesh);
        coverage.push_back(level.screen_coverage);
      }
      write_file_atomically(o->output, write_gltf_lod(meshes, coverage, format == FileFormat::glb));
      files.push_back(o->output);
    } else {
      for (std::size_t k = 0; k < chain.levels.size(); ++k) {
        const std::filesystem::path p = lod_level_path(o->output, k);
        write_mesh(chain.levels[k].mesh, p, o->write);
        files.push_back(p.string());
      }
    }
    double simplify_ms = 0, measure_ms = 0;
    Json levels = Json::array();
    for (std::size_t k = 0; k < chain.levels.size(); ++k) {
      const LodLevel& level = chain.levels[k];
      simplify_ms += level.simplify_ms;
      measure_ms += level.measure_ms;
      print_line(o->common, fmt::format("level {}: {} faces, error {:.3e} of the diagonal ({:.4g} units), switch at "
                                        "screen coverage {:.4g}{}",
                                        k, level.mesh.face_count(), level.error, level.error_absolute,
                                        level.screen_coverage, gltf ? "" : " -> " + files[k]));
      levels.push_back({{"level", k}, {"faces", level.mesh.face_count()}, {"vertices", level.mesh.vertex_count()},
                        {"error", level.error}, {"error_absolute", level.error_absolute},
                        {"step_error_absolute", level.step_error_absolute},
                        {"screen_coverage", level.screen_coverage}, {"simplify_ms", level.simplify_ms},
                        {"measure_ms", level.measure_ms}, {"file", gltf ? files[0] : files[k]}});
    }
    print_line(o->common, fmt::format("{} -> {}: {} levels in {:.1f} ms (simplify {:.1f} ms, measure {:.1f} ms)",
                                      o->input, o->output, chain.levels.size(), build_ms, simplify_ms, measure_ms));
    if (o->common.json) {
      print_json({{"input", o->input}, {"output", o->output}, {"format", gltf ? "gltf_msft_lod" : "files"},
                  {"diagonal", chain.diagonal}, {"pixel_error", o->pixel_error},
                  {"viewport_height", o->viewport_height}, {"levels", levels}, {"build_ms", build_ms},
                  {"simplify_ms", simplify_ms}, {"measure_ms", measure_ms}});
    }
    return static_cast<int>(kSuccess);
  };
}

}  // namespace meshlod::cli
