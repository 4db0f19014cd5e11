// End-to-end comparison of meshlod's simplifier with its peers, in one process:
//   meshlod qem, meshlod halfedge, meshopt_simplify (meshoptimizer), CGAL edge_collapse with the Garland–Heckbert
//   plane policies and with the Lindstrom–Turk policies.
// For every mesh and target ratio it prints the thread CPU time and the wall time of the simplification alone
// (best of --repeat runs; the input copy and peers' mesh conversion are outside), input triangles per CPU second, the output face count, and the quality: Metro distances (metrics::compare,
// mean and Hausdorff, relative to the input's bounding-box diagonal) and the faces flipped against the input.
//
// Usage: simplify_bench [--repeat N] [--samples N] [--ratios 0.1,0.01] [--methods qem,meshopt,...] mesh.off...
// --methods keeps the methods whose name contains one of the given words (e.g. "qem,meshopt").
// The CGAL demo meshes: tar xzf /usr/share/doc/libcgal-dev/data.tar.gz -C /tmp  (data/meshes/*.off)

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <meshoptimizer.h>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/simplify/simplify.hpp"

namespace {

using meshlod::Index;
using meshlod::IndexedMesh;
using Clock = std::chrono::steady_clock;

// A minimal OFF reader (triangles and polygons fanned): the bench stays independent of the io module's options.
IndexedMesh read_off(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string word;
  in >> word;
  if (word != "OFF") throw std::runtime_error(path + ": not an OFF file");
  std::size_t nv = 0, nf = 0, ne = 0;
  in >> nv >> nf >> ne;
  IndexedMesh m;
  m.positions.resize(nv);
  for (auto& p : m.positions) in >> p.x() >> p.y() >> p.z();
  for (std::size_t f = 0; f < nf; ++f) {
    std::size_t n = 0;
    in >> n;
    std::vector<Index> poly(n);
    for (auto& i : poly) in >> i;
    for (std::size_t k = 1; k + 1 < n; ++k) m.add_triangle(poly[0], poly[k], poly[k + 1]);
    std::string rest;
    std::getline(in, rest);  // optional colour
  }
  if (!in) throw std::runtime_error(path + ": truncated");
  return m;
}

using SurfaceMesh = CGAL::Surface_mesh<CGAL::Simple_cartesian<double>::Point_3>;
namespace SMS = CGAL::Surface_mesh_simplification;

SurfaceMesh to_cgal(const IndexedMesh& m) {
  SurfaceMesh sm;
  std::vector<SurfaceMesh::Vertex_index> vs;
  vs.reserve(m.vertex_count());
  for (const auto& p : m.positions) vs.push_back(sm.add_vertex({p.x(), p.y(), p.z()}));
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    const auto t = m.triangle(f);
    sm.add_face(vs[t[0]], vs[t[1]], vs[t[2]]);
  }
  return sm;
}

IndexedMesh from_cgal(const SurfaceMesh& sm) {
  IndexedMesh m;
  std::vector<Index> remap(sm.num_vertices() + sm.number_of_removed_vertices(), meshlod::kInvalidIndex);
  for (const auto v : sm.vertices()) {
    remap[v.idx()] = static_cast<Index>(m.positions.size());
    const auto& p = sm.point(v);
    m.positions.emplace_back(p.x(), p.y(), p.z());
  }
  for (const auto f : sm.faces()) {
    std::vector<Index> c;
    for (const auto v : CGAL::vertices_around_face(sm.halfedge(f), sm)) c.push_back(remap[v.idx()]);
    if (c.size() == 3) m.add_triangle(c[0], c[1], c[2]);
  }
  return m;
}

// CPU time of this thread: on a machine shared with other jobs, wall time measures the scheduler. All methods run
// single-threaded on this thread, so the figures compare like with like.
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}
struct Timer {
  double cpu0 = thread_cpu_ms();
  Clock::time_point wall0 = Clock::now();
};

struct Run {
  double ms = 0;       // thread CPU time
  double wall_ms = 0;  // wall time
  IndexedMesh output;
  void stop(const Timer& t);
};
void Run::stop(const Timer& t) {
  ms = thread_cpu_ms() - t.cpu0;
  wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t.wall0).count();
}

