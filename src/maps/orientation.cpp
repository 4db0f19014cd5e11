#include "meshlod/maps/orientation.hpp"

#include <fmt/format.h>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/core/repair.hpp"

namespace meshlod::maps {

namespace {

// A face on an edge whose two faces traverse it in the same direction, or kInvalidIndex if there is none.
Index face_on_inconsistent_edge(const Connectivity& topology) {
  for (Index e = 0; e < topology.edge_count(); ++e) {
    if (topology.is_inconsistent_edge(e)) return Connectivity::face(topology.edge_halfedge(e));
  }
  return kInvalidIndex;
}

}  // namespace

std::size_t orient_for_hierarchy(IndexedMesh& mesh) {
  {
    const Connectivity topology(mesh);
    if (!topology.nonmanifold_edges().empty() || face_on_inconsistent_edge(topology) == kInvalidIndex) return 0;
  }
  const std::size_t flipped = orient_consistently(mesh);
  if (const Index f = face_on_inconsistent_edge(Connectivity(mesh)); f != kInvalidIndex) {
    throw TopologyError(fmt::format(
        "maps: the component of face {} is not orientable (a Moebius strip or Klein bottle): MAPS needs an "
        "orientable surface",
        f));
  }
  return flipped;
}

}  // namespace meshlod::maps
