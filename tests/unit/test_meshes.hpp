#pragma once

#include <string>
#include <vector>

#include "meshlod/core/generators.hpp"

namespace meshlod::test {

/// A generated mesh with the topology it is known to have.
struct KnownMesh {
  std::string name;
  IndexedMesh mesh;
  int euler_characteristic;
  int genus;            ///< -1 when the mesh is not closed
  int boundary_loops;
  int components;
};

/// Manifold meshes of known topology: spheres, tori, the 3-holed plate, an open grid, a cube, the demo knot.
std::vector<KnownMesh> manifold_suite();

/// Path of a small committed fixture under tests/data.
std::string fixture(const std::string& name);

}  // namespace meshlod::test
