#include <chrono>
#include <memory>

#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/multires/pm_format.hpp"
#include "meshlod/multires/progressive_mesh.hpp"

// meshlod pm build | extract | info | geomorph — progressive meshes in meshlod's .pm format (docs/PROGRESSIVE.md).
namespace meshlod::cli {
namespace {

struct LevelChoice {
  std::size_t faces = 0;
  double ratio = 0;
  double error = -1;
  std::size_t level = static_cast<std::size_t>(-1);
};

// The level a --faces / --ratio / --error / --level choice names (full resolution when none is given).
std::size_t choose_level(const ProgressiveMesh& pm, const LevelChoice& c, std::size_t full_faces) {
  if (c.level != static_cast<std::size_t>(-1)) return std::min(c.level, pm.split_count());
  if (c.faces > 0) return pm.level_for_faces(c.faces);
  if (c.ratio > 0) return pm.level_for_faces(static_cast<std::size_t>(std::llround(c.ratio * static_cast<double>(full_faces))));
  if (c.error >= 0) return pm.level_for_error(c.error);
  return pm.split_count();
}

void add_level_options(CLI::App* command, LevelChoice& c, const std::string& prefix, const std::string& what) {
  auto* faces = command->add_option("--" + prefix + "faces", c.faces, "Coarsest level with at least this many faces" + what);
  auto* ratio = command->add_option("--" + prefix + "ratio", c.ratio, "Faces as a fraction of the full resolution" + what)
                    ->check(CLI::Range(0.0, 1.0));
  auto* error = command->add_option("--" + prefix + "error", c.error,
                                    "Coarsest level whose error is at most this (relative to the diagonal)" + what)
                    ->check(CLI::NonNegativeNumber);
  auto* level = command->add_option("--" + prefix + "level", c.level, "Number of vertex splits applied" + what);
  faces->excludes(ratio)->excludes(error)->excludes(level);
  ratio->excludes(error)->excludes(level);
  error->excludes(level);
}

Json file_json(const PmFileInfo& info) {
  return {{"bytes", info.bytes},
          {"base_bytes", info.base_bytes},
          {"vertex_splits", info.decoded_splits},
          {"header_vertex_splits", info.header_splits},
          {"truncated", info.truncated},
          {"position_bits", info.position_bits},
          {"quantization_step", info.quantization_step},
          {"bits_per_vertex", info.full_vertices ? 8.0 * static_cast<double>(info.bytes) / static_cast<double>(info.full_vertices) : 0.0}};
}

Action add_build(CLI::App& pm_app) {
  struct Options {
    CommonOptions common;
    std::string input, output, method = "halfedge";
    PmWriteSettings write;
    std::size_t base_faces = 1;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = pm_app.add_subcommand("build", "Record a simplification as a progressive mesh and write it as .pm");
  c->add_option("IN", o->input, "Input mesh file")->required();
  c->add_option("OUT", o->output, "Output .pm file")->required();
  c->add_option("--bits", o->write.position_bits, "Quantization bits per coordinate")->check(CLI::Range(4, 24));
  c->add_option("--base-faces", o->base_faces, "Simplify down to this many faces (as far as the topology allows)");
  c->add_option("--method", o->method, "Simplification method recorded")->check(CLI::IsMember({"qem", "halfedge"}));
  add_common_flags(*c, o->common);
  return [o] {
    const IndexedMesh mesh = read_input(o->input, o->common);
    ProgressiveMeshSettings settings;
    settings.simplify.method = o->method == "qem" ? SimplifyMethod::qem : SimplifyMethod::halfedge;
    settings.simplify.target_faces = std::max<std::size_t>(1, o->base_faces);
    const auto t0 = std::chrono::steady_clock::now();
    const ProgressiveMesh pm = ProgressiveMesh::build(mesh, settings);
    const auto t1 = std::chrono::steady_clock::now();
    const auto bytes = encode_progressive_mesh(pm, o->write);
    const auto t2 = std::chrono::steady_clock::now();
    write_progressive_mesh(pm, o->output, o->write);
    const std::size_t full_v = pm.vertex_count(pm.split_count());
    const double bpv = 8.0 * static_cast<double>(bytes.size()) / static_cast<double>(std::max<std::size_t>(1, full_v));
    const auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    print_line(o->common, fmt::format("{} -> {}: base {} faces + {} vertex splits -> {} faces; {} bytes, {:.2f} bits per vertex "
                                      "({} bits); build {:.1f} ms (simplify {:.1f} ms), encode {:.1f} ms",
                                      o->input, o->output, pm.base_faces(), pm.split_count(), pm.face_count(pm.split_count()),
                                      bytes.size(), bpv, o->write.position_bits, ms(t0, t1), pm.simplify_result().time_ms,
                                      ms(t1, t2)));
    if (o->common.json) {
      print_json({{"input", o->input}, {"output", o->output}, {"base_faces", pm.base_faces()},
                  {"base_vertices", pm.base_vertices()}, {"faces", pm.face_count(pm.split_count())},
                  {"vertices", full_v}, {"vertex_splits", pm.split_count()}, {"bytes", bytes.size()},
                  {"bits_per_vertex", bpv}, {"position_bits", o->write.position_bits},
                  {"build_ms", ms(t0, t1)}, {"simplify_ms", pm.simplify_result().time_ms}, {"encode_ms", ms(t1, t2)}});
    }
    return static_cast<int>(kSuccess);
  };
}

Action add_extract(CLI::App& pm_app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    LevelChoice level;
    WriteOptions write;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = pm_app.add_subcommand("extract", "Write one level of a .pm file as a mesh");
  c->add_option("IN", o->input, "Input .pm file")->required();
  c->add_option("OUT", o->output, "Output mesh file")->required();
  add_level_options(c, o->level, "", "");
  add_write_flags(*c, o->write);
  add_common_flags(*c, o->common);
  return [o] {
    PmFileInfo info;
    ProgressiveMesh pm = read_progressive_mesh(o->input, &info);
    const std::size_t k = choose_level(pm, o->level, info.full_faces);
    const auto t0 = std::chrono::steady_clock::now();
    pm.set_level(k);
    const double refine_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const IndexedMesh mesh = pm.mesh();
    write_mesh(mesh, o->output, o->write);
    print_line(o->common, fmt::format("{} -> {}: level {} of {}: {} faces, {} vertices, error {:.3e} of the diagonal",
                                      o->input, o->output, k, pm.split_count(), mesh.face_count(), mesh.vertex_count(),
                                      pm.level_error(k)));
    if (o->common.json) {
      Json j = file_json(info);
      j["input"] = o->input;
      j["output"] = o->output;
      j["level"] = k;
      j["faces"] = mesh.face_count();
      j["vertices"] = mesh.vertex_count();
      j["error"] = pm.level_error(k);
      j["refine_ms"] = refine_ms;
      print_json(j);
    }
    return static_cast<int>(kSuccess);
  };
}

Action add_info(CLI::App& pm_app) {
  struct Options {
    CommonOptions common;
    std::string input;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = pm_app.add_subcommand("info", "Describe a .pm file");
  c->add_option("IN", o->input, "Input .pm file")->required();
  add_common_flags(*c, o->common);
  return [o] {
    PmFileInfo info;
    ProgressiveMesh pm = read_progressive_mesh(o->input, &info);
    const std::size_t n = pm.split_count();
    print_line(o->common, fmt::format("{}: base {} faces / {} vertices, {} vertex splits -> {} faces / {} vertices; {} bytes, "
                                      "{:.2f} bits per vertex; {} bits per coordinate{}",
                                      o->input, pm.base_faces(), pm.base_vertices(), n, pm.face_count(n),
                                      pm.vertex_count(n), info.bytes,
                                      8.0 * static_cast<double>(info.bytes) / static_cast<double>(std::max<std::size_t>(1, info.full_vertices)),
                                      info.position_bits, info.truncated ? " (truncated)" : ""));
    if (o->common.json) {
      Json j = file_json(info);
      j["input"] = o->input;
      j["base_faces"] = pm.base_faces();
      j["base_vertices"] = pm.base_vertices();
      j["faces"] = pm.face_count(n);
      j["vertices"] = pm.vertex_count(n);
      j["base_error"] = pm.level_error(0);
      print_json(j);
    }
    return static_cast<int>(kSuccess);
  };
}

Action add_geomorph(CLI::App& pm_app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    LevelChoice from, to;
    double t = 0.5;
    WriteOptions write;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = pm_app.add_subcommand("geomorph", "Write a mesh interpolated between two levels of a .pm file");
  c->add_option("IN", o->input, "Input .pm file")->required();
  c->add_option("OUT", o->output, "Output mesh file")->required();
  c->add_option("--from", o->from.faces, "Coarser level, as a face count");
  c->add_option("--to", o->to.faces, "Finer level, as a face count");
  c->add_option("--t", o->t, "Interpolation parameter: 0 = the coarser level, 1 = the finer one")->check(CLI::Range(0.0, 1.0));
  add_write_flags(*c, o->write);
  add_common_flags(*c, o->common);
  return [o] {
    PmFileInfo info;
    ProgressiveMesh pm = read_progressive_mesh(o->input, &info);
    const std::size_t a = choose_level(pm, o->from, info.full_faces);
    const std::size_t b = choose_level(pm, o->to, info.full_faces);
    const Geomorph g = pm.geomorph(a, b);
    const IndexedMesh mesh = g.at(o->t);
    write_mesh(mesh, o->output, o->write);
    print_line(o->common, fmt::format("{} -> {}: geomorph between levels {} and {} at t = {}: {} faces", o->input,
                                      o->output, std::min(a, b), std::max(a, b), o->t, mesh.face_count()));
    if (o->common.json) {
      print_json({{"input", o->input}, {"output", o->output}, {"from_level", std::min(a, b)},
                  {"to_level", std::max(a, b)}, {"from_faces", pm.face_count(std::min(a, b))},
                  {"to_faces", pm.face_count(std::max(a, b))}, {"t", o->t}, {"faces", mesh.face_count()},
                  {"vertices", mesh.vertex_count()}});
    }
    return static_cast<int>(kSuccess);
  };
}

}  // namespace

Action add_pm_command(CLI::App& app) {
  CLI::App* pm_app = app.add_subcommand("pm", "Progressive meshes: build, extract, info, geomorph (.pm files)");
  pm_app->require_subcommand(1);
  std::vector<std::pair<CLI::App*, Action>> subs;
  for (auto add : {add_build, add_extract, add_info, add_geomorph}) {
    const std::size_t before = pm_app->get_subcommands({}).size();
    Action action = add(*pm_app);
    subs.emplace_back(pm_app->get_subcommands({})[before], std::move(action));
  }
  return [subs] {
    for (const auto& [sub, action] : subs) {
      if (sub->parsed()) return action();
    }
    return static_cast<int>(kUsageError);
  };
}

}  // namespace meshlod::cli
