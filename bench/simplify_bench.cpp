// End-to-end comparison of meshlod's simplifier with its peers, in one process:
//   meshlod qem, meshlod halfedge, meshopt_simplify (meshoptimizer), CGAL edge_collapse with the Garland–Heckbert
//   plane policies and with the Lindstrom–Turk policies, OpenMesh's decimater (quadric module with the
//   normal-flipping module, 90°), and Open3D's SimplifyQuadricDecimation when libopen3d-dev is installed.
//   MeshLab's quadric edge collapse runs as its own process: bench/simplify_meshlab.sh.
// For every mesh and target ratio it prints the thread CPU time and the wall time of the simplification alone
// (best of --repeat runs; the input copy and peers' mesh conversion are outside), input triangles per CPU second,
// the output face count, and the quality: Metro distances (metrics::compare, mean and Hausdorff, relative to the
// input's bounding-box diagonal), faces flipped against the input and the validity counts of mesh_info() (what
// `meshlod info --reference` prints): non-manifold edges, degenerate faces, genus (-1: not a closed oriented
// manifold).
// Memory: heap_MB is the heap high-water mark of one run (bench/heap_high_water.hpp: bytes through operator new)
// above what was live before it, from the conversion of the input into the method's own structure to the end of the
// simplification: the method's input, its working memory and its output. rss_MB is the process's peak RSS so far
// (getrusage), read before any error is measured: with one mesh, one ratio and one method per invocation it is the
// whole process's peak, the input as the bench holds it included.
//
// Usage: simplify_bench [--repeat N] [--samples N] [--ratios 0.1,0.01] [--methods qem,meshopt,...] mesh...
// --methods keeps the methods whose name contains one of the given words (e.g. "qem,meshopt"). Meshes are read with
// meshlod's I/O (OFF, PLY, OBJ, ...).
// The CGAL demo meshes: tar xzf /usr/share/doc/libcgal-dev/data.tar.gz -C /tmp  (data/meshes/*.off)

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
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
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <meshoptimizer.h>
#include <sys/resource.h>
#ifdef MESHLOD_HAVE_OPEN3D
#include <open3d/geometry/TriangleMesh.h>
#endif

#include "heap_high_water.hpp"
#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/io/mesh_io.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "openmesh_conversion.hpp"

