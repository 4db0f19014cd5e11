#include <algorithm>

#include "solid/detail/reconstructions.hpp"

namespace meshlod::solid::detail {
namespace {

bool share_cell_face(int edge_a, int edge_b) {
  const auto fa = faces_of_cube_edge(edge_a), fb = faces_of_cube_edge(edge_b);
  return fa[0] == fb[0] || fa[0] == fb[1] || fa[1] == fb[0] || fa[1] == fb[1];
}

/// A corner of the loop whose fan puts no chord on a cell face (a chord there could cross the neighbour cell's
/// triangles), or -1.
int fan_apex(const std::uint8_t* cube_edges, std::size_t n) {
  for (std::size_t apex = 0; apex < n; ++apex) {
    bool clear = true;
    for (std::size_t i = 2; i + 1 < n && clear; ++i) clear = !share_cell_face(cube_edges[apex], cube_edges[(apex + i) % n]);
    if (clear) return static_cast<int>(apex);
  }
  return -1;
}

}  // namespace

IndexedMesh marching_cubes_mesh(const LevelSurface& surface) {
  IndexedMesh mesh;
  mesh.positions.reserve(surface.crossings.size());
  for (std::size_t n = 0; n < surface.crossings.size(); ++n) {
    const int axis = static_cast<int>(surface.crossing_edges[n] & 3);
    Vec3 p = surface.crossings[n];
    const double side = surface.edge_sides[n];
    const double lower = std::floor(p[axis] / side + 1e-9) * side;
    p[axis] = std::clamp(p[axis], lower + kCrossingCornerGap * side, lower + (1 - kCrossingCornerGap) * side);
    mesh.positions.push_back(p);
  }
  for (std::size_t l = 0; l < surface.loop_count(); ++l) {
    const Index* loop = surface.loop_vertices.data() + surface.loop_offsets[l];
    const std::uint8_t* cube_edges = surface.loop_cube_edges.data() + surface.loop_offsets[l];
    const std::size_t n = surface.loop_offsets[l + 1] - surface.loop_offsets[l];
    const int apex = fan_apex(cube_edges, n);
    if (apex >= 0) {
      for (std::size_t i = 1; i + 1 < n; ++i) {
        mesh.add_triangle(loop[apex], loop[(apex + i) % n], loop[(apex + i + 1) % n]);
      }
      continue;
    }
    // The centroid of a loop touching at least three cell faces lies strictly inside the cell.
    Vec3 centroid = Vec3::Zero();
    for (std::size_t i = 0; i < n; ++i) centroid += mesh.positions[loop[i]];
    const Index centre = static_cast<Index>(mesh.positions.size());
    mesh.positions.push_back(centroid / static_cast<double>(n));
    for (std::size_t i = 0; i < n; ++i) mesh.add_triangle(centre, loop[i], loop[(i + 1) % n]);
  }
  return mesh;
}

}  // namespace meshlod::solid::detail
