#include "meshlod/solid/reconstruct_solid.hpp"

#include <chrono>
#include <fmt/format.h>
#include <tbb/task_arena.h>

#include "meshlod/core/error.hpp"
#include "solid/detail/reconstructions.hpp"

namespace meshlod::solid {

SolidLevel reconstruct_solid(const SolidOctree& octree, int level, const ReconstructSettings& settings) {
  if (level < 1 || level > octree.depth()) {
    throw InvalidInput(fmt::format("solid: level {} outside [1, {}] (the octree depth)", level, octree.depth()));
  }
  if (settings.threads < 0) throw InvalidInput("solid: threads must be >= 0");
  const auto start = std::chrono::steady_clock::now();
  SolidLevel result;
  tbb::task_arena arena(settings.threads == 0 ? tbb::task_arena::automatic : settings.threads);
  arena.execute([&] {
    const bool planar = settings.method == SolidMethod::planar;
    const detail::LevelSurface surface = detail::build_level_surface(octree, level, planar);
    if (planar) {
      result.mesh = detail::planar_mesh(octree, surface, settings.simplify);
      return;
    }
    result.mesh = detail::marching_cubes_mesh(surface);
    for (Vec3& p : result.mesh.positions) p = octree.to_mesh_units(p);
  });
  const OctreeLevelCounts counts = octree.counts(level);
  result.level = level;
  result.octree_nodes = counts.nodes;
  result.grey_cells = counts.grey_leaves;
  result.error_bound = octree.error_bound(level);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace meshlod::solid
