#pragma once
// Greedy region growing over a weighted graph: the partitioner of the multi-triangulation, used both for triangles
// into clusters and for clusters into groups (docs/DESIGN.md says why not METIS).
//
//     while some node is unassigned:
//         seed = the leftover frontier node of the last region with the fewest unassigned neighbours
//                (fills corners first, so few fragments are left), else the first unassigned node
//         grow: add the frontier node most strongly connected to the region (ties: nearest its centroid)
//               until max_nodes, or the frontier is empty, or `admit` refuses every candidate

#include <cstddef>
#include <limits>
#include <vector>

#include "meshlod/core/types.hpp"

namespace meshlod::detail {

/// A graph in CSR form with a point per node.
struct RegionGraph {
  std::vector<Index> offset;  ///< per node + 1
  std::vector<Index> neighbour;
  std::vector<float> weight;  ///< per arc: connection strength, > 0
  std::vector<Vec3> point;    ///< per node
  [[nodiscard]] std::size_t size() const { return point.size(); }
};

/// Assigns every node a region id (0, 1, ... in creation order); returns the ids and sets `regions`.
/// `admit(node)` may refuse a node for the current region (e.g. a vertex budget) and is told when one starts
/// (`admit.start()`); a refused node is left for later regions. O(N · frontier).
template <typename Admit>
std::vector<Index> grow_regions(const RegionGraph& g, std::size_t max_nodes, Admit& admit, std::size_t& regions) {
  const std::size_t n = g.size();
  std::vector<Index> region(n, kInvalidIndex);
  std::vector<Index> in_frontier(n, kInvalidIndex);  // the region whose frontier holds the node
  std::vector<float> connection(n, 0.0f);
  std::vector<Index> frontier;
  std::size_t scan = 0;
  Index seed = kInvalidIndex;
  regions = 0;
  while (true) {
    if (seed == kInvalidIndex) {
      while (scan < n && region[scan] != kInvalidIndex) ++scan;
      if (scan == n) break;
      seed = static_cast<Index>(scan);
    }
    const auto r = static_cast<Index>(regions++);
    admit.start();
    frontier.clear();
    Vec3 sum = Vec3::Zero();
    std::size_t members = 0;
    const auto add = [&](Index v) {
      region[v] = r;
      sum += g.point[v];
      ++members;
      for (Index k = g.offset[v]; k < g.offset[v + 1]; ++k) {
        const Index w = g.neighbour[k];
        if (region[w] != kInvalidIndex) continue;
        if (in_frontier[w] != r) {
          in_frontier[w] = r;
          connection[w] = 0.0f;
          frontier.push_back(w);
        }
        connection[w] += g.weight[k];
      }
    };
    (void)admit(seed);  // a region always takes its seed
    add(seed);
    while (members < max_nodes) {
      const Vec3 centre = sum / static_cast<double>(members);
      std::size_t best = frontier.size();
      float best_connection = 0.0f;
      double best_distance = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < frontier.size();) {
        const Index w = frontier[k];
        if (region[w] != kInvalidIndex) {  // taken meanwhile: drop it
          frontier[k] = frontier.back();
          frontier.pop_back();
          continue;
        }
        const double d = (g.point[w] - centre).squaredNorm();
        if (connection[w] > best_connection || (connection[w] == best_connection && d < best_distance)) {
          best = k;
          best_connection = connection[w];
          best_distance = d;
        }
        ++k;
      }
      if (best == frontier.size()) break;
      const Index w = frontier[best];
      frontier[best] = frontier.back();
      frontier.pop_back();
      if (!admit(w)) continue;
      add(w);
    }
    // Next seed: the leftover frontier node with the fewest unassigned neighbours.
    seed = kInvalidIndex;
    std::size_t fewest = std::numeric_limits<std::size_t>::max();
    for (const Index w : frontier) {
      if (region[w] != kInvalidIndex) continue;
      std::size_t free = 0;
      for (Index k = g.offset[w]; k < g.offset[w + 1]; ++k) free += region[g.neighbour[k]] == kInvalidIndex;
      if (free < fewest) {
        fewest = free;
        seed = w;
      }
    }
  }
  return region;
}

}  // namespace meshlod::detail
