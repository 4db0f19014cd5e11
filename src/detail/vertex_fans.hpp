#pragma once

#include <algorithm>
#include <span>
#include <utility>
#include <vector>

#include "meshlod/core/connectivity.hpp"
#include "detail/union_find.hpp"

namespace meshlod::detail {

/// Groups the corners of one vertex into fans: two corners are in the same fan when their faces share an edge at
/// the vertex that has exactly two faces (whatever their orientation), so the fans are what a manifold split must
/// separate. `corners` are the corners (= outgoing half-edges) at the vertex; afterwards `fans` holds one set per
/// fan over their positions in `corners`. `scratch` is reused between calls to avoid allocation per vertex.
inline void group_into_fans(const Connectivity& topology, std::span<const Index> corners,
                            std::vector<std::pair<Index, Index>>& scratch, UnionFind& fans) {
  scratch.clear();
  for (Index i = 0; i < corners.size(); ++i) {
    scratch.emplace_back(topology.edge(corners[i]), i);
    scratch.emplace_back(topology.edge(Connectivity::prev(corners[i])), i);
  }
  std::sort(scratch.begin(), scratch.end());
  fans.reset(corners.size());
  for (std::size_t k = 0; k + 1 < scratch.size(); ++k) {
    const Index e = scratch[k].first;
    if (e == scratch[k + 1].first && topology.edge_face_count(e) == 2) fans.unite(scratch[k].second, scratch[k + 1].second);
  }
}

}  // namespace meshlod::detail
