// Load and save speed of meshlod's readers and writers against assimp, on the same files in the same process.
//
// Inputs are generated on first use into $MESHLOD_BENCH_DIR (default /tmp/meshlod_bench): an icosphere subdivided
// $MESHLOD_BENCH_LEVEL times (default 9: 5.2 M triangles, 2.6 M vertices), written by meshlod's own writers as
// binary little-endian PLY, OBJ, OFF and binary STL. Reported: bytes_per_second (file MB/s) and tris/s.
//
//   cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DMESHLOD_BUILD_BENCH=ON
//   cmake --build build-bench --target meshlod_bench_io && build-bench/bench/meshlod_bench_io
#include <benchmark/benchmark.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <oneapi/tbb/global_control.h>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "meshlod/core/generators.hpp"
#include "meshlod/io/mesh_io.hpp"

namespace {

namespace fs = std::filesystem;

struct Inputs {
  fs::path dir;
  fs::path ply;
  fs::path obj;
  fs::path off;
  fs::path stl;
  meshlod::IndexedMesh mesh;
  double triangles = 0;
};

const Inputs& inputs() {
  static const Inputs in = [] {
    Inputs r;
    const char* dir = std::getenv("MESHLOD_BENCH_DIR");
    const char* level = std::getenv("MESHLOD_BENCH_LEVEL");
    r.dir = dir ? dir : "/tmp/meshlod_bench";
    const int lvl = level ? std::atoi(level) : 9;
    fs::create_directories(r.dir);
    r.mesh = meshlod::generate::icosphere(lvl);
    r.triangles = static_cast<double>(r.mesh.face_count());
    r.ply = r.dir / ("icosphere" + std::to_string(lvl) + ".ply");
    r.obj = r.dir / ("icosphere" + std::to_string(lvl) + ".obj");
    r.off = r.dir / ("icosphere" + std::to_string(lvl) + ".off");
    r.stl = r.dir / ("icosphere" + std::to_string(lvl) + ".stl");
    for (const fs::path& file : {r.ply, r.obj, r.off, r.stl}) {
      if (!fs::exists(file)) meshlod::write_mesh(r.mesh, file);
    }
    return r;
  }();
  return in;
}

void report(benchmark::State& state, const fs::path& file) {
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(fs::file_size(file)));
  state.counters["tris/s"] = benchmark::Counter(inputs().triangles, benchmark::Counter::kIsIterationInvariantRate);
}

void load_meshlod(benchmark::State& state, const fs::path& file) {
  for (auto _ : state) {
    meshlod::IndexedMesh mesh = meshlod::read_mesh(file);
    if (mesh.face_count() != inputs().mesh.face_count()) state.SkipWithError("wrong triangle count");
    benchmark::DoNotOptimize(mesh.positions.data());
  }
  report(state, file);
}

void load_assimp(benchmark::State& state, const fs::path& file) {
  for (auto _ : state) {
    Assimp::Importer importer;
    // No post-processing: assimp's cheapest possible load.
    const aiScene* scene = importer.ReadFile(file.string(), 0);
    if (scene == nullptr || scene->mNumMeshes == 0) {
      state.SkipWithError(importer.GetErrorString());
      break;
    }
    std::size_t faces = 0;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) faces += scene->mMeshes[m]->mNumFaces;
    if (faces != inputs().mesh.face_count()) state.SkipWithError("wrong triangle count");
    benchmark::DoNotOptimize(scene);
  }
  report(state, file);
}

void BM_load_ply_meshlod(benchmark::State& state) { load_meshlod(state, inputs().ply); }
void BM_load_ply_assimp(benchmark::State& state) { load_assimp(state, inputs().ply); }
void BM_load_obj_meshlod(benchmark::State& state) { load_meshlod(state, inputs().obj); }
void BM_load_obj_assimp(benchmark::State& state) { load_assimp(state, inputs().obj); }
void BM_load_off_meshlod(benchmark::State& state) { load_meshlod(state, inputs().off); }
void BM_load_off_assimp(benchmark::State& state) { load_assimp(state, inputs().off); }
void BM_load_stl_meshlod(benchmark::State& state) { load_meshlod(state, inputs().stl); }
void BM_load_stl_assimp(benchmark::State& state) { load_assimp(state, inputs().stl); }
void BM_load_obj_meshlod_one_thread(benchmark::State& state) {
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  load_meshlod(state, inputs().obj);
}

void save(benchmark::State& state, const char* extension, const meshlod::WriteOptions& options) {
  const fs::path file = inputs().dir / (std::string("saved") + extension);
  for (auto _ : state) meshlod::write_mesh(inputs().mesh, file, options);
  report(state, file);
  fs::remove(file);
}

void BM_save_ply_binary_meshlod(benchmark::State& state) { save(state, ".ply", {}); }
void BM_save_ply_ascii_meshlod(benchmark::State& state) { save(state, ".ply", {.binary = false}); }
void BM_save_obj_meshlod(benchmark::State& state) { save(state, ".obj", {}); }
void BM_save_stl_binary_meshlod(benchmark::State& state) { save(state, ".stl", {}); }
void BM_save_glb_meshlod(benchmark::State& state) { save(state, ".glb", {}); }

}  // namespace

// Loads report wall time and the CPU time of all threads: the OBJ reader parses pieces of the file on every core.
// meshlod's loads first warm up for a moment: the first load of a size in a process can land in fresh memory the
// host has taken back from the virtual machine (free page reporting), several times slower, and when that one load
// outlasts MinTime it alone decides the iteration count of every repetition. docs/BENCHMARKS.md gives single loads
// in fresh processes for that case. assimp's loads (seconds each) keep their two fixed iterations, which Google
// Benchmark cannot combine with a warm-up.
constexpr double kWarmUp = 0.5;
BENCHMARK(BM_load_ply_meshlod)
    ->Unit(benchmark::kMillisecond)
    ->MinWarmUpTime(kWarmUp)
    ->MinTime(2.0)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_load_ply_assimp)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_load_obj_meshlod)
    ->Unit(benchmark::kMillisecond)
    ->MinWarmUpTime(kWarmUp)
    ->MinTime(2.0)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_load_obj_assimp)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_load_obj_meshlod_one_thread)
    ->Unit(benchmark::kMillisecond)
    ->MinWarmUpTime(kWarmUp)
    ->MinTime(2.0)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_load_off_meshlod)
    ->Unit(benchmark::kMillisecond)
    ->MinWarmUpTime(kWarmUp)
    ->MinTime(2.0)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_load_off_assimp)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_load_stl_meshlod)
    ->Unit(benchmark::kMillisecond)
    ->MinWarmUpTime(kWarmUp)
    ->MinTime(2.0)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_load_stl_assimp)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_save_ply_binary_meshlod)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_save_ply_ascii_meshlod)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_save_obj_meshlod)->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_save_stl_binary_meshlod)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_save_glb_meshlod)->Unit(benchmark::kMillisecond)->Iterations(2);

BENCHMARK_MAIN();
