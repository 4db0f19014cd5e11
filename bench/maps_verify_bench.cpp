// The cost of verifying an adaptive MAPS remesh: verified_adaptive_remesh() with the certificate
// (certify_hausdorff_within() after the light check) against the full compare() confirmation, interleaved in one
// process over one hierarchy per case; then, on the kept remesh, the certificate alone against compare()'s default
// measurement, each as wall time and as process CPU time (std::clock(): all threads; on a loaded machine the
// figure that waits least on the others). Settings as `meshlod maps` (check 2 samples per input face in [25,000, 125,000], all threads).
//
//   meshlod_bench_maps_verify MESH TOLERANCE FEATURE_ANGLE [MESH TOLERANCE FEATURE_ANGLE ...]
//   e.g. fandisk.off 0.01 75 fandisk.off 0.05 75 torus3.ply 0.01 0
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdlib>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "meshlod/io/mesh_io.hpp"
#include "meshlod/maps/dk_hierarchy.hpp"
#include "meshlod/maps/verified_remesh.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/hausdorff_certificate.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point a) { return std::chrono::duration<double, std::milli>(Clock::now() - a).count(); }
double cpu_ms_since(std::clock_t a) { return 1000.0 * static_cast<double>(std::clock() - a) / CLOCKS_PER_SEC; }

/// Wall and CPU milliseconds of repeated runs of one variant.
struct Times {
  std::vector<double> wall, cpu;
  template <class F>
  auto time(F&& f) {
    const auto t = Clock::now();
    const std::clock_t c = std::clock();
    auto result = f();
    wall.push_back(ms_since(t));
    cpu.push_back(cpu_ms_since(c));
    return result;
  }
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void run(const std::string& path, double tolerance, double feature_angle) {
  using namespace meshlod;
  const IndexedMesh mesh = read_mesh(path);
  maps::HierarchySettings hs;
  hs.feature_angle_degrees = feature_angle;
  const maps::Hierarchy hierarchy = maps::build_hierarchy(mesh, hs);
  const CompareSettings check{.samples = std::clamp<std::size_t>(2 * mesh.face_count(), 25000, 125000),
                              .threads = 0,
                              .per_vertex_error = true};
  const CompareSettings measure{.threads = 0, .per_vertex_error = true};
  maps::VerifiedRemeshSettings settings{.remesh = {.tolerance = tolerance},
                                        .check = check,
                                        .confirm = measure,
                                        .certificate = {.threads = 0}};
  const double bound = tolerance * maps::largest_box_side(mesh);
  Times with_certificate, with_compare, certificate_alone, compare_alone;
  maps::VerifiedRemeshResult kept;
  for (int rep = 0; rep < 5; ++rep) {
    settings.certify = true;
    kept = with_certificate.time([&] { return maps::verified_adaptive_remesh(mesh, hierarchy, settings); });
    settings.certify = false;
    const maps::VerifiedRemeshResult measured =
        with_compare.time([&] { return maps::verified_adaptive_remesh(mesh, hierarchy, settings); });
    const HausdorffCertificate c = certificate_alone.time(
        [&] { return certify_hausdorff_within(mesh, kept.remesh.mesh, bound, {.max_depth = 7, .threads = 0}); });
    const CompareResult full = compare_alone.time([&] { return compare(mesh, kept.remesh.mesh, {.threads = 0}); });
    if (rep == 0)
      fmt::print("{} eps {}: {} faces, {} rounds, certified {} (bound {:.5g}, measured {:.5g}, compare() {:.5g} of "
                 "eps*B {:.5g}); without the certificate {} faces, {} rounds; certificate evaluations {} + {}\n",
                 path, tolerance, kept.remesh.mesh.face_count(), kept.rounds, kept.is_certified, c.upper_bound,
                 kept.measured_distance(), full.hausdorff, bound, measured.remesh.mesh.face_count(), measured.rounds,
                 c.a_to_b.evaluations, c.b_to_a.evaluations);
  }
  double load[3] = {0, 0, 0};
  (void)getloadavg(load, 3);
  const auto row = [](const char* name, const Times& t) {
    fmt::print("  {:<34} wall best {:7.1f} median {:7.1f} | CPU best {:7.1f} median {:7.1f} ms\n", name,
               *std::min_element(t.wall.begin(), t.wall.end()), median(t.wall),
               *std::min_element(t.cpu.begin(), t.cpu.end()), median(t.cpu));
  };
  row("verified remesh, certificate", with_certificate);
  row("verified remesh, full compare()", with_compare);
  row("kept remesh: certificate alone", certificate_alone);
  row("kept remesh: compare() default", compare_alone);
  fmt::print("  (5 runs interleaved; remesh alone {:.1f} ms; load {:.2f} {:.2f} {:.2f})\n", kept.remesh.seconds * 1000,
             load[0], load[1], load[2]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4 || (argc - 1) % 3 != 0) {
    fmt::print(stderr, "usage: meshlod_bench_maps_verify MESH TOLERANCE FEATURE_ANGLE [...]\n");
    return 2;
  }
  for (int i = 1; i + 2 < argc; i += 3) run(argv[i], std::atof(argv[i + 1]), std::atof(argv[i + 2]));
  return 0;
}
