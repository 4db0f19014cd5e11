#pragma once
// Faces compared as sets, the way the multiresolution tests check that two meshes are the same triangulation.

#include <algorithm>
#include <array>
#include <set>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod::test {

using Tri = std::array<Index, 3>;

/// A triangle up to cyclic rotation (same orientation).
inline Tri canonical(Tri t) {
  while (t[0] != std::min({t[0], t[1], t[2]})) t = {t[1], t[2], t[0]};
  return t;
}

/// The triangles of `m` up to rotation, with their vertex ids mapped through `vmap` when given.
inline std::multiset<Tri> face_set(const IndexedMesh& m, const std::vector<Index>* vmap = nullptr) {
  std::multiset<Tri> out;
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    Tri t = m.triangle(f);
    if (vmap) t = {(*vmap)[t[0]], (*vmap)[t[1]], (*vmap)[t[2]]};
    out.insert(canonical(t));
  }
  return out;
}

}  // namespace meshlod::test
