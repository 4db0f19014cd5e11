#pragma once

// Independent checks of a simplified mesh: topology counted from scratch (no Connectivity, no simplifier code),
// degeneracy, and orientation against the input.

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod::test {

struct Topology {
  long long vertices = 0;  // referenced
  long long edges = 0;
  long long faces = 0;
  long long nonmanifold_edges = 0;   // three or more faces
  long long inconsistent_edges = 0;  // two faces, same direction
  long long boundary_edges = 0;
  long long boundary_loops = 0;      // components of the boundary-edge graph
  long long components = 0;          // faces joined through edges
  long long degenerate_faces = 0;    // repeated vertex or area ≤ 1e-12 · diagonal²
  long long duplicate_faces = 0;     // same vertex set as another face
  [[nodiscard]] long long euler() const { return vertices - edges + faces; }
};

inline Index find_root(std::vector<Index>& parent, Index x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

inline Topology topology(const IndexedMesh& m) {
  Topology t;
  const std::size_t nv = m.vertex_count(), nf = m.face_count();
  t.faces = static_cast<long long>(nf);
  std::vector<bool> used(nv, false);
  struct EdgeUse {
    int forward = 0, backward = 0;
    Index first_face = kInvalidIndex;
  };
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  std::vector<Index> face_parent(nf);
  std::iota(face_parent.begin(), face_parent.end(), Index{0});
  std::unordered_map<std::uint64_t, int> face_sets;
  const double diag = m.bounding_box().diagonal();
  for (std::size_t f = 0; f < nf; ++f) {
    const auto tri = m.triangle(f);
    for (int k = 0; k < 3; ++k) {
      used[tri[k]] = true;
      const Index a = tri[k], b = tri[(k + 1) % 3];
      const std::uint64_t key = (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
      EdgeUse& e = edges[key];
      (a < b ? e.forward : e.backward)++;
      if (e.first_face == kInvalidIndex) {
        e.first_face = static_cast<Index>(f);
      } else {
        face_parent[find_root(face_parent, static_cast<Index>(f))] = find_root(face_parent, e.first_face);
      }
    }
    const Vec3 n = (m.positions[tri[1]] - m.positions[tri[0]]).cross(m.positions[tri[2]] - m.positions[tri[0]]);
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] || 0.5 * n.norm() <= 1e-12 * diag * diag) {
      ++t.degenerate_faces;
    }
    std::array<Index, 3> s = tri;
    std::sort(s.begin(), s.end());
    const std::uint64_t fkey = (std::uint64_t{s[0]} * 2654435761u) ^ (std::uint64_t{s[1]} << 21) ^
                               (std::uint64_t{s[2]} << 42);
    if (face_sets[fkey]++ > 0) ++t.duplicate_faces;
  }
  t.vertices = std::count(used.begin(), used.end(), true);
  t.edges = static_cast<long long>(edges.size());
  std::vector<Index> parent(nv);
  std::iota(parent.begin(), parent.end(), Index{0});
  std::vector<bool> on_boundary(nv, false);
  for (const auto& [key, e] : edges) {
    const int n = e.forward + e.backward;
    if (n >= 3) ++t.nonmanifold_edges;
    if (n == 2 && (e.forward == 2 || e.backward == 2)) ++t.inconsistent_edges;
    if (n == 1) {
      ++t.boundary_edges;
      const Index a = static_cast<Index>(key >> 32), b = static_cast<Index>(key & 0xffffffffu);
      on_boundary[a] = on_boundary[b] = true;
      parent[find_root(parent, a)] = find_root(parent, b);
    }
  }
  for (Index v = 0; v < nv; ++v) {
    if (on_boundary[v] && find_root(parent, v) == v) ++t.boundary_loops;
  }
  for (Index f = 0; f < nf; ++f) {
    if (find_root(face_parent, f) == f) ++t.components;
  }
  return t;
}

/// Unit area-weighted vertex normals of a triangle mesh.
inline std::vector<Vec3> vertex_normals(const IndexedMesh& m) {
  std::vector<Vec3> n(m.vertex_count(), Vec3::Zero());
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    const auto t = m.triangle(f);
    const Vec3 fn = (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
    for (const Index v : t) n[v] += fn;
  }
  for (Vec3& v : n) {
    if (v.norm() > 0) v.normalize();
  }
  return n;
}

/// Output faces whose normal has a non-positive dot product with the sum of the input's vertex normals at the
/// input vertices its corners came from (vertex_origin).
inline long long flipped_faces(const IndexedMesh& input, const IndexedMesh& output,
                               const std::vector<Index>& vertex_origin) {
  const std::vector<Vec3> in_normal = vertex_normals(input);
  long long flipped = 0;
  for (std::size_t f = 0; f < output.face_count(); ++f) {
    const auto t = output.triangle(f);
    const Vec3 n =
        (output.positions[t[1]] - output.positions[t[0]]).cross(output.positions[t[2]] - output.positions[t[0]]);
    const Vec3 ref = in_normal[vertex_origin[t[0]]] + in_normal[vertex_origin[t[1]]] + in_normal[vertex_origin[t[2]]];
    if (n.dot(ref) <= 0) ++flipped;
  }
  return flipped;
}

}  // namespace meshlod::test
