// Benchmarks of metrics/: BVH closest-point queries per second against an 81,920- and a 100,000-triangle surface
// (beside Embree's rtcPointQuery on the same points when libembree-dev is installed), the BVH build, and compare()
// throughput with 1 and 2 threads. Build: cmake --preset release -B build/bench -DMESHLOD_BUILD_BENCH=ON &&
// cmake --build build/bench --target meshlod_bench_metrics; docs/BENCHMARKS.md has the figures.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "meshlod/core/generators.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/point_triangle_distance.hpp"
#include "meshlod/metrics/surface_sampling.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"

#ifdef MESHLOD_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

namespace {

using meshlod::IndexedMesh;
using meshlod::Vec3;

/// A query target: the mesh and how far from it the query points stray.
struct Target {
  IndexedMesh mesh;
  double offset;  ///< query points lie within ±offset of the surface, along the face normal (mesh units)
};

/// 0: icosphere level 6 (81,920 triangles, radius 1, points within ±1 % of the radius);
/// 1: torus of 500 × 100 segments (100,000 triangles, radii 1 and 0.3, points within ±1 % of the tube radius).
const Target& target(int which) {
  static const Target icosphere{meshlod::generate::icosphere(6), 0.01};
  static const Target torus{meshlod::generate::torus(500, 100), 0.003};
  return which == 0 ? icosphere : torus;
}

/// Query points as compare() produces them: area samples of the surface, in sampling order, each moved along its
/// face normal by up to ±offset (a nearby surface).
std::vector<Vec3> near_surface_points(const Target& t, std::size_t n, bool shuffled) {
  const auto samples = meshlod::sample_surface(t.mesh, n, 2024);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> off(-t.offset, t.offset);
  std::vector<Vec3> points;
  points.reserve(n);
  for (const auto& s : samples) {
    const auto [a, b, c] = t.mesh.triangle(s.face);
    const Vec3& pa = t.mesh.positions[a];
    const Vec3 normal = (t.mesh.positions[b] - pa).cross(t.mesh.positions[c] - pa).normalized();
    points.push_back(s.position + off(rng) * normal);
  }
  if (shuffled) std::shuffle(points.begin(), points.end(), rng);
  return points;
}

enum Order { kHinted, kCoherent, kShuffled };
constexpr std::size_t kPoints = 1 << 20;

void BM_BvhQuery(benchmark::State& state, int which, Order order) {
  const Target& t = target(which);
  const meshlod::TriangleBvh bvh(t.mesh);
  const std::vector<Vec3> points = near_surface_points(t, kPoints, order == kShuffled);
  std::size_t i = 0;
  meshlod::Index hint = meshlod::kInvalidIndex;
  double sum = 0;
  for (auto _ : state) {
    const meshlod::ClosestPoint cp = bvh.closest_point(points[i], std::numeric_limits<double>::infinity(),
                                                       order == kHinted ? hint : meshlod::kInvalidIndex);
    hint = cp.face;
    sum += cp.distance;
    i = (i + 1) & (kPoints - 1);
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
  state.counters["triangles"] = static_cast<double>(bvh.triangle_count());
}
BENCHMARK_CAPTURE(BM_BvhQuery, icosphere6_hinted, 0, kHinted);
BENCHMARK_CAPTURE(BM_BvhQuery, icosphere6_coherent, 0, kCoherent);
BENCHMARK_CAPTURE(BM_BvhQuery, icosphere6_shuffled, 0, kShuffled);
BENCHMARK_CAPTURE(BM_BvhQuery, torus100k_hinted, 1, kHinted);
BENCHMARK_CAPTURE(BM_BvhQuery, torus100k_coherent, 1, kCoherent);
BENCHMARK_CAPTURE(BM_BvhQuery, torus100k_shuffled, 1, kShuffled);

/// Builds a spatial index (meshlod::TriangleBvh or EmbreeScene) over target `which`.
template <class SpatialIndex>
void build_index(benchmark::State& state, int which) {
  const IndexedMesh& mesh = target(which).mesh;
  for (auto _ : state) {
    const SpatialIndex index(mesh);
    benchmark::DoNotOptimize(&index);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(mesh.face_count()));
}
void BM_BvhBuild(benchmark::State& state, int which) { build_index<meshlod::TriangleBvh>(state, which); }
BENCHMARK_CAPTURE(BM_BvhBuild, icosphere6, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BvhBuild, torus100k, 1)->Unit(benchmark::kMillisecond);

#ifdef MESHLOD_HAVE_EMBREE
/// Embree 3's point query over the same triangles: its own BVH (built for its best ISA at run time, AVX2 here) and
/// traversal; the callback is the one Embree's closest-point tutorial uses, with meshlod's exact double
/// point–triangle distance, shrinking the query radius to the best distance found.
class EmbreeScene {
 public:
  explicit EmbreeScene(const IndexedMesh& mesh) : mesh_(mesh), device_(rtcNewDevice("threads=1")) {
    scene_ = rtcNewScene(device_);
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), mesh.vertex_count()));
    for (std::size_t i = 0; i < mesh.vertex_count(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + k] = static_cast<float>(mesh.positions[i][k]);
    auto* f = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), mesh.face_count()));
    for (std::size_t i = 0; i < 3 * mesh.face_count(); ++i) f[i] = mesh.indices[i];
    rtcSetGeometryPointQueryFunction(geom, &EmbreeScene::visit);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene_);
  }
  ~EmbreeScene() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  /// Distance from p to the closest triangle.
  double closest(const Vec3& p) const {
    RTCPointQuery query;
    query.x = static_cast<float>(p.x());
    query.y = static_cast<float>(p.y());
    query.z = static_cast<float>(p.z());
    query.radius = std::numeric_limits<float>::infinity();
    query.time = 0;
    RTCPointQueryContext context;
    rtcInitPointQueryContext(&context);
    Result result{this, p};
    rtcPointQuery(scene_, &query, &context, nullptr, &result);
    return std::sqrt(result.best2);
  }

 private:
  struct Result {
    const EmbreeScene* scene;
    Vec3 p;
    double best2 = std::numeric_limits<double>::infinity();
  };

  static bool visit(RTCPointQueryFunctionArguments* args) {
    auto* r = static_cast<Result*>(args->userPtr);
    const IndexedMesh& m = r->scene->mesh_;
    const auto [a, b, c] = m.triangle(args->primID);
    const double d2 =
        meshlod::closest_point_on_triangle(r->p, m.positions[a], m.positions[b], m.positions[c]).squared_distance;
    if (!(d2 < r->best2)) return false;
    r->best2 = d2;
    // The radius is float: round it up so no triangle within the exact distance is culled.
    args->query->radius = std::nextafter(static_cast<float>(std::sqrt(d2)), std::numeric_limits<float>::infinity());
    return true;
  }

  const IndexedMesh& mesh_;
  RTCDevice device_;
  RTCScene scene_;
};

