#include <chrono>
#include <filesystem>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "cli_support.hpp"
#include "commands.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/multires/mt_format.hpp"
#include "meshlod/multires/multi_triangulation.hpp"

// meshlod mt build | extract | info — multi-triangulations in meshlod's .mt format (docs/FORMATS.md).
namespace meshlod::cli {
namespace {

double mt_ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// "X,Y,Z" → a point; "WxH" → a viewport. Throw InvalidInput; the option validators turn that into a usage error.
Vec3 parse_mt_point(const std::string& text) {
  Vec3 p;
  char c1 = 0, c2 = 0;
  std::istringstream in(text);
  if (!(in >> p.x() >> c1 >> p.y() >> c2 >> p.z()) || c1 != ',' || c2 != ',' || !in.eof() || !p.allFinite()) {
    throw InvalidInput("expected X,Y,Z, got '" + text + "'");
  }
  return p;
}

std::pair<int, int> parse_mt_viewport(const std::string& text) {
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || !in.eof() || w <= 0 || h <= 0) {
    throw InvalidInput("expected WxH with positive sizes, got '" + text + "'");
  }
  return {w, h};
}

template <typename Parse>
CLI::Validator mt_parses_as(Parse parse, const std::string& what) {
  return CLI::Validator(
      [parse](std::string& text) {
        try {
          (void)parse(text);
          return std::string();
        } catch (const InvalidInput& e) {
          return std::string(e.what());
        }
      },
      what);
}

Json mt_json(const MultiTriangulation& mt) {
  return {{"nodes", mt.node_count()},          {"arcs", mt.arc_count()},
          {"triangles", mt.triangle_count()},  {"vertices", mt.vertex_count()},
          {"base_faces", mt.base_faces()},     {"faces", mt.full_faces()},
          {"base_error", mt.base_error() / std::max(mt.diagonal(), 1e-300)},
          {"diagonal", mt.diagonal()},         {"clusters", mt.node_count()},
          {"groups", mt.group_count()},        {"levels", mt.level_count()},
          {"roots", mt.root_count()}};
}

Action add_mt_build(CLI::App& mt_app) {
  struct Options {
    CommonOptions common;
    std::string input, output;
    std::size_t base_faces = 1, cluster_triangles = 128, group_clusters = 8;
    int threads = 0;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = mt_app.add_subcommand("build", "Build the cluster DAG of a mesh as a multi-triangulation (.mt)");
  c->add_option("IN", o->input, "Input mesh file")->required();
  c->add_option("OUT", o->output, "Output .mt file")->required();
  c->add_option("--base-faces", o->base_faces, "Stop adding levels at this many faces (as far as the topology allows)");
  c->add_option("--cluster-triangles", o->cluster_triangles, "Largest cluster, in triangles")->check(CLI::Range(4, 256));
  c->add_option("--group-clusters", o->group_clusters, "Clusters simplified together")->check(CLI::Range(1, 64));
  c->add_option("--threads", o->threads, "Worker threads for the error bounds (0: all cores)")->check(CLI::NonNegativeNumber);
  add_common_flags(*c, o->common);
  return [o] {
    const IndexedMesh mesh = read_input(o->input, o->common);
    const MultiTriangulationSettings settings{.cluster_triangles = o->cluster_triangles,
                                              .group_clusters = o->group_clusters,
                                              .base_faces = std::max<std::size_t>(1, o->base_faces),
                                              .threads = o->threads};
    const auto t0 = std::chrono::steady_clock::now();
    const MultiTriangulation mt = MultiTriangulation::build(mesh, settings);
    const double build_ms = mt_ms_since(t0);
    write_multi_triangulation(mt, o->output);
    const std::uintmax_t bytes = std::filesystem::file_size(o->output);
    print_line(o->common, fmt::format("{} -> {}: {} clusters in {} groups over {} levels, {} triangles; base {} faces "
                                      "-> {} faces; {} bytes; build {:.1f} ms",
                                      o->input, o->output, mt.node_count(), mt.group_count(), mt.level_count(),
                                      mt.triangle_count(), mt.base_faces(), mt.full_faces(), bytes, build_ms));
    if (o->common.json) {
      Json j = mt_json(mt);
      j["input"] = o->input;
      j["output"] = o->output;
      j["bytes"] = bytes;
      j["build_ms"] = build_ms;
      j["threads"] = o->threads;
      print_json(j);
    }
    return static_cast<int>(kSuccess);
  };
}

Action add_mt_extract(CLI::App& mt_app) {
  struct Options {
    CommonOptions common;
    std::string input, output, eye, target, viewport = "1920x1080";
    double error = -1.0, fov = 60.0, pixel_error = 1.0;
    WriteOptions write;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = mt_app.add_subcommand("extract", "Write a cut of an .mt file: uniform error or view-dependent");
  c->add_option("IN", o->input, "Input .mt file")->required();
  c->add_option("OUT", o->output, "Output mesh file")->required();
  auto* error = c->add_option("--error", o->error, "Uniform error bound, relative to the bounding-box diagonal")
                    ->check(CLI::NonNegativeNumber);
  auto* eye = c->add_option("--eye", o->eye, "Camera position X,Y,Z")->check(mt_parses_as(parse_mt_point, "X,Y,Z"));
  auto* target = c->add_option("--target", o->target, "Point looked at X,Y,Z")->check(mt_parses_as(parse_mt_point, "X,Y,Z"));
  auto* fov = c->add_option("--fov", o->fov, "Vertical field of view in degrees")->check(CLI::Range(0.0, 180.0));
  auto* viewport =
      c->add_option("--viewport", o->viewport, "Viewport WxH in pixels")->check(mt_parses_as(parse_mt_viewport, "WxH"));
  auto* pixel = c->add_option("--pixel-error", o->pixel_error, "Tolerated screen-space error in pixels")
                    ->check(CLI::PositiveNumber);
  eye->needs(target);
  target->needs(eye);
  for (auto* view_option : {eye, target, fov, viewport, pixel}) error->excludes(view_option);
  add_write_flags(*c, o->write);
  add_common_flags(*c, o->common);
  return [o, eye] {
    const MultiTriangulation mt = read_multi_triangulation(o->input);
    const bool view_dependent = eye->count() > 0;
    if (!view_dependent && o->error < 0) {
      print_warning({}, "meshlod mt extract: give --error E or a camera (--eye X,Y,Z --target X,Y,Z)");
      return static_cast<int>(kUsageError);
    }
    MtView view;
    if (view_dependent) {
      const auto [w, h] = parse_mt_viewport(o->viewport);
      view = MtView{.eye = parse_mt_point(o->eye), .target = parse_mt_point(o->target),
                    .fov_degrees = o->fov, .viewport_width = w, .viewport_height = h, .pixel_error = o->pixel_error};
    }
    const auto t0 = std::chrono::steady_clock::now();
    const MtCut cut = view_dependent ? mt.extract(view) : mt.extract(o->error);
    const double extract_ms = mt_ms_since(t0);
    write_mesh(cut.mesh, o->output, o->write);
    const double rate = extract_ms > 0 ? static_cast<double>(cut.mesh.face_count()) / (extract_ms / 1000.0) : 0.0;
    print_line(o->common, fmt::format("{} -> {}: {} faces, {} vertices, {} clusters, {} of {} groups refined, error "
                                      "bound {:.3e} of the diagonal; extract {:.3f} ms ({:.3g} faces/s)",
                                      o->input, o->output, cut.mesh.face_count(), cut.mesh.vertex_count(), cut.clusters,
                                      cut.nodes_applied, mt.group_count(), cut.error_bound, extract_ms, rate));
    if (o->common.json) {
      print_json({{"input", o->input}, {"output", o->output}, {"mode", view_dependent ? "view" : "error"},
                  {"faces", cut.mesh.face_count()}, {"vertices", cut.mesh.vertex_count()},
                  {"nodes_applied", cut.nodes_applied}, {"nodes", mt.node_count()}, {"clusters", cut.clusters},
                  {"groups", mt.group_count()},
                  {"error_bound", cut.error_bound}, {"error_bound_absolute", cut.error_bound_absolute},
                  {"extract_ms", extract_ms}, {"faces_per_second", rate}});
    }
    return static_cast<int>(kSuccess);
  };
}

Action add_mt_info(CLI::App& mt_app) {
  struct Options {
    CommonOptions common;
    std::string input;
  };
  auto o = std::make_shared<Options>();
  CLI::App* c = mt_app.add_subcommand("info", "Describe an .mt file");
  c->add_option("IN", o->input, "Input .mt file")->required();
  add_common_flags(*c, o->common);
  return [o] {
    const MultiTriangulation mt = read_multi_triangulation(o->input);
    const auto bytes = std::filesystem::file_size(o->input);
    print_line(o->common, fmt::format("{}: {} clusters in {} groups over {} levels, {} arcs, {} triangles, {} vertices; "
                                      "base {} faces, full {} faces; {} bytes",
                                      o->input, mt.node_count(), mt.group_count(), mt.level_count(), mt.arc_count(),
                                      mt.triangle_count(), mt.vertex_count(), mt.base_faces(), mt.full_faces(), bytes));
    if (o->common.json) {
      Json j = mt_json(mt);
      j["input"] = o->input;
      j["bytes"] = bytes;
      print_json(j);
    }
    return static_cast<int>(kSuccess);
  };
}

}  // namespace

Action add_mt_command(CLI::App& app) {
  CLI::App* mt_app = app.add_subcommand("mt", "Multi-triangulations: build, extract (error or view), info (.mt files)");
  mt_app->require_subcommand(1);
  std::vector<std::pair<CLI::App*, Action>> subs;
  for (auto add : {add_mt_build, add_mt_extract, add_mt_info}) {
    const std::size_t before = mt_app->get_subcommands({}).size();
    Action action = add(*mt_app);
    subs.emplace_back(mt_app->get_subcommands({})[before], std::move(action));
  }
  return [subs] {
    for (const auto& [sub, action] : subs) {
      if (sub->parsed()) return action();
    }
    return static_cast<int>(kUsageError);
  };
}

}  // namespace meshlod::cli
