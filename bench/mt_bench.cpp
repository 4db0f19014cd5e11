// Multi-triangulation (cluster DAG): build time beside a plain half-edge simplification of the same mesh to the
// DAG's coarsest face count, .mt bytes beside binary PLY, and extraction time (best of N, thread CPU time) of a
// uniform cut of about `faces` triangles (into a reused MtCut and into a fresh one) and of a view-dependent cut.
// The build runs with `threads` workers (MultiTriangulationSettings::threads): its process CPU time is compared
// with the simplification's, and its wall time is printed beside. Writes the cuts as PLY for `meshlod info` and
// `meshlod compare`.
//
//   meshlod_bench_mt MESH [faces=1000000] [out_prefix=/tmp/mt_bench] [threads=1]
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <fmt/format.h>

#include "meshlod/io/mesh_io.hpp"
#include "meshlod/multires/mt_format.hpp"
#include "meshlod/multires/multi_triangulation.hpp"
#include "meshlod/simplify/simplify.hpp"

namespace {

double clock_ms(clockid_t clock) {
  timespec t{};
  clock_gettime(clock, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}
double thread_cpu_ms() { return clock_ms(CLOCK_THREAD_CPUTIME_ID); }

template <typename F>
double best_of(int n, F f) {
  double best = 1e300;
  for (int k = 0; k < n; ++k) {
    const double t0 = thread_cpu_ms();
    f();
    best = std::min(best, thread_cpu_ms() - t0);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace meshlod;
  if (argc < 2) {
    std::fprintf(stderr, "usage: meshlod_bench_mt MESH [faces] [out_prefix]\n");
    return 2;
  }
  const std::string path = argv[1];
  const std::size_t want = argc > 2 ? std::stoul(argv[2]) : 1000000;
  const std::string prefix = argc > 3 ? argv[3] : "/tmp/mt_bench";
  const int threads = argc > 4 ? std::stoi(argv[4]) : 1;
  const IndexedMesh mesh = read_mesh(path);
  fmt::print("{}: {} vertices, {} faces\n", path, mesh.vertex_count(), mesh.face_count());

  MultiTriangulation mt;
  const double wall0 = clock_ms(CLOCK_MONOTONIC), cpu0 = clock_ms(CLOCK_PROCESS_CPUTIME_ID);
  mt = MultiTriangulation::build(mesh, {.threads = threads});
  const double build_ms = clock_ms(CLOCK_PROCESS_CPUTIME_ID) - cpu0, build_wall_ms = clock_ms(CLOCK_MONOTONIC) - wall0;
  double simplify_ms = 0.0;
  {
    IndexedMesh copy = mesh;
    const double t0 = thread_cpu_ms();
    (void)simplify(copy, {.method = SimplifyMethod::halfedge, .target_faces = mt.base_faces()});
    simplify_ms = thread_cpu_ms() - t0;
  }
  fmt::print("build ({} threads): {:.0f} ms process CPU, {:.0f} ms wall; plain halfedge simplify to {} faces: {:.0f} ms "
             "CPU; ratio {:.2f}x CPU, {:.2f}x wall\n",
             threads, build_ms, build_wall_ms, mt.base_faces(), simplify_ms, build_ms / simplify_ms,
             build_wall_ms / simplify_ms);
  fmt::print("dag: {} clusters, {} groups, {} levels, {} triangles, {} roots, base {} faces\n", mt.node_count(),
             mt.group_count(), mt.level_count(), mt.triangle_count(), mt.root_count(), mt.base_faces());

  const std::string mt_path = prefix + ".mt", ply_path = prefix + "_input.ply";
  write_multi_triangulation(mt, mt_path);
  write_mesh(mesh, ply_path);
  const auto mt_bytes = std::filesystem::file_size(mt_path), ply_bytes = std::filesystem::file_size(ply_path);
  fmt::print("bytes: .mt {} , binary PLY {} ; ratio {:.2f}x\n", mt_bytes, ply_bytes,
             static_cast<double>(mt_bytes) / static_cast<double>(ply_bytes));

  // The uniform error giving about `want` faces (bisection on the log of the error).
  double lo = -8.0, hi = 0.0;
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (mt.extract(std::pow(10.0, mid)).mesh.face_count() > want ? lo : hi) = mid;
  }
  const double error = std::pow(10.0, hi);
  // Fresh: a new MtCut per call (its 26 MB of first-touch page faults included); reused: one MtCut, warm.
  MtCut cut;
  const double fresh_ms = best_of(10, [&] { cut = mt.extract(error); });
  const double uniform_ms = best_of(20, [&] { mt.extract(error, cut); });
  fmt::print("uniform cut --error {:.4g}: {} faces, {} vertices, {} clusters, bound {:.3e}; extract into a reused cut "
             "{:.2f} ms CPU = {:.1f} M faces/s (best of 20); into a fresh cut {:.2f} ms CPU (best of 10)\n",
             error, cut.mesh.face_count(), cut.mesh.vertex_count(), cut.clusters, cut.error_bound, uniform_ms,
             static_cast<double>(cut.mesh.face_count()) / uniform_ms * 1e-3, fresh_ms);
  write_mesh(cut.mesh, prefix + "_uniform.ply");

  const BoundingBox box = mesh.bounding_box();
  const Vec3 center = 0.5 * (box.min + box.max);
  const MtView view{.eye = center + Vec3(0.0, -0.8, 0.3) * box.diagonal(), .target = center, .fov_degrees = 50,
                    .viewport_width = 1920, .viewport_height = 1080, .pixel_error = 0.25};
  const double view_ms = best_of(20, [&] { mt.extract(view, cut); });
  fmt::print("view cut (eye {:.4g},{:.4g},{:.4g} target {:.4g},{:.4g},{:.4g} fov 50 1920x1080 0.25 px): {} faces, "
             "{} clusters, bound {:.3e}; extract {:.2f} ms CPU = {:.1f} M faces/s (best of 20)\n",
             view.eye.x(), view.eye.y(), view.eye.z(), center.x(), center.y(), center.z(), cut.mesh.face_count(),
             cut.clusters, cut.error_bound, view_ms, static_cast<double>(cut.mesh.face_count()) / view_ms * 1e-3);
  write_mesh(cut.mesh, prefix + "_view.ply");
  MtCut full;
  const double full_ms = best_of(5, [&] { mt.extract(-1.0, full); });
  fmt::print("full cut: {} faces; extract {:.2f} ms CPU = {:.1f} M faces/s (best of 5)\n", full.mesh.face_count(),
             full_ms, static_cast<double>(full.mesh.face_count()) / full_ms * 1e-3);
  return 0;
}
