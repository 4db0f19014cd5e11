// compare_tool: meshlod's compare() on two OFF files, for bench/compare_vs_meshlab.sh. Prints one line of
// key=value pairs (absolute distances, mesh units). Reads the simple OFF of the libcgal-demo meshes itself until
// the library's io/ OFF reader is in; the real command-line tool is `meshlod compare`.
//
//   compare_tool A.off B.off [--samples N] [--seed S] [--threads T] [--no-vertices]
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/compare.hpp"

namespace {

/// Next line that is neither empty nor a comment.
bool next_line(std::istream& in, std::string& line) {
  while (std::getline(in, line)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") != std::string::npos) return true;
  }
  return false;
}

meshlod::IndexedMesh read_off(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw meshlod::IoError(path, {}, "cannot open");
  std::string line;
  if (!next_line(in, line) || line.substr(0, 3) != "OFF") throw meshlod::IoError(path, {}, "not an OFF file");
  std::string rest = line.substr(3);
  if (rest.find_first_not_of(" \t\r") == std::string::npos && !next_line(in, rest))
    throw meshlod::IoError(path, {}, "missing counts");
  std::size_t nv = 0, nf = 0;
  std::istringstream(rest) >> nv >> nf;
  meshlod::IndexedMesh mesh;
  mesh.positions.resize(nv);
  for (auto& p : mesh.positions) {
    if (!next_line(in, line)) throw meshlod::IoError(path, {}, "truncated vertices");
    std::istringstream(line) >> p.x() >> p.y() >> p.z();
  }
  std::vector<meshlod::Index> offsets{0};
  bool polygons = false;
  for (std::size_t f = 0; f < nf; ++f) {
    if (!next_line(in, line)) throw meshlod::IoError(path, {}, "truncated faces");
    std::istringstream ls(line);
    std::size_t n = 0;
    ls >> n;
    polygons |= n != 3;
    for (std::size_t k = 0; k < n; ++k) {
      meshlod::Index v = 0;
      ls >> v;
      mesh.indices.push_back(v);
    }
    offsets.push_back(static_cast<meshlod::Index>(mesh.indices.size()));
  }
  if (polygons) mesh.face_offsets = std::move(offsets);
  return mesh;
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 3) {
    std::cerr << "usage: compare_tool A.off B.off [--samples N] [--seed S] [--threads T] [--no-vertices]\n";
    return 2;
  }
  meshlod::CompareSettings settings;
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&] { return i + 1 < argc ? std::strtoull(argv[++i], nullptr, 10) : 0ULL; };
    if (arg == "--samples") settings.samples = value();
    else if (arg == "--seed") settings.seed = value();
    else if (arg == "--threads") settings.threads = static_cast<int>(value());
    else if (arg == "--no-vertices") settings.include_vertices = false;
    else throw meshlod::InvalidInput("unknown option " + arg);
  }
  const meshlod::IndexedMesh a = read_off(argv[1]);
  const meshlod::IndexedMesh b = read_off(argv[2]);
  settings.refine_max = false;
  const meshlod::CompareResult plain = meshlod::compare(a, b, settings);
  settings.refine_max = true;
  const meshlod::CompareResult refined = meshlod::compare(a, b, settings);
  fmt::print("faces_a={} faces_b={} samples={} ab_samples={} ba_samples={} diag_a={:.9g} "
             "ab_max={:.9g} ab_mean={:.9g} ab_rms={:.9g} ba_max={:.9g} ba_mean={:.9g} ba_rms={:.9g} "
             "ab_max_refined={:.9g} ba_max_refined={:.9g}\n",
             a.face_count(), b.face_count(), plain.samples, plain.a_to_b.samples, plain.b_to_a.samples,
             plain.diagonal, plain.a_to_b.max, plain.a_to_b.mean, plain.a_to_b.rms, plain.b_to_a.max,
             plain.b_to_a.mean, plain.b_to_a.rms, refined.a_to_b.max, refined.b_to_a.max);
  return 0;
} catch (const meshlod::Error& e) {
  std::cerr << "compare_tool: " << e.what() << "\n";
  return 1;
}
