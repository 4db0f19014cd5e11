#pragma once
// The interior vertices of a cluster: those whose whole fan of triangles lies in it, found as the used vertices on
// no edge without its twin. At a manifold vertex no other cluster of a cut holds one, so the build lists them first
// and extraction appends them without the shared-vertex lookup; a non-manifold vertex (two closed fans, each in its
// own cluster) is excluded by singular_vertices() in mt_extract.cpp (called from derive()).

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace meshlod::detail {

/// 256 bits, one per local vertex of a cluster.
using VertexMask = std::array<std::uint64_t, 4>;

/// The interior vertices of the triangles `corners` (3 local vertex ids per triangle). `edges` is scratch.
/// O(T log T).
inline VertexMask cluster_interior(const std::uint8_t* corners, std::size_t triangles, std::vector<std::uint16_t>& edges) {
  edges.clear();
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::uint8_t* c = corners + 3 * t;
    for (int k = 0; k < 3; ++k) edges.push_back(static_cast<std::uint16_t>(c[k] << 8 | c[(k + 1) % 3]));
  }
  std::sort(edges.begin(), edges.end());
  VertexMask used{}, border{};
  const auto set = [](VertexMask& m, unsigned v) { m[v >> 6] |= std::uint64_t{1} << (v & 63); };
  for (const std::uint16_t e : edges) {
    const unsigned a = e >> 8, b = e & 0xFFu;
    set(used, a);
    // An edge without its twin: both ends have triangles outside the cluster (or lie on the input's boundary).
    if (!std::binary_search(edges.begin(), edges.end(), static_cast<std::uint16_t>(b << 8 | a))) {
      set(border, a);
      set(border, b);
    }
  }
  for (int w = 0; w < 4; ++w) used[w] &= ~border[w];
  return used;
}

/// Whether local vertex v is in the mask.
inline bool has_vertex(const VertexMask& mask, unsigned v) { return (mask[v >> 6] >> (v & 63) & 1) != 0; }

}  // namespace meshlod::detail
