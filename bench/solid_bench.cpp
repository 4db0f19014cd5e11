// meshlod solid (octree P_k, planar and marching cubes) beside OpenVDB's level set meshing, in one process, at the
// same resolutions: N = 2^k cells across meshlod's octree root (the bounding cube padded by 1/64 a side) and OpenVDB
// voxels of the same size, their centres on meshlod's cell centres. OpenVDB: meshToLevelSet (narrow band of 3
// voxels) then volumeToMesh at adaptivity 0 and 1. meshlod: the octree of depth k, then reconstruct_solid at level
// k. Times are wall seconds (both use all cores through TBB); max_error is compare()'s Hausdorff distance to the
// input (10^6 samples a side, vertices included, maxima refined), the same measurement for every row.
//
//   meshlod_bench_solid IN.off ... [--levels 4,5,6,7]
// prints one Markdown table row per model, level and method.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>

#include "meshlod/io/mesh_io.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/solid/reconstruct_solid.hpp"

namespace {

using meshlod::IndexedMesh;
using meshlod::Index;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// OpenVDB's mesh of `input` at voxel size `voxel`, voxel centres at origin + (i + 1/2) · voxel.
IndexedMesh openvdb_mesh(const IndexedMesh& input, const meshlod::Vec3& origin, double voxel, double adaptivity,
                         double& level_set_seconds, double& mesh_seconds) {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  for (const auto& p : input.positions) points.emplace_back(float(p.x()), float(p.y()), float(p.z()));
  for (std::size_t f = 0; f < input.face_count(); ++f) {
    const auto t = input.triangle(f);
    triangles.emplace_back(t[0], t[1], t[2]);
  }
  auto transform = openvdb::math::Transform::createLinearTransform(voxel);
  transform->postTranslate(openvdb::Vec3d(origin.x() + 0.5 * voxel, origin.y() + 0.5 * voxel, origin.z() + 0.5 * voxel));
  auto start = Clock::now();
  const auto grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*transform, points, triangles);
  level_set_seconds = seconds_since(start);
  std::vector<openvdb::Vec3s> out_points;
  std::vector<openvdb::Vec3I> out_triangles;
  std::vector<openvdb::Vec4I> out_quads;
  start = Clock::now();
  openvdb::tools::volumeToMesh(*grid, out_points, out_triangles, out_quads, 0.0, adaptivity);
  mesh_seconds = seconds_since(start);
  IndexedMesh mesh;
  for (const auto& p : out_points) mesh.positions.emplace_back(p.x(), p.y(), p.z());
  mesh.face_offsets.push_back(0);
  for (const auto& t : out_triangles) {
    for (int k = 0; k < 3; ++k) mesh.indices.push_back(static_cast<Index>(t[k]));
    mesh.face_offsets.push_back(static_cast<Index>(mesh.indices.size()));
  }
  for (const auto& q : out_quads) {
    for (int k = 0; k < 4; ++k) mesh.indices.push_back(static_cast<Index>(q[k]));
    mesh.face_offsets.push_back(static_cast<Index>(mesh.indices.size()));
  }
  return mesh;
}

void print_row(const std::string& model, int level, const std::string& method, const IndexedMesh& mesh,
               const IndexedMesh& input, double bound, double seconds) {
  const meshlod::CompareResult distance = meshlod::compare(input, mesh, {.threads = 0});
  const meshlod::MeshInfo info = meshlod::mesh_info(mesh);
  std::printf("| %s | %d (%d) | %s | %zu | %.4f | %.4f | %.2f | %s | %zu | %s | %.3f |\n", model.c_str(), level,
              1 << level, method.c_str(), mesh.face_count(), bound, distance.hausdorff, distance.hausdorff / bound,
              info.genus ? std::to_string(*info.genus).c_str() : "-", info.components,
              info.manifold && info.closed ? "yes" : "no", seconds);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  std::vector<int> levels{4, 5, 6, 7};
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--levels" && i + 1 < argc) {
      levels.clear();
      for (const char* s = argv[++i]; *s;) {
        char* end = nullptr;
        levels.push_back(static_cast<int>(std::strtol(s, &end, 10)));
        s = *end == ',' ? end + 1 : end;
      }
    } else {
      files.push_back(arg);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: meshlod_bench_solid IN.off ... [--levels 4,5,6,7]\n");
    return 2;
  }
  openvdb::initialize();
  std::printf("| model | level (cells) | method | faces | bound 2^(m-k)eps | max error | error / bound | genus | "
              "components | closed manifold | seconds |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& file : files) {
    const IndexedMesh input = meshlod::read_mesh(file);
    std::string model = file.substr(file.find_last_of('/') + 1);
    model = model.substr(0, model.find_last_of('.'));
    for (const int level : levels) {
      auto start = Clock::now();
      const meshlod::solid::SolidOctree octree(input, {.depth = level});
      const double octree_seconds = seconds_since(start);
      const double bound = octree.error_bound(level);
      for (const auto method : {meshlod::solid::SolidMethod::planar, meshlod::solid::SolidMethod::marching_cubes}) {
        const meshlod::solid::SolidLevel p = meshlod::solid::reconstruct_solid(octree, level, {.method = method});
        print_row(model, level,
                  method == meshlod::solid::SolidMethod::planar ? "meshlod planar" : "meshlod mc", p.mesh, input,
                  bound, octree_seconds + p.seconds);
      }
      const double voxel = octree.cell_size();
      for (const double adaptivity : {0.0, 1.0}) {
        double level_set_seconds = 0, mesh_seconds = 0;
        const IndexedMesh mesh =
            openvdb_mesh(input, octree.root_box().min, voxel, adaptivity, level_set_seconds, mesh_seconds);
        print_row(model, level, fmt::format("OpenVDB adaptivity {:.1f}", adaptivity), mesh, input, bound,
                  level_set_seconds + mesh_seconds);
      }
    }
  }
  return 0;
}