void BM_EmbreeQuery(benchmark::State& state, int which, Order order) {
  const Target& t = target(which);
  const EmbreeScene scene(t.mesh);
  const std::vector<Vec3> points = near_surface_points(t, kPoints, order == kShuffled);
  // Same answers as meshlod's BVH? The largest difference over the first 10,000 points, as a counter.
  const meshlod::TriangleBvh bvh(t.mesh);
  double max_diff = 0;
  for (std::size_t k = 0; k < 10'000; ++k)
    max_diff = std::max(max_diff, std::abs(scene.closest(points[k]) - bvh.closest_point(points[k]).distance));
  std::size_t i = 0;
  double sum = 0;
  for (auto _ : state) {
    sum += scene.closest(points[i]);
    i = (i + 1) & (kPoints - 1);
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations());
  state.counters["max_diff"] = max_diff;
}
BENCHMARK_CAPTURE(BM_EmbreeQuery, icosphere6_coherent, 0, kCoherent);
BENCHMARK_CAPTURE(BM_EmbreeQuery, icosphere6_shuffled, 0, kShuffled);
BENCHMARK_CAPTURE(BM_EmbreeQuery, torus100k_coherent, 1, kCoherent);
BENCHMARK_CAPTURE(BM_EmbreeQuery, torus100k_shuffled, 1, kShuffled);

void BM_EmbreeBuild(benchmark::State& state, int which) { build_index<EmbreeScene>(state, which); }
BENCHMARK_CAPTURE(BM_EmbreeBuild, torus100k, 1)->Unit(benchmark::kMillisecond);
#endif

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
