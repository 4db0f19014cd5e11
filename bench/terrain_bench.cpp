// Terrain builders on a real tile: greedy Delaunay insertion and RTIN at 1 / 5 / 20 m, time beside the verified
// max and RMS vertical error (measured by rasterising the mesh back onto the grid, outside the timed loop).
//
//   meshlod_bench_terrain [--tile=PATH.png] [google-benchmark flags]
// The default tile is the shared 512x512 terrain-RGB tile, back-filled to 513x513 as the peers' figures were.
#include <cstdlib>
#include <cstring>
#include <string>

#include <benchmark/benchmark.h>

#include "meshlod/terrain/greedy_insertion.hpp"
#include "meshlod/terrain/rtin.hpp"
#include "meshlod/terrain/terrain_error.hpp"

namespace {

std::string g_tile = MESHLOD_TERRAIN_TILE;

const meshlod::HeightField& tile() {
  static const meshlod::HeightField field = [] {
    const meshlod::HeightField f = meshlod::read_height_field(g_tile, {.encoding = meshlod::RasterEncoding::mapbox});
    const std::size_t n = std::max(f.width(), f.height());
    std::size_t side = 2;
    while (side + 1 < n) side *= 2;
    return f.extended(side + 1, side + 1);
  }();
  return field;
}

void report(benchmark::State& state, const meshlod::IndexedMesh& mesh) {
  const meshlod::TerrainErrorReport r = meshlod::measure_terrain_error(mesh, tile());
  state.counters["faces"] = static_cast<double>(mesh.face_count());
  state.counters["vertices"] = static_cast<double>(mesh.vertex_count());
  state.counters["max_err"] = r.max_error;
  state.counters["rms_err"] = r.rms_error;
  state.counters["uncovered"] = static_cast<double>(r.uncovered_samples);
}

void BM_Greedy(benchmark::State& state) {
  const double tolerance = static_cast<double>(state.range(0));
  const auto& field = tile();
  meshlod::GreedyResult result;
  for (auto _ : state) {
    result = meshlod::greedy_insertion(field, {.max_error = tolerance, .keep_sequence = false});
    benchmark::DoNotOptimize(result.mesh.indices.data());
  }
  report(state, result.mesh);
}

void BM_GreedyWithSequence(benchmark::State& state) {
  const double tolerance = static_cast<double>(state.range(0));
  const auto& field = tile();
  meshlod::GreedyResult result;
  for (auto _ : state) {
    result = meshlod::greedy_insertion(field, {.max_error = tolerance, .keep_sequence = true});
    benchmark::DoNotOptimize(result.mesh.indices.data());
  }
  report(state, result.mesh);
}

void BM_RtinBuildAndExtract(benchmark::State& state) {
  const double tolerance = static_cast<double>(state.range(0));
  const auto& field = tile();
  meshlod::RtinResult result;
  for (auto _ : state) {
    result = meshlod::rtin_triangulate(field, {.max_error = tolerance});
    benchmark::DoNotOptimize(result.mesh.indices.data());
  }
  report(state, result.mesh);
}

void BM_RtinExtractOnly(benchmark::State& state) {
  const double tolerance = static_cast<double>(state.range(0));
  static const meshlod::RtinModel model(tile());
  meshlod::IndexedMesh mesh;
  for (auto _ : state) {
    mesh = model.extract(tolerance);
    benchmark::DoNotOptimize(mesh.indices.data());
  }
  report(state, mesh);
}

void BM_RtinBuildOnly(benchmark::State& state) {
  const auto& field = tile();
  for (auto _ : state) {
    const meshlod::RtinModel model(field);
    benchmark::DoNotOptimize(&model);
  }
}

}  // namespace

BENCHMARK(BM_Greedy)->Arg(1)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GreedyWithSequence)->Arg(1)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RtinBuildAndExtract)->Arg(1)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RtinExtractOnly)->Arg(1)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RtinBuildOnly)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--tile=", 7) == 0) {
      g_tile = argv[i] + 7;
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      --i;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
