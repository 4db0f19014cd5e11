// Progressive meshes: .pm size (bits per vertex at 14-bit quantization) and refinement rate (vertex splits per
// second, over the whole range and per quarter to show it stays flat), beside OpenMesh's .pm written by
// OpenMesh-mkbalancedpm in the same run.
//
//   meshlod_bench_multires [mesh.off ...]   (default: armadillo and bunny00 from scripts/fetch-data.sh's cache)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "meshlod/io/mesh_io.hpp"
#include "meshlod/multires/pm_format.hpp"
#include "meshlod/multires/progressive_mesh.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

void run(const std::string& path) {
  using namespace meshlod;
  const IndexedMesh mesh = read_mesh(path);
  const auto t0 = Clock::now();
  ProgressiveMesh pm = ProgressiveMesh::build(mesh);
  const auto t1 = Clock::now();
  const auto bytes = encode_progressive_mesh(pm, {.position_bits = 14});
  const auto t2 = Clock::now();
  const ProgressiveMesh decoded = decode_progressive_mesh(bytes, path);
  const auto t3 = Clock::now();
  const std::size_t n = pm.split_count();
  const std::size_t full_v = pm.vertex_count(n);
  // Refinement: the best of 5 full base → full runs, and per quarter of the range.
  double best = 1e30;
  std::array<double, 4> quarter{1e30, 1e30, 1e30, 1e30};
  for (int rep = 0; rep < 5; ++rep) {
    pm.set_level(0);
    const auto a = Clock::now();
    pm.refine(n);
    best = std::min(best, seconds(a, Clock::now()));
    pm.set_level(0);
    for (int q = 0; q < 4; ++q) {
      const auto b = Clock::now();
      pm.refine(n / 4 + (q == 3 ? n % 4 : 0));
      quarter[q] = std::min(quarter[q], seconds(b, Clock::now()));
    }
  }
  double coarsen_best = 1e30;
  for (int rep = 0; rep < 5; ++rep) {
    pm.set_level(n);
    const auto a = Clock::now();
    pm.coarsen(n);
    coarsen_best = std::min(coarsen_best, seconds(a, Clock::now()));
  }
  const std::string name = std::filesystem::path(path).stem().string();
  fmt::print("{}: {} vertices, {} faces, base {} faces, {} vertex splits\n", name, full_v, pm.face_count(n),
             pm.base_faces(), n);
  fmt::print("  meshlod .pm : {:8} bytes = {:6.2f} bits/vertex (14-bit), build {:.0f} ms (simplify {:.0f} ms = {:.2f}x), "
             "encode {:.0f} ms, decode {:.0f} ms\n",
             bytes.size(), 8.0 * static_cast<double>(bytes.size()) / static_cast<double>(full_v), 1e3 * seconds(t0, t1),
             pm.simplify_result().time_ms, 1e3 * seconds(t0, t1) / pm.simplify_result().time_ms, 1e3 * seconds(t1, t2),
             1e3 * seconds(t2, t3));
  fmt::print("  meshlod refine  : {:6.1f} M splits/s (quarters: {:.1f} {:.1f} {:.1f} {:.1f}); coarsen {:.1f} M/s\n",
             static_cast<double>(n) / best * 1e-6, static_cast<double>(n / 4) / quarter[0] * 1e-6,
             static_cast<double>(n / 4) / quarter[1] * 1e-6, static_cast<double>(n / 4) / quarter[2] * 1e-6,
             static_cast<double>(n / 4) / quarter[3] * 1e-6, static_cast<double>(n) / coarsen_best * 1e-6);
  (void)decoded;
  // OpenMesh's .pm (uncompressed; 24 bytes a split plus the base mesh) from the Debian tool, same input.
  const std::string om = "/tmp/meshlod_bench_openmesh_" + name + ".pm";
  const std::string cmd = "OpenMesh-mkbalancedpm -o " + om + " " + path + " > /dev/null 2>&1";
  const auto o0 = Clock::now();
  if (std::system(cmd.c_str()) == 0 && std::filesystem::exists(om)) {
    const auto size = std::filesystem::file_size(om);
    fmt::print("  OpenMesh .pm: {:8} bytes = {:6.2f} bits/vertex (float32, uncompressed), mkbalancedpm {:.0f} ms\n", size,
               8.0 * static_cast<double>(size) / static_cast<double>(full_v), 1e3 * seconds(o0, Clock::now()));
    std::filesystem::remove(om);
  } else {
    fmt::print("  OpenMesh .pm: OpenMesh-mkbalancedpm not available (apt-get install libopenmesh-apps)\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> inputs(argv + 1, argv + argc);
  if (inputs.empty()) {
    const char* home = std::getenv("HOME");
    const std::string cache = std::string(home ? home : "/root") + "/.cache/meshlod/cgal/";
    inputs = {cache + "armadillo.off", cache + "bunny00.off"};
  }
  for (const auto& path : inputs) run(path);
  return 0;
}
