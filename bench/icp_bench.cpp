// ICP speed and accuracy of meshlod beside Open3D's RegistrationICP (libopen3d-dev), in one process, on the case of
// tests/unit/geometry/test_icp.cpp's real-data test: bunny00 (37 706 vertices) as the fixed mesh; moving = every
// third vertex (12 569 points, no exact correspondences) with Gaussian noise of 0.1 % of the bounding-box diagonal,
// displaced by 0.1 rad (5.7°) and 2 % of the diagonal.
//
// Each timed call is a whole registration from the same start: meshlod's icp() builds its kd-tree, the fixed mesh's
// area-weighted vertex normals and (for the boundary rejection) its connectivity; Open3D's RegistrationICP builds
// its kd-tree and gets the same normals as a point cloud attribute, set outside the timed region. Counters: the
// rotation error (degrees) and translation error (fraction of the diagonal) against the known displacement, the
// final inlier RMS (fraction of the diagonal) and, for meshlod, the iterations.
// Stop rules differ: meshlod stops when an update rotates by < 1e-7 rad and moves by < 1e-7 of the diagonal;
// Open3D when the relative change of its fitness and inlier RMSE are both < 1e-7 (or after 300 iterations). Open3D
// pairs points closer than max_correspondence_distance (5 % of the diagonal here); meshlod rejects pairs beyond 3×
// the median distance and pairs on the fixed mesh's boundary.
//
// Build and run (docs/BENCHMARKS.md): cmake --preset bench && cmake --build build/bench --target meshlod_bench_icp &&
//   build/bench/bench/meshlod_bench_icp      (reads $MESHLOD_DATA_CACHE/cgal/bunny00.off, default ~/.cache/meshlod)
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include "meshlod/geometry/icp.hpp"
#include "meshlod/geometry/normals.hpp"
#include "meshlod/io/mesh_io.hpp"

#ifdef MESHLOD_HAVE_OPEN3D
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#endif

namespace {

using meshlod::IndexedMesh;
using meshlod::Vec3;

struct Case {
  IndexedMesh fixed, moving;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();  ///< maps moving onto fixed
  double diagonal = 0;
};

const Case& bunny() {
  static const Case c = [] {
    const char* env = std::getenv("MESHLOD_DATA_CACHE");
    const char* home = std::getenv("HOME");
    const std::filesystem::path cache = env ? env : std::string(home ? home : "/root") + "/.cache/meshlod";
    Case out;
    out.fixed = meshlod::read_mesh(cache / "cgal" / "bunny00.off");
    out.diagonal = out.fixed.bounding_box().diagonal();
    out.truth.linear() = Eigen::AngleAxisd(0.1, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
    out.truth.translation() = 0.02 * out.diagonal * Vec3(1, -1, 0.5).normalized();
    std::mt19937 rng(9);
    std::normal_distribution<double> noise(0, 0.001 * out.diagonal);
    for (std::size_t v = 0; v < out.fixed.vertex_count(); v += 3) {
      out.moving.positions.push_back(out.truth.inverse() *
                                     (out.fixed.positions[v] + Vec3(noise(rng), noise(rng), noise(rng))));
    }
    return out;
  }();
  return c;
}

void set_accuracy(benchmark::State& state, const Case& c, const Eigen::Isometry3d& found, double rms) {
  state.counters["rot_err_deg"] =
      Eigen::AngleAxisd(found.linear().transpose() * c.truth.linear()).angle() * 180 / 3.141592653589793;
  state.counters["shift_err"] = (found.translation() - c.truth.translation()).norm() / c.diagonal;
  state.counters["rms"] = rms / c.diagonal;
}

// Argument: 0 point-to-plane, 1 point-to-point.
void BM_meshlod_icp(benchmark::State& state) {
  const Case& c = bunny();
  const auto metric =
      state.range(0) == 0 ? meshlod::geometry::IcpMetric::point_to_plane : meshlod::geometry::IcpMetric::point_to_point;
  meshlod::geometry::IcpResult r;
  for (auto _ : state) {
    r = meshlod::geometry::icp(c.moving, c.fixed, {.metric = metric, .max_iterations = 300, .tolerance = 1e-7});
    benchmark::DoNotOptimize(r.transform);
  }
  set_accuracy(state, c, r.transform, r.rms);
  state.counters["iterations"] = r.iterations;
}
BENCHMARK(BM_meshlod_icp)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

#ifdef MESHLOD_HAVE_OPEN3D
void BM_open3d_icp(benchmark::State& state) {
  namespace reg = open3d::pipelines::registration;
  const Case& c = bunny();
  open3d::geometry::PointCloud target(c.fixed.positions), source(c.moving.positions);
  target.normals_ = meshlod::geometry::vertex_normals(c.fixed, meshlod::geometry::NormalWeight::area);
  const reg::ICPConvergenceCriteria criteria(1e-7, 1e-7, 300);
  reg::RegistrationResult r;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      r = reg::RegistrationICP(source, target, 0.05 * c.diagonal, Eigen::Matrix4d::Identity(),
                               reg::TransformationEstimationPointToPlane(), criteria);
    } else {
      r = reg::RegistrationICP(source, target, 0.05 * c.diagonal, Eigen::Matrix4d::Identity(),
                               reg::TransformationEstimationPointToPoint(), criteria);
    }
    benchmark::DoNotOptimize(r.transformation_);
  }
  set_accuracy(state, c, Eigen::Isometry3d(r.transformation_), r.inlier_rmse_);
  state.counters["fitness"] = r.fitness_;
}
BENCHMARK(BM_open3d_icp)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
#endif

}  // namespace

BENCHMARK_MAIN();
