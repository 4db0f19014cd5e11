// Attribute quadrics in qem and halfedge (SimplifySettings::normal_weight, color_weight): what the weights buy and
// cost. For every mesh, ratio and weight it prints the thread CPU time of simplify() alone (best of --repeat), its
// ratio to the weight-0 run of the same method, the geometric error by Metro (compare(): mean of both sides and
// Hausdorff, relative to the input's bounding-box diagonal), and the attribute error by attribute_error() (normal
// angle in degrees, RGBA colour distance; mean over the surface and max).
//
// --attribute normal weights the normals (inputs without per-vertex normals get angle-weighted vertex normals);
// --attribute color weights the colours, and inputs without per-vertex colours get a colour field the geometry does
// not show: bands of 1/8 of the diagonal along the box's longest axis, alternately red and white.
//
// Usage: meshlod_bench_attributes [--repeat N] [--ratios 0.1,0.01] [--weights 0.003,0.01] [--attribute normal|color]
//        mesh...

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/geometry/normals.hpp"
#include "meshlod/io/mesh_io.hpp"
#include "meshlod/metrics/attribute_error.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/simplify/simplify.hpp"

namespace {

using namespace meshlod;

// CPU time of this thread (the machine is shared; wall time would measure the scheduler).
double thread_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) * 1e-6;
}

std::vector<double> parse_list(const char* text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stod(item));
  return out;
}

void add_stripes(IndexedMesh& m) {
  const BoundingBox box = m.bounding_box();
  int axis = 0;
  (box.max - box.min).maxCoeff(&axis);
  const double band = box.diagonal() / 8;
  m.colors.clear();
  for (const Vec3& p : m.positions) {
    const auto k = static_cast<long>(std::floor((p[axis] - box.min[axis]) / band));
    m.colors.push_back(k % 2 == 0 ? Color(1, 0, 0, 1) : Color(1, 1, 1, 1));
  }
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  bool color = false;
  std::vector<double> ratios = {0.1};
  std::vector<double> weights = {0.003, 0.01};
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--ratios" && i + 1 < argc) {
      ratios = parse_list(argv[++i]);
    } else if (a == "--weights" && i + 1 < argc) {
      weights = parse_list(argv[++i]);
    } else if (a == "--attribute" && i + 1 < argc) {
      color = std::string(argv[++i]) == "color";
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: meshlod_bench_attributes [--repeat N] [--ratios 0.1,0.01] [--weights 0.003,0.01] "
                         "[--attribute normal|color] mesh...\n");
    return 2;
  }
  weights.insert(weights.begin(), 0.0);
  std::printf("weighted: %s\n", color ? "colours" : "normals");
  std::printf("%-16s %6s %-8s %7s %8s %6s %9s %9s %8s %8s %8s %8s\n", "mesh", "ratio", "method", "weight", "cpu_ms",
              "x_w0", "mean_rel", "hausd_rel", "n_mean", "n_max", "c_mean", "c_max");
  for (const std::string& path : files) {
    IndexedMesh input = read_mesh(path);
    if (!input.is_triangle_mesh()) triangulate(input);
    if (input.normals.empty()) geometry::compute_vertex_normals(input);
    if (color && input.colors.empty()) add_stripes(input);
    const std::string name = path.substr(path.find_last_of('/') + 1);
    for (const double ratio : ratios) {
      for (const SimplifyMethod method : {SimplifyMethod::qem, SimplifyMethod::halfedge}) {
        double base_ms = 0;
        for (const double w : weights) {
          double best = std::numeric_limits<double>::infinity();
          IndexedMesh output;
          for (int r = 0; r < repeat; ++r) {
            IndexedMesh m = input;
            const double t0 = thread_cpu_ms();
            (void)simplify(m, {.method = method, .target_ratio = ratio, .normal_weight = color ? 0.0 : w,
                               .color_weight = color ? w : 0.0});
            best = std::min(best, thread_cpu_ms() - t0);
            output = std::move(m);
          }
          if (w == 0) base_ms = best;
          const CompareResult d = compare(input, output, {.samples = 200000});
          const AttributeErrorResult e = attribute_error(input, output);
          std::printf("%-16s %6.3f %-8s %7.3g %8.1f %6.2f %9.3e %9.3e %8.2f %8.1f %8.4f %8.3f\n", name.c_str(), ratio,
                      method == SimplifyMethod::qem ? "qem" : "halfedge", w, best, best / base_ms,
                      std::max(d.a_to_b.mean, d.b_to_a.mean) / d.diagonal, d.hausdorff / d.diagonal, e.normal.mean,
                      e.normal.max, e.color.mean, e.color.max);
          std::fflush(stdout);
        }
      }
    }
  }
  return 0;
}
