// compare(): both one-sided distances in one parallel loop over fixed chunks of samples. Chunks are fixed by the
// sample count, never by the thread count, and their partial sums are added in chunk order afterwards, so the
// floating-point result is the same for 1 or 64 threads.
#include "meshlod/metrics/compare.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>

#include <fmt/format.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_invoke.h>
#include <oneapi/tbb/task_arena.h>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/surface_sampling.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"
#include "metrics/detail/power_of_two_scale.hpp"

namespace meshlod {
namespace {

constexpr std::size_t kChunk = 4096;
constexpr std::size_t kMinAutoSamples = 1'000'000;
constexpr std::size_t kAutoSamplesPerTriangle = 2;

/// One mesh prepared for comparison: triangulated if needed, sampler and per-vertex use flags.
struct Prepared {
  std::optional<IndexedMesh> triangulated;  ///< set when the input had polygons
  const IndexedMesh* mesh = nullptr;
  std::vector<char> is_referenced;  ///< per vertex: used by some face

  Prepared(const IndexedMesh& input, const char* name) {
    if (input.vertex_count() == 0 || input.face_count() == 0)
      throw InvalidInput(fmt::format("compare: mesh {} is empty ({} vertices, {} faces); both meshes need faces", name,
                                     input.vertex_count(), input.face_count()));
    check_consistent(input);
    mesh = &input;
    if (!input.is_triangle_mesh()) {
      triangulated.emplace(input);
      triangulate(*triangulated);
      mesh = &*triangulated;
    }
    is_referenced.assign(mesh->vertex_count(), 0);
    for (Index v : mesh->indices) is_referenced[v] = 1;
  }
};

/// One direction X -> Y.
struct Direction {
  const Prepared* from;
  const TriangleBvh* to;
  const SurfaceSampler* sampler;
  std::size_t area_samples;
  std::vector<float>* vertex_distance;  ///< null unless per-vertex output is asked
};

/// A fixed chunk of work: area samples [first, first + count) or vertices [first, first + count) of one direction.
struct Task {
  int direction;
  bool is_vertex;
  std::size_t first;
  std::size_t count;
};

struct ChunkStats {
  double max = 0;
  double sum = 0;
  double sum2 = 0;
  std::size_t count = 0;
  Index max_face = kInvalidIndex;  ///< area chunks: where the chunk's largest distance was sampled
  double max_r1 = 0, max_r2 = 0;   ///< ... at a + r1·(b - a) + r2·(c - a)

  void add(double d) {
    max = std::max(max, d);
    sum += d;
    sum2 += d * d;
    ++count;
  }
};

constexpr int kRefineCandidates = 64;
constexpr int kRefineIterations = 48;

/// Local maximum of the distance to `to` over triangle `face` of `mesh`, by a compass search in (r1, r2) started at
/// a sample: sampling finds the neighbourhood of the peak, the search climbs it, so the max no longer depends on
/// how close the luckiest sample fell to the peak (its error shrinks from the sample spacing to 2^-48 of a face).
double refine_local_max(const IndexedMesh& mesh, const TriangleBvh& to, Index face, double r1, double r2,
                        double start) {
  const auto [ia, ib, ic] = mesh.triangle(face);
  const Vec3& a = mesh.positions[ia];
  const Vec3 ab = mesh.positions[ib] - a;
  const Vec3 ac = mesh.positions[ic] - a;
  Index hint = kInvalidIndex;
  auto eval = [&](double x, double y) {
    const ClosestPoint cp = to.closest_point(a + x * ab + y * ac, std::numeric_limits<double>::infinity(), hint);
    hint = cp.face;
    return cp.distance;
  };
  double best = std::max(start, eval(r1, r2));
  double step = 1.0 / 16;
  static constexpr double kDirs[6][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, -1}, {-1, 1}};
  for (int it = 0; it < kRefineIterations; ++it) {
    bool moved = false;
    for (const auto& d : kDirs) {
      double x = std::clamp(r1 + step * d[0], 0.0, 1.0);
      double y = std::clamp(r2 + step * d[1], 0.0, 1.0);
      if (x + y > 1) {  // back onto the edge bc, keeping x - y
        const double excess = (x + y - 1) / 2;
        x = std::clamp(x - excess, 0.0, 1.0);
        y = 1 - x;
      }
      const double v = eval(x, y);
      if (v > best) {
        best = v;
        r1 = x;
        r2 = y;
        moved = true;
      }
    }
    if (!moved) step /= 2;
  }
  return best;
}

ChunkStats run_task(const Task& task, const Direction& dir, std::uint64_t seed, bool include_vertices) {
  ChunkStats stats;
  Index hint = kInvalidIndex;
  if (!task.is_vertex) {
    std::vector<SurfaceSample> samples(task.count);
    dir.sampler->generate(dir.area_samples, seed, task.first, samples);
    for (const SurfaceSample& s : samples) {
      const ClosestPoint cp = dir.to->closest_point(s.position, std::numeric_limits<double>::infinity(), hint);
      hint = cp.face;
      if (cp.distance > stats.max || stats.max_face == kInvalidIndex) {
        stats.max_face = s.face;
        stats.max_r1 = s.barycentric[1];
        stats.max_r2 = s.barycentric[2];
      }
      stats.add(cp.distance);
    }
    return stats;
  }
  const IndexedMesh& mesh = *dir.from->mesh;
  for (std::size_t v = task.first; v < task.first + task.count; ++v) {
    const ClosestPoint cp = dir.to->closest_point(mesh.positions[v], std::numeric_limits<double>::infinity(), hint);
    hint = cp.face;
    if (dir.vertex_distance) (*dir.vertex_distance)[v] = static_cast<float>(cp.distance);
    if (include_vertices && dir.from->is_referenced[v]) stats.add(cp.distance);
  }
  return stats;
}

}  // namespace

