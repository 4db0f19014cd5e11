// Vertex clustering against its peer, in one process: meshlod's cluster method (quadric and graded
// representatives) and meshopt_simplifySloppy (meshoptimizer 0.18).
// For every mesh and target ratio it prints the thread CPU time of the simplification alone (best of --repeat runs;
// the input copy is outside), input triangles per CPU second, the output face count and its deviation from the
// target, the quality by Metro distances (metrics::compare: mean of both sides and Hausdorff, relative to the input's
// bounding-box diagonal), meshlod's reported per-cell bound, and validity by mesh_info (duplicate, degenerate faces
// and non-manifold edges).
//
// Usage: cluster_bench [--repeat N] [--samples N] [--ratios 0.1,0.01] mesh.off...
// The CGAL demo meshes: scripts/fetch-data.sh prints the cache directory; the meshes are in its cgal/ folder.

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <meshoptimizer.h>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/simplify/simplify.hpp"

namespace {

using meshlod::Index;
using meshlod::IndexedMesh;

// A minimal OFF reader (polygons fanned), as in simplify_bench: independent of the io module's options.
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
    std::getline(in, rest);
  }
  if (!in) throw std::runtime_error(path + ": truncated");
  return m;
}

// CPU time of this thread (the machine is shared; wall time would measure the scheduler).
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

struct Run {
  double ms = std::numeric_limits<double>::infinity();
  double bound = 0;  // meshlod's reported error (relative), 0 for the peer
  IndexedMesh output;
};

}  // namespace

int main(int argc, char** argv) {
  int repeat = 5;
  std::size_t samples = 200000;
  std::vector<double> ratios = {0.1, 0.01};
  std::vector<std::string> files;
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
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: cluster_bench [--repeat N] [--samples N] [--ratios 0.1,0.01] mesh.off...\n");
    return 2;
  }

  std::printf("%-22s %6s %-16s %8s %8s %7s %7s %8s %10s %10s %10s %5s %5s\n", "mesh", "ratio", "method", "cpu_ms",
              "Mtri/s", "target", "faces", "dev%", "mean_rel", "hausd_rel", "bound_rel", "dup", "nm_e");
  for (const std::string& path : files) {
    const IndexedMesh input = read_off(path);
    const std::string name = path.substr(path.find_last_of('/') + 1);
    const std::size_t in_faces = input.face_count();
    std::vector<float> fpos;
    for (const auto& p : input.positions) {
      fpos.insert(fpos.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())});
    }
    for (const double ratio : ratios) {
      const auto target = static_cast<std::size_t>(ratio * static_cast<double>(in_faces) + 0.5);
      const auto meshlod_run = [&](meshlod::ClusterRepresentative rep) {
        return [&, rep](Run& best) {
          IndexedMesh mesh = input;
          const double t0 = thread_cpu_ms();
          const meshlod::SimplifyResult r = meshlod::simplify(
              mesh, {.method = meshlod::SimplifyMethod::cluster, .target_faces = target, .cluster_representative = rep});
          const double ms = thread_cpu_ms() - t0;
          if (ms < best.ms) best = {ms, r.error, std::move(mesh)};
        };
      };
      struct Method {
        const char* name;
        std::function<void(Run&)> run;
      };
      const std::vector<Method> methods = {
          {"meshlod-cluster-q", meshlod_run(meshlod::ClusterRepresentative::quadric)},
          {"meshlod-cluster-g", meshlod_run(meshlod::ClusterRepresentative::graded)},
          {"meshopt_sloppy",
           [&](Run& best) {
             std::vector<unsigned> out(input.indices.size());
             const double t0 = thread_cpu_ms();
             const std::size_t n =
                 meshopt_simplifySloppy(out.data(), input.indices.data(), input.indices.size(), fpos.data(),
                                        input.vertex_count(), 3 * sizeof(float), 3 * target, 1.0f, nullptr);
             const double ms = thread_cpu_ms() - t0;
             if (ms < best.ms) {
               best = {ms, 0.0, {}};
               best.output.positions = input.positions;
               best.output.indices.assign(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
             }
           }},
      };
      for (const Method& m : methods) {
        Run best;
        for (int i = 0; i < repeat; ++i) m.run(best);
        const std::size_t faces = best.output.face_count();
        double mean = 0, hausdorff = 0;
        std::size_t dup = 0, nm = 0;
        if (faces > 0) {
          const meshlod::CompareResult cmp =
              meshlod::compare(input, best.output, {.samples = samples, .seed = 1, .threads = 1});
          mean = 0.5 * (cmp.a_to_b.mean + cmp.b_to_a.mean) / cmp.diagonal;
          hausdorff = cmp.hausdorff / cmp.diagonal;
          const meshlod::MeshInfo info = meshlod::mesh_info(best.output);
          dup = info.duplicate_faces;
          nm = info.nonmanifold_edges;
        }
        std::printf("%-22s %6.3f %-16s %8.3f %8.2f %7zu %7zu %+8.2f %10.3e %10.3e %10.3e %5zu %5zu\n", name.c_str(),
                    ratio, m.name, best.ms, static_cast<double>(in_faces) / (best.ms * 1e3), target, faces,
                    100.0 * (static_cast<double>(faces) - static_cast<double>(target)) / static_cast<double>(target),
                    mean, hausdorff, best.bound, dup, nm);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
