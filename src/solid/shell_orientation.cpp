#include "solid/detail/shell_orientation.hpp"

#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/repair.hpp"
#include "solid/detail/winding_number.hpp"

namespace meshlod::solid::detail {
namespace {

bool same_winding(const std::array<Index, 3>& a, const std::array<Index, 3>& b) {
  for (int r = 0; r < 3; ++r) {
    if (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3]) return true;
  }
  return false;
}

}  // namespace

std::size_t orient_shells(IndexedMesh& mesh) {
  const std::vector<Index> input = mesh.indices;
  orient_consistently(mesh);
  const Connectivity connectivity(mesh);
  const Connectivity::Components components = connectivity.face_components();
  if (components.count > 1) {
    std::vector<std::vector<Index>> faces(components.count);
    std::vector<BoundingBox> boxes(components.count);
    std::vector<Index> largest(components.count, kInvalidIndex);
    std::vector<double> largest_area(components.count, -1.0);
    for (std::size_t f = 0; f < mesh.face_count(); ++f) {
      const Index c = components.face_component[f];
      faces[c].push_back(static_cast<Index>(f));
      const auto [a, b, d] = mesh.triangle(f);
      for (const Index v : {a, b, d}) boxes[c].add(mesh.positions[v]);
      const double area = (mesh.positions[b] - mesh.positions[a]).cross(mesh.positions[d] - mesh.positions[a]).norm();
      if (area > largest_area[c]) largest_area[c] = area, largest[c] = static_cast<Index>(f);
    }
    // The depth of each shell: how many other shells hold the centroid of its largest face (a point on the shell
    // itself, off every other one unless two shells touch there). All are outward now, so inside means +1.
    std::vector<bool> is_cavity(components.count, false);
    for (Index c = 0; c < components.count; ++c) {
      const auto [a, b, d] = mesh.triangle(largest[c]);
      const Vec3 p = (mesh.positions[a] + mesh.positions[b] + mesh.positions[d]) / 3.0;
      std::size_t depth = 0;
      for (Index o = 0; o < components.count; ++o) {
        if (o == c || (p.array() < boxes[o].min.array()).any() || (p.array() > boxes[o].max.array()).any()) continue;
        if (std::abs(winding_number(mesh, faces[o], p)) > 0.5) ++depth;
      }
      is_cavity[c] = depth % 2 == 1;
    }
    for (std::size_t f = 0; f < mesh.face_count(); ++f) {
      if (is_cavity[components.face_component[f]]) std::swap(mesh.indices[3 * f + 1], mesh.indices[3 * f + 2]);
    }
  }
  std::size_t changed = 0;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    changed += !same_winding({input[3 * f], input[3 * f + 1], input[3 * f + 2]}, mesh.triangle(f));
  }
  return changed;
}

}  // namespace meshlod::solid::detail
