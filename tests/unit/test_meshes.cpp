#include "test_meshes.hpp"

namespace meshlod::test {

std::vector<KnownMesh> manifold_suite() {
  std::vector<KnownMesh> suite;
  suite.push_back({"icosphere3", generate::icosphere(3), 2, 0, 0, 1});
  suite.push_back({"torus", generate::torus(24, 12), 0, 1, 0, 1});
  suite.push_back({"three_holed_plate", generate::holed_plate(3), -4, 3, 0, 1});
  suite.push_back({"grid", generate::grid(8, 5), 1, -1, 1, 1});
  suite.push_back({"cube", generate::cube(3), 2, 0, 0, 1});
  suite.push_back({"trefoil", generate::trefoil(64, 12), 0, 1, 0, 1});
  return suite;
}

std::string fixture(const std::string& name) { return std::string(MESHLOD_TEST_DATA_DIR) + "/" + name; }

}  // namespace meshlod::test