namespace {

using meshlod::Index;
using meshlod::IndexedMesh;
using Clock = std::chrono::steady_clock;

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

struct OmTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<OmTraits>;

// The faces not deleted by the decimater, over the vertices they use (no garbage collection needed).
IndexedMesh from_openmesh(const OmMesh& om) {
  IndexedMesh m;
  std::vector<Index> remap(om.n_vertices(), meshlod::kInvalidIndex);
  for (const auto f : om.faces()) {
    Index c[3];
    int k = 0;
    for (const auto v : om.fv_range(f)) {
      auto& r = remap[static_cast<std::size_t>(v.idx())];
      if (r == meshlod::kInvalidIndex) {
        r = static_cast<Index>(m.positions.size());
        const auto& p = om.point(v);
        m.positions.emplace_back(p[0], p[1], p[2]);
      }
      if (k < 3) c[k] = r;
      ++k;
    }
    if (k == 3) m.add_triangle(c[0], c[1], c[2]);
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
  std::size_t heap_peak = 0;  // meshlod::bench::heap_peak_bytes() when the simplification ended
  std::size_t heap_bytes = 0;  // heap_peak above the bytes live before the run (set by best_of)
  IndexedMesh output;
  void stop(const Timer& t);
};
void Run::stop(const Timer& t) {
  ms = thread_cpu_ms() - t.cpu0;
  wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t.wall0).count();
  heap_peak = meshlod::bench::heap_peak_bytes();
}

// Best CPU time of `repeat` runs of `simplify_once`, which returns the simplified mesh and its algorithm time; the
// largest heap high-water mark of the runs.
Run best_of(int repeat, const std::function<Run()>& simplify_once) {
  Run best;
  best.ms = std::numeric_limits<double>::infinity();
  std::size_t heap_bytes = 0;
  for (int i = 0; i < repeat; ++i) {
    meshlod::bench::heap_reset_peak();
    const std::size_t live_before = meshlod::bench::heap_live_bytes();
    Run r = simplify_once();
    heap_bytes = std::max(heap_bytes, r.heap_peak - live_before);
    if (r.ms < best.ms) best = std::move(r);
  }
  best.heap_bytes = heap_bytes;
  return best;
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kB on Linux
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
                 "usage: simplify_bench [--repeat N] [--samples N] [--ratios 0.1,0.01] [--methods a,b] mesh...\n");
    return 2;
  }

  std::printf("%-22s %6s %-22s %9s %9s %9s %8s %11s %11s %11s %7s %6s %6s %5s %8s %8s\n", "mesh", "ratio", "method",
              "cpu_ms", "wall_ms", "Mtri/s", "faces", "mean_rel", "rms_rel", "hausd_rel", "flipped", "nm_edg", "degen", "genus",
              "heap_MB", "rss_MB");
  for (const std::string& path : files) {
    const IndexedMesh input = meshlod::read_mesh(path);
    const std::string name = path.substr(path.find_last_of('/') + 1);
    const std::size_t in_faces = input.face_count();

    for (const double ratio : ratios) {
      const auto target = static_cast<std::size_t>(ratio * static_cast<double>(in_faces) + 0.5);
      struct Method {
        const char* name;
        std::function<Run()> run;
      };
      const auto meshlod_run = [&](meshlod::SimplifyMethod method, bool preserve_volume = false) {
        return [&, method, preserve_volume] {
          Run r;
          r.output = input;
          const Timer t0;
          meshlod::simplify(r.output, {.method = method, .target_faces = target, .preserve_volume = preserve_volume});
          r.stop(t0);
          return r;
        };
      };
      const std::vector<Method> methods = {
          {"meshlod-qem", meshlod_run(meshlod::SimplifySettings{}.method)},
          {"meshlod-qem-volume", meshlod_run(meshlod::SimplifyMethod::qem, true)},
          {"meshlod-halfedge", meshlod_run(meshlod::SimplifyMethod::halfedge)},
          {"meshopt_simplify",
           [&] {
             Run r;
             // meshopt's own input: float positions and the index buffer.
             std::vector<float> fpos;
             fpos.reserve(3 * input.vertex_count());
             for (const auto& p : input.positions) {
               fpos.push_back(static_cast<float>(p.x()));
               fpos.push_back(static_cast<float>(p.y()));
               fpos.push_back(static_cast<float>(p.z()));
             }
             const std::vector<unsigned> indices(input.indices.begin(), input.indices.end());
             std::vector<unsigned> out(indices.size());
             const Timer t0;
             const std::size_t n = meshopt_simplify(out.data(), indices.data(), indices.size(), fpos.data(),
                                                    input.vertex_count(), 3 * sizeof(float), 3 * target, 1.0f, 0,
                                                    nullptr);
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
          {"openmesh-quadric-nflip",
           [&] {
             Run r;
             OmMesh om = meshlod::bench::to_openmesh<OmMesh>(input);
             const Timer t0;
             om.request_face_normals();  // the normal-flipping module compares against them
             om.update_face_normals();
             OpenMesh::Decimater::DecimaterT<OmMesh> decimater(om);
             OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;
             OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle normal_flipping;
             decimater.add(quadric);  // priority by quadric error, no error bound
             decimater.add(normal_flipping);  // refuses collapses that turn a face by more than 90°
             decimater.initialize();
             decimater.decimate_to_faces(0, target);
             r.stop(t0);
             r.output = from_openmesh(om);
             return r;
           }},
#ifdef MESHLOD_HAVE_OPEN3D
          {"open3d-quadric",
           [&] {
             Run r;
             std::vector<Eigen::Vector3d> vertices;
             vertices.reserve(input.vertex_count());
             for (const auto& p : input.positions) vertices.emplace_back(p.x(), p.y(), p.z());
             std::vector<Eigen::Vector3i> triangles;
             triangles.reserve(in_faces);
             for (std::size_t f = 0; f < in_faces; ++f) {
               const auto t = input.triangle(f);
               triangles.emplace_back(static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2]));
             }
             const open3d::geometry::TriangleMesh o3d(vertices, triangles);
             const Timer t0;
             const auto simplified = o3d.SimplifyQuadricDecimation(static_cast<int>(target),
                                                                   std::numeric_limits<double>::infinity(), 1.0);
             r.stop(t0);
             for (const auto& p : simplified->vertices_) r.output.positions.emplace_back(p.x(), p.y(), p.z());
             for (const auto& t : simplified->triangles_) {
               r.output.add_triangle(static_cast<Index>(t.x()), static_cast<Index>(t.y()), static_cast<Index>(t.z()));
             }
             return r;
           }},
#endif
      };
      for (const Method& m : methods) {
        const std::string method_name = m.name;
        if (!method_filter.empty() &&
            std::none_of(method_filter.begin(), method_filter.end(),
                         [&](const std::string& w) { return method_name.find(w) != std::string::npos; })) {
          continue;
        }
        const Run r = best_of(repeat, m.run);
        const double rss_mb = peak_rss_mb();
        const meshlod::CompareResult cmp =
            meshlod::compare(input, r.output, {.samples = samples, .seed = 1, .threads = 1});
        const meshlod::MeshInfo info = meshlod::mesh_info(r.output, &input);
        // RMS over both directions' samples (the same number each way).
        const double rms = std::sqrt(0.5 * (cmp.a_to_b.rms * cmp.a_to_b.rms + cmp.b_to_a.rms * cmp.b_to_a.rms));
        std::printf("%-22s %6.3f %-22s %9.2f %9.2f %9.3f %8zu %11.3e %11.3e %11.3e %7zu %6zu %6zu %5lld %8.1f %8.1f\n",
                    name.c_str(), ratio, m.name, r.ms, r.wall_ms, static_cast<double>(in_faces) / (r.ms * 1e3),
                    r.output.face_count(), 0.5 * (cmp.a_to_b.mean + cmp.b_to_a.mean) / cmp.diagonal,
                    rms / cmp.diagonal, cmp.hausdorff / cmp.diagonal, info.flipped_faces.value_or(0), info.nonmanifold_edges,
                    info.degenerate_faces, info.genus.value_or(-1), static_cast<double>(r.heap_bytes) / 1048576.0,
                    rss_mb);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
