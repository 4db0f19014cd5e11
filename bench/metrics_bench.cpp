// Benchmarks of metrics/: BVH closest-point queries per second against an ~100k-triangle surface, the BVH build,
// and compare() throughput with 1 and 2 threads. Build and run: bench/compare_vs_meshlab.sh --bench-only, or see
// docs/METRO.md for the direct command.
#include <algorithm>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "meshlod/core/generators.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/surface_sampling.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"

namespace {

using meshlod::IndexedMesh;
using meshlod::Vec3;

/// Icosphere level 6: 81,920 triangles of radius 1.
const IndexedMesh& target() {
  static const IndexedMesh mesh = meshlod::generate::icosphere(6);
  return mesh;
}

/// Query points as compare() produces them: area samples of the surface, in sampling order, each moved radially by
/// up to ±1% of the radius (a nearby surface).
std::vector<Vec3> near_surface_points(std::size_t n, bool shuffled) {
  const auto samples = meshlod::sample_surface(target(), n, 2024);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> off(-0.01, 0.01);
  std::vector<Vec3> points;
  points.reserve(n);
  for (const auto& s : samples) points.push_back(s.position * (1 + off(rng)));
  if (shuffled) std::shuffle(points.begin(), points.end(), rng);
  return points;
}

void query(benchmark::State& state, bool use_hint, bool shuffled) {
  const meshlod::TriangleBvh bvh(target());
  const std::vector<Vec3> points = near_surface_points(1 << 20, shuffled);
  std::size_t i = 0;
  meshlod::Index hint = meshlod::kInvalidIndex;
  double sum = 0;
  for (auto _ : state) {
    const meshlod::ClosestPoint cp =
        bvh.closest_point(points[i], std::numeric_limits<double>::infinity(), use_hint ? hint : meshlod::kInvalidIndex);
    hint = cp.face;
    sum += cp.distance;
    i = (i + 1) & (points.size() - 1);
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
  state.counters["triangles"] = static_cast<double>(bvh.triangle_count());
}

void BM_BvhQueryCoherentHinted(benchmark::State& state) { query(state, true, false); }
void BM_BvhQueryCoherent(benchmark::State& state) { query(state, false, false); }
void BM_BvhQueryShuffled(benchmark::State& state) { query(state, false, true); }
BENCHMARK(BM_BvhQueryCoherentHinted);
BENCHMARK(BM_BvhQueryCoherent);
BENCHMARK(BM_BvhQueryShuffled);

void BM_BvhBuild(benchmark::State& state) {
  for (auto _ : state) {
    meshlod::TriangleBvh bvh(target());
    benchmark::DoNotOptimize(bvh.node_count());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(target().face_count()));
}
BENCHMARK(BM_BvhBuild)->Unit(benchmark::kMillisecond);

/// compare() of the demo knot (76,800 triangles) against a coarser knot (6,000 triangles), 1M samples per side.
void BM_Compare(benchmark::State& state) {
  static const IndexedMesh a = meshlod::generate::trefoil(800, 48);
  static const IndexedMesh b = meshlod::generate::trefoil(200, 15);
  const meshlod::CompareSettings settings{.samples = 1'000'000, .threads = static_cast<int>(state.range(0))};
  std::size_t samples = 0;
  for (auto _ : state) {
    const meshlod::CompareResult r = meshlod::compare(a, b, settings);
    samples += r.a_to_b.samples + r.b_to_a.samples;
    benchmark::DoNotOptimize(r.hausdorff);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(samples));
  state.counters["tris_a"] = static_cast<double>(a.face_count());
  state.counters["tris_b"] = static_cast<double>(b.face_count());
}
BENCHMARK(BM_Compare)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