// Best wall time of `repeat` runs of `simplify_once`, which returns the simplified mesh and its algorithm time.
Run best_of(int repeat, const std::function<Run()>& simplify_once) {
  Run best;
  best.ms = std::numeric_limits<double>::infinity();
  for (int i = 0; i < repeat; ++i) {
    Run r = simplify_once();
    if (r.ms < best.ms) best = std::move(r);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  std::size_t samples = 200000;
  std::vector<double> ratios = {0.1, 0.01};
  std::vector<std::string> files;
  std::vector<std::string> method_filter;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--samples" && i + 1 < argc) {
      samples = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--ratios" && i + 1 < argc) {
      ratios.clear();
      std::stringstream ss(argv[++i]);
      std::string item;
      while (std::getline(ss, item, ',')) ratios.push_back(std::stod(item));
    } else if (a == "--methods" && i + 1 < argc) {
      std::stringstream ss(argv[++i]);
      std::string item;
      while (std::getline(ss, item, ',')) method_filter.push_back(item);
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr,
                 "usage: simplify_bench [--repeat N] [--samples N] [--ratios 0.1,0.01] [--methods a,b] mesh.off...\n");
    return 2;
  }

  std::printf("%-22s %6s %-22s %9s %9s %9s %8s %11s %11s %7s\n", "mesh", "ratio", "method", "cpu_ms", "wall_ms",
              "Mtri/s", "faces", "mean_rel", "hausd_rel", "flipped");
  for (const std::string& path : files) {
    const IndexedMesh input = read_off(path);
    const std::string name = path.substr(path.find_last_of('/') + 1);
    const std::size_t in_faces = input.face_count();
    std::vector<float> fpos;
    for (const auto& p : input.positions) {
      fpos.push_back(static_cast<float>(p.x()));
      fpos.push_back(static_cast<float>(p.y()));
      fpos.push_back(static_cast<float>(p.z()));
    }

    for (const double ratio : ratios) {
      const auto target = static_cast<std::size_t>(ratio * static_cast<double>(in_faces) + 0.5);
      struct Method {
        const char* name;
        std::function<Run()> run;
      };
      const auto meshlod_run = [&](meshlod::SimplifyMethod method) {
        return [&, method] {
          Run r;
          r.output = input;
          const Timer t0;
          meshlod::simplify(r.output, {.method = method, .target_faces = target});
          r.stop(t0);
          return r;
        };
      };
      const std::vector<Method> methods = {
          {"meshlod-qem", meshlod_run(meshlod::SimplifySettings{}.method)},
          {"meshlod-halfedge", meshlod_run(meshlod::SimplifyMethod::halfedge)},
          {"meshopt_simplify",
           [&] {
             Run r;
             std::vector<unsigned> out(input.indices.size());
             const Timer t0;
             const std::size_t n = meshopt_simplify(out.data(), input.indices.data(), input.indices.size(),
                                                    fpos.data(), input.vertex_count(), 3 * sizeof(float), 3 * target,
                                                    1.0f, 0, nullptr);
             r.stop(t0);
             r.output.positions = input.positions;
             r.output.indices.assign(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
             return r;
           }},
          {"cgal-garland-heckbert",
           [&] {
             Run r;
             SurfaceMesh sm = to_cgal(input);
             // CGAL stops on an edge count: E = 3F/2 on a closed mesh.
             const SMS::Count_stop_predicate<SurfaceMesh> stop(target * 3 / 2);
             const Timer t0;
             SMS::GarlandHeckbert_plane_policies<SurfaceMesh, CGAL::Simple_cartesian<double>> gh(sm);
             SMS::edge_collapse(sm, stop, CGAL::parameters::get_cost(gh.get_cost()).get_placement(gh.get_placement()));
             r.stop(t0);
             r.output = from_cgal(sm);
             return r;
           }},
          {"cgal-lindstrom-turk",
           [&] {
             Run r;
             SurfaceMesh sm = to_cgal(input);
             const SMS::Count_stop_predicate<SurfaceMesh> stop(target * 3 / 2);
             const Timer t0;
             SMS::edge_collapse(sm, stop,
                                CGAL::parameters::get_cost(SMS::LindstromTurk_cost<SurfaceMesh>())
                                    .get_placement(SMS::LindstromTurk_placement<SurfaceMesh>()));
             r.stop(t0);
             r.output = from_cgal(sm);
             return r;
           }},
      };
      for (const Method& m : methods) {
        const std::string method_name = m.name;
        if (!method_filter.empty() &&
            std::none_of(method_filter.begin(), method_filter.end(),
                         [&](const std::string& w) { return method_name.find(w) != std::string::npos; })) {
          continue;
        }
        const Run r = best_of(repeat, m.run);
        const meshlod::CompareResult cmp =
            meshlod::compare(input, r.output, {.samples = samples, .seed = 1, .threads = 1});
        const meshlod::MeshInfo info = meshlod::mesh_info(r.output, &input);
        std::printf("%-22s %6.3f %-22s %9.2f %9.2f %9.3f %8zu %11.3e %11.3e %7zu\n", name.c_str(), ratio, m.name,
                    r.ms, r.wall_ms, static_cast<double>(in_faces) / (r.ms * 1e3), r.output.face_count(),
                    0.5 * (cmp.a_to_b.mean + cmp.b_to_a.mean) / cmp.diagonal, cmp.hausdorff / cmp.diagonal,
                    info.flipped_faces.value_or(0));
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
