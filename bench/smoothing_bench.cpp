// Explicit Laplacian smoothing of meshlod beside OpenMesh's JacobiLaplaceSmootherT, in one process.
//
// Both run the same step, x ← x + ½(mean of the neighbours − x) over the non-boundary vertices, with uniform
// weights (OpenMesh: component Tangential_and_Normal, continuity C0) and with cotangent weights (OpenMesh:
// component Normal; it computes the weights once, meshlod at every step because the positions move). The timed
// region is the whole call: meshlod's connectivity build, OpenMesh's smoother construction and initialize() (normals,
// weights); the conversion to OpenMesh's structure is not timed. The counter "vertex steps/s" is vertices × steps
// per second of process CPU time (both run on one thread).
//
// Build and run (docs/BENCHMARKS.md): cmake --preset bench && cmake --build build/bench --target
//   meshlod_bench_smoothing && build/bench/bench/meshlod_bench_smoothing
#include <benchmark/benchmark.h>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Smoother/JacobiLaplaceSmootherT.hh>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/geometry/smoothing.hpp"
#include "openmesh_conversion.hpp"

namespace {

using meshlod::IndexedMesh;
struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;
using OmSmoother = OpenMesh::Smoother::JacobiLaplaceSmootherT<OmMesh>;

constexpr int kSteps = 10;

const IndexedMesh& input(int which) {
  static const IndexedMesh small = meshlod::generate::trefoil(400, 48);   // 19 200 vertices, 38 400 triangles
  static const IndexedMesh large = meshlod::generate::trefoil(1600, 96);  // 153 600 vertices, 307 200 triangles
  return which == 0 ? small : large;
}

void set_counters(benchmark::State& state, std::size_t vertices) {
  state.counters["vertices"] = static_cast<double>(vertices);
  state.counters["vertex steps/s"] = benchmark::Counter(
      static_cast<double>(vertices * kSteps) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// Arguments: {input (0: trefoil(400, 48), 1: trefoil(1600, 96)), weights (0: uniform, 1: cotangent)}.
void BM_meshlod_laplacian(benchmark::State& state) {
  const IndexedMesh& source = input(static_cast<int>(state.range(0)));
  const auto weight = state.range(1) == 0 ? meshlod::geometry::LaplacianWeight::uniform
                                          : meshlod::geometry::LaplacianWeight::cotangent;
  for (auto _ : state) {
    state.PauseTiming();
    IndexedMesh mesh = source;
    state.ResumeTiming();
    meshlod::geometry::smooth(mesh, {.method = meshlod::geometry::SmoothingMethod::laplacian,
                                     .weight = weight,
                                     .iterations = kSteps,
                                     .lambda = 0.5});
    benchmark::DoNotOptimize(mesh.positions.data());
  }
  set_counters(state, source.vertex_count());
}

// What part of meshlod's time is the connectivity build that OpenMesh's input structure already holds.
void BM_meshlod_connectivity_only(benchmark::State& state) {
  const IndexedMesh& source = input(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const meshlod::Connectivity topology(source);
    benchmark::DoNotOptimize(topology.edge_count());
  }
}
BENCHMARK(BM_meshlod_connectivity_only)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

void BM_openmesh_jacobi_laplace(benchmark::State& state) {
  const IndexedMesh& source = input(static_cast<int>(state.range(0)));
  const auto component = state.range(1) == 0 ? OmSmoother::Tangential_and_Normal : OmSmoother::Normal;
  for (auto _ : state) {
    state.PauseTiming();
    OmMesh mesh = meshlod::bench::to_openmesh<OmMesh>(source);
    state.ResumeTiming();
    {
      OmSmoother smoother(mesh);
      smoother.initialize(component, OmSmoother::C0);
      smoother.smooth(kSteps);
    }
    benchmark::DoNotOptimize(mesh.points());
  }
  set_counters(state, source.vertex_count());
}

#define MESHLOD_SMOOTH_ARGS \
  ->Args({0, 0})->Args({0, 1})->Args({1, 0})->Args({1, 1})->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()
BENCHMARK(BM_meshlod_laplacian) MESHLOD_SMOOTH_ARGS;
BENCHMARK(BM_openmesh_jacobi_laplace) MESHLOD_SMOOTH_ARGS;

}  // namespace

BENCHMARK_MAIN();