CompareResult compare(const IndexedMesh& a, const IndexedMesh& b, const CompareSettings& settings) {
  if (settings.threads < 0) throw InvalidInput(fmt::format("compare: threads = {} (must be >= 0)", settings.threads));
  // Coordinates far from 1 (beyond 2^±200) overflow or underflow the distance arithmetic (NaN, infinite
  // diagonal): such meshes are measured as copies scaled by a power of two, which is exact, and scaled back.
  if (const int exponent = metrics_detail::unit_scale_exponent(a, b); std::abs(exponent) > metrics_detail::kLargestSafeExponent) {
    IndexedMesh scaled_a = a, scaled_b = b;
    metrics_detail::scale_positions(scaled_a, -exponent);
    metrics_detail::scale_positions(scaled_b, -exponent);
    CompareResult result = compare(scaled_a, scaled_b, settings);
    for (OneSidedDistance* side : {&result.a_to_b, &result.b_to_a}) {
      side->max = std::ldexp(side->max, exponent);
      side->mean = std::ldexp(side->mean, exponent);
      side->rms = std::ldexp(side->rms, exponent);
    }
    result.hausdorff = std::ldexp(result.hausdorff, exponent);
    result.diagonal = std::ldexp(result.diagonal, exponent);
    for (std::vector<float>* distances : {&result.a_vertex_distance, &result.b_vertex_distance}) {
      for (float& d : *distances) d = std::ldexp(d, exponent);  // a float: infinite beyond ~3e38
    }
    return result;
  }
  const Prepared pa(a, "A");
  const Prepared pb(b, "B");

  CompareResult result;
  result.diagonal = pa.mesh->bounding_box().diagonal();
  const std::size_t n =
      settings.samples > 0
          ? settings.samples
          : std::max(kMinAutoSamples, kAutoSamplesPerTriangle * std::max(pa.mesh->face_count(), pb.mesh->face_count()));
  result.samples = n;

  tbb::task_arena arena(settings.threads == 0 ? tbb::task_arena::automatic : settings.threads);
  TriangleBvh bvh_a;
  TriangleBvh bvh_b;
  arena.execute([&] {
    tbb::parallel_invoke([&] { bvh_a = TriangleBvh(*pa.mesh); }, [&] { bvh_b = TriangleBvh(*pb.mesh); });
  });
  const SurfaceSampler sampler_a(*pa.mesh);
  const SurfaceSampler sampler_b(*pb.mesh);

  if (settings.per_vertex_error) {
    result.a_vertex_distance.assign(pa.mesh->vertex_count(), 0.0f);
    result.b_vertex_distance.assign(pb.mesh->vertex_count(), 0.0f);
  }
  const Direction dirs[2] = {
      {&pa, &bvh_b, &sampler_a, sampler_a.total_area() > 0 ? n : 0,
       settings.per_vertex_error ? &result.a_vertex_distance : nullptr},
      {&pb, &bvh_a, &sampler_b, sampler_b.total_area() > 0 ? n : 0,
       settings.per_vertex_error ? &result.b_vertex_distance : nullptr}};
  for (int d = 0; d < 2; ++d) {
    if (dirs[d].area_samples == 0 && !settings.include_vertices)
      throw InvalidInput(fmt::format("compare: mesh {} has zero area and include_vertices is false: nothing to sample",
                                     d == 0 ? "A" : "B"));
  }

  std::vector<Task> tasks;
  const bool want_vertices = settings.include_vertices || settings.per_vertex_error;
  for (int d = 0; d < 2; ++d) {
    for (std::size_t first = 0; first < dirs[d].area_samples; first += kChunk)
      tasks.push_back({d, false, first, std::min(kChunk, dirs[d].area_samples - first)});
    const std::size_t vn = dirs[d].from->mesh->vertex_count();
    if (want_vertices)
      for (std::size_t first = 0; first < vn; first += kChunk) tasks.push_back({d, true, first, std::min(kChunk, vn - first)});
  }

  std::vector<ChunkStats> stats(tasks.size());
  std::atomic<bool> cancelled{false};
  std::mutex progress_mutex;
  std::size_t done = 0;
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tasks.size(), 1), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t t = r.begin(); t != r.end(); ++t) {
        if (cancelled.load(std::memory_order_relaxed)) return;
        stats[t] = run_task(tasks[t], dirs[tasks[t].direction], settings.seed, settings.include_vertices);
        if (settings.progress) {
          const std::lock_guard lock(progress_mutex);
          ++done;
          if (!cancelled.load(std::memory_order_relaxed) &&
              !settings.progress(static_cast<double>(done) / static_cast<double>(tasks.size())))
            cancelled.store(true, std::memory_order_relaxed);
        }
      }
    });
  });
  if (cancelled.load()) throw Cancelled();

  ChunkStats total[2];
  for (std::size_t t = 0; t < tasks.size(); ++t) {
    ChunkStats& into = total[tasks[t].direction];
    into.max = std::max(into.max, stats[t].max);
    into.sum += stats[t].sum;
    into.sum2 += stats[t].sum2;
    into.count += stats[t].count;
  }
  OneSidedDistance* out[2] = {&result.a_to_b, &result.b_to_a};
  for (int d = 0; d < 2; ++d) {
    const double count = static_cast<double>(std::max<std::size_t>(total[d].count, 1));
    out[d]->max = total[d].max;
    out[d]->mean = total[d].sum / count;
    out[d]->rms = std::sqrt(total[d].sum2 / count);
    out[d]->samples = total[d].count;
  }
  if (settings.refine_max) {
    // The best chunks of each direction, in a fixed order (distance, then chunk index), refined in parallel.
    std::vector<std::size_t> order;
    for (std::size_t t = 0; t < tasks.size(); ++t)
      if (stats[t].max_face != kInvalidIndex) order.push_back(t);
    std::vector<std::size_t> picked;
    for (int d = 0; d < 2; ++d) {
      std::vector<std::size_t> mine;
      for (std::size_t t : order)
        if (tasks[t].direction == d) mine.push_back(t);
      const std::size_t k = std::min<std::size_t>(kRefineCandidates, mine.size());
      std::partial_sort(mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(k), mine.end(),
                        [&](std::size_t x, std::size_t y) {
                          return stats[x].max != stats[y].max ? stats[x].max > stats[y].max : x < y;
                        });
      picked.insert(picked.end(), mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(k));
    }
    std::vector<double> refined(picked.size());
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, picked.size(), [&](std::size_t i) {
        const ChunkStats& c = stats[picked[i]];
        const Direction& dir = dirs[tasks[picked[i]].direction];
        refined[i] = refine_local_max(*dir.from->mesh, *dir.to, c.max_face, c.max_r1, c.max_r2, c.max);
      });
    });
    for (std::size_t i = 0; i < picked.size(); ++i) {
      OneSidedDistance& o = *out[tasks[picked[i]].direction];
      o.max = std::max(o.max, refined[i]);
    }
  }
  result.hausdorff = std::max(result.a_to_b.max, result.b_to_a.max);
  return result;
}

}  // namespace meshlod
