// The cost of verifying an adaptive MAPS remesh: verified_adaptive_remesh() with the certificate
// (certify_hausdorff_within() after the light check) against the full compare() confirmation, interleaved in one
// process over one hierarchy per case; then, on the kept remesh, the certificate alone against compare()'s default
// measurement. Settings as `meshlod maps` (check 2 samples per input face in [25,000, 125,000], all threads).
//
//   meshlod_bench_maps_verify MESH TOLERANCE FEATURE_ANGLE [MESH TOLERANCE FEATURE_ANGLE ...]
//   e.g. fandisk.off 0.01 75 fandisk.off 0.05 75 torus3.ply 0.01 0
#include <algorithm>
#include <chrono>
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
  std::vector<double> with_certificate, with_compare, certificate_alone, compare_alone;
  maps::VerifiedRemeshResult kept;
  for (int rep = 0; rep < 5; ++rep) {
    settings.certify = true;
    auto t = Clock::now();
    kept = maps::verified_adaptive_remesh(mesh, hierarchy, settings);
    with_certificate.push_back(ms_since(t));
    settings.certify = false;
    t = Clock::now();
    const maps::VerifiedRemeshResult measured = maps::verified_adaptive_remesh(mesh, hierarchy, settings);
    with_compare.push_back(ms_since(t));
    t = Clock::now();
    const HausdorffCertificate c = certify_hausdorff_within(mesh, kept.remesh.mesh, bound, {.threads = 0});
    certificate_alone.push_back(ms_since(t));
    t = Clock::now();
    const CompareResult full = compare(mesh, kept.remesh.mesh, {.threads = 0});
    compare_alone.push_back(ms_since(t));
    if (rep == 0)
      fmt::print("{} eps {}: {} faces, {} rounds, certified {} (bound {:.5g}, measured {:.5g}, compare() {:.5g} of "
                 "eps*B {:.5g}); without the certificate {} faces, {} rounds; certificate evaluations {} + {}\n",
                 path, tolerance, kept.remesh.mesh.face_count(), kept.rounds, kept.is_certified, c.upper_bound,
                 kept.measured_distance(), full.hausdorff, bound, measured.remesh.mesh.face_count(), measured.rounds,
                 c.a_to_b.evaluations, c.b_to_a.evaluations);
  }
  double load[3] = {0, 0, 0};
  (void)getloadavg(load, 3);
  fmt::print("  ms, best / median of 5 interleaved: verified remesh with certificate {:.1f} / {:.1f}, with full "
             "compare {:.1f} / {:.1f}; on the kept remesh: certificate {:.1f} / {:.1f}, compare() default {:.1f} / "
             "{:.1f}  (remesh alone {:.1f} ms; load {:.2f} {:.2f} {:.2f})\n",
             *std::min_element(with_certificate.begin(), with_certificate.end()), median(with_certificate),
             *std::min_element(with_compare.begin(), with_compare.end()), median(with_compare),
             *std::min_element(certificate_alone.begin(), certificate_alone.end()), median(certificate_alone),
             *std::min_element(compare_alone.begin(), compare_alone.end()), median(compare_alone),
             kept.remesh.seconds * 1000, load[0], load[1], load[2]);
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
