// Loop subdivision throughput of meshlod beside OpenMesh's LoopT and CGAL's Loop_subdivision, in one process.
// Each benchmark subdivides a copy of the input on its library's own mesh structure; the copy (and for the peers
// the conversion from IndexedMesh) is made outside the timed region. CPU time is the process's (all threads: meshlod
// splits faces on TBB's workers), and the counter "tris/s" is output triangles per second of that CPU time, which
// on a loaded machine is steadier than wall time and never favours the parallel code.
//
// Build and run (docs/BENCHMARKS.md): cmake --preset bench && cmake --build build/bench --target
//   meshlod_bench_subdivision && build/bench/bench/meshlod_bench_subdivision

#include <benchmark/benchmark.h>

#include <algorithm>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/subdivision_method_3.h>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>

#include "meshlod/core/generators.hpp"
#include "meshlod/geometry/subdivision.hpp"
#include "openmesh_conversion.hpp"

namespace {

using meshlod::Index;
using meshlod::IndexedMesh;
using Kernel = CGAL::Simple_cartesian<double>;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;  // LoopT accumulates in the Normal type
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

const IndexedMesh& input(int which) {
  static const IndexedMesh sphere = meshlod::generate::icosphere(4);       // 5 120 triangles, genus 0
  static const IndexedMesh knot = meshlod::generate::trefoil(400, 48);     // 38 400 triangles, genus 1
  return which == 0 ? sphere : knot;
}

CgalMesh to_cgal(const IndexedMesh& mesh) {
  CgalMesh out;
  for (const auto& p : mesh.positions) out.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z()));
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    out.add_face(CgalMesh::Vertex_index(t[0]), CgalMesh::Vertex_index(t[1]), CgalMesh::Vertex_index(t[2]));
  }
  return out;
}

void set_counters(benchmark::State& state, std::size_t output_triangles) {
  state.counters["out_tris"] = static_cast<double>(output_triangles);
  state.counters["tris/s"] = benchmark::Counter(static_cast<double>(output_triangles) *
                                                    static_cast<double>(state.iterations()),
                                                benchmark::Counter::kIsRate);
}

void BM_meshlod_loop(benchmark::State& state) {
  const IndexedMesh& source = input(static_cast<int>(state.range(0)));
  const int levels = static_cast<int>(state.range(1));
  std::size_t triangles = 0;
  for (auto _ : state) {
    state.PauseTiming();
    IndexedMesh mesh = source;
    state.ResumeTiming();
    meshlod::geometry::subdivide(mesh, {.iterations = levels});
    triangles = mesh.face_count();
    benchmark::DoNotOptimize(mesh.positions.data());
    state.PauseTiming();
    mesh = {};  // freeing is not part of the work
    state.ResumeTiming();
  }
  set_counters(state, triangles);
}

// The same subdivision written into one output mesh kept across calls (subdivide(input, output, ...)), as a
// real-time caller would: its buffers are reused, so this row measures no first touches of fresh output pages.
// Not comparable with the peers' rows, which allocate their output every time; reported beside meshlod's own.
void BM_meshlod_loop_reused_output(benchmark::State& state) {
  const IndexedMesh& source = input(static_cast<int>(state.range(0)));
  const int levels = static_cast<int>(state.range(1));
  IndexedMesh output;
  for (auto _ : state) {
    meshlod::geometry::subdivide(source, output, {.iterations = levels});
    benchmark::DoNotOptimize(output.positions.data());
  }
  set_counters(state, output.face_count());
}

void BM_openmesh_loop(benchmark::State& state) {
  const IndexedMesh& source = input(static_cast<int>(state.range(0)));
  const int levels = static_cast<int>(state.range(1));
  std::size_t triangles = 0;
  for (auto _ : state) {
    state.PauseTiming();
    OmMesh mesh = meshlod::bench::to_openmesh<OmMesh>(source);
    OpenMesh::Subdivider::Uniform::LoopT<OmMesh> loop;
    state.ResumeTiming();
    loop.attach(mesh);
    loop(static_cast<std::size_t>(levels));
    loop.detach();
    triangles = mesh.n_faces();
    state.PauseTiming();
    mesh.clear();
    state.ResumeTiming();
  }
  set_counters(state, triangles);
}

void BM_cgal_loop(benchmark::State& state) {
  const IndexedMesh& source = input(static_cast<int>(state.range(0)));
  const int levels = static_cast<int>(state.range(1));
  std::size_t triangles = 0;
  for (auto _ : state) {
    state.PauseTiming();
    CgalMesh mesh = to_cgal(source);
    state.ResumeTiming();
    CGAL::Subdivision_method_3::Loop_subdivision(mesh, CGAL::parameters::number_of_iterations(levels));
    triangles = mesh.number_of_faces();
    state.PauseTiming();
    mesh.clear();
    state.ResumeTiming();
  }
  set_counters(state, triangles);
}

// Arguments: {input (0: icosphere(4), 1: trefoil(400, 48)), levels}.
#define MESHLOD_LOOP_ARGS \
  ->Args({0, 3})->Args({0, 4})->Args({1, 2})->Args({1, 3})->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()
BENCHMARK(BM_meshlod_loop) MESHLOD_LOOP_ARGS;
BENCHMARK(BM_meshlod_loop_reused_output) MESHLOD_LOOP_ARGS;
BENCHMARK(BM_openmesh_loop) MESHLOD_LOOP_ARGS;
BENCHMARK(BM_cgal_loop) MESHLOD_LOOP_ARGS;

}  // namespace

BENCHMARK_MAIN();
