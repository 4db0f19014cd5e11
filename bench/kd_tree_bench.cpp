// Nearest-neighbour search: meshlod's KdTree (ICP's correspondence search) against nanoflann's
// KDTreeSingleIndexAdaptor, same points, same queries, same leaf size, in the same process. The queries are what
// ICP asks: surface points displaced by 0.2 % of the diagonal (near convergence) and by 3 % (a first iteration),
// and, as a worst case ICP does not meet, uniform points in the bounding box.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <nanoflann.hpp>

#include "meshlod/core/generators.hpp"
#include "meshlod/geometry/kd_tree.hpp"

namespace {

using meshlod::Vec3;

constexpr int kLeafSize = 8;

struct Cloud {
  std::vector<Vec3> points;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return points.size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t d) const { return points[i][static_cast<int>(d)]; }
  template <typename Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using NanoTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3,
                                                     std::uint32_t>;

const Cloud& surface() {
  static const Cloud cloud{meshlod::generate::trefoil(800, 96).positions};
  return cloud;
}

/// Query set 0: uniform in the bounding box; 1: offsets of 3 % of the diagonal; 2: offsets of 0.2 %.
const std::vector<Vec3>& queries(std::int64_t set) {
  static const std::array<std::vector<Vec3>, 3> sets = [] {
    std::mt19937 rng(1);
    meshlod::BoundingBox box;
    for (const Vec3& p : surface().points) box.add(p);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> coarse(0, 0.03 * box.diagonal() / std::sqrt(3.0));
    std::normal_distribution<double> fine(0, 0.002 * box.diagonal() / std::sqrt(3.0));
    std::array<std::vector<Vec3>, 3> q;
    for (std::size_t i = 0; i < surface().points.size(); i += 2) {
      const Vec3& p = surface().points[i];
      q[0].push_back(box.min + (box.max - box.min).cwiseProduct(Vec3(u(rng), u(rng), u(rng))));
      q[1].push_back(p + Vec3(coarse(rng), coarse(rng), coarse(rng)));
      q[2].push_back(p + Vec3(fine(rng), fine(rng), fine(rng)));
    }
    return q;
  }();
  return sets[static_cast<std::size_t>(set)];
}

void BM_meshlod_build(benchmark::State& state) {
  for (auto _ : state) {
    meshlod::geometry::KdTree tree(surface().points, kLeafSize);
    benchmark::DoNotOptimize(tree.size());
  }
  state.counters["points"] = static_cast<double>(surface().points.size());
}

void BM_nanoflann_build(benchmark::State& state) {
  for (auto _ : state) {
    NanoTree tree(3, surface(), nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
    tree.buildIndex();
    benchmark::DoNotOptimize(&tree);
  }
  state.counters["points"] = static_cast<double>(surface().points.size());
}

void BM_meshlod_query(benchmark::State& state) {
  const meshlod::geometry::KdTree tree(surface().points, kLeafSize);
  const std::vector<Vec3>& q = queries(state.range(0));
  for (auto _ : state) {
    double sum = 0;
    for (const Vec3& p : q) sum += tree.nearest(p).distance_squared;
    benchmark::DoNotOptimize(sum);
  }
  state.counters["queries/s"] =
      benchmark::Counter(static_cast<double>(q.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_nanoflann_query(benchmark::State& state) {
  NanoTree tree(3, surface(), nanoflann::KDTreeSingleIndexAdaptorParams(kLeafSize));
  tree.buildIndex();
  const std::vector<Vec3>& q = queries(state.range(0));
  for (auto _ : state) {
    double sum = 0;
    for (const Vec3& p : q) {
      std::uint32_t index = 0;
      double distance = 0;
      nanoflann::KNNResultSet<double, std::uint32_t> result(1);
      result.init(&index, &distance);
      tree.findNeighbors(result, p.data(), nanoflann::SearchParams());
      sum += distance;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.counters["queries/s"] =
      benchmark::Counter(static_cast<double>(q.size()), benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_meshlod_build)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_nanoflann_build)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_meshlod_query)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_nanoflann_query)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
