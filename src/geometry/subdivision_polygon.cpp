// Catmull–Clark and Doo–Sabin subdivision of polygon meshes.
//
// Both work on corners: corner c of face f runs to the next corner of f, which names the half-edge c → next(c).
// The edges come from a counting sort of the corners by their smaller endpoint (as Connectivity does for
// triangles), so a level costs linear passes and short sorts, no hashing.
//
//   Catmull–Clark, face (v0 .. v_{n-1}):   quad i = (v_i, E(v_i v_{i+1}), F, E(v_{i-1} v_i))
//   Doo–Sabin:  F-face per face (its corner points), E-face per interior edge, V-face per interior vertex
//
//         f                    E-face of edge a→b (in f) / b→a (in g):
//     P(f,a) P(f,b)              (P(g,a), P(g,b), P(f,b), P(f,a))   counter-clockwise seen from outside
//     a ------> b
//     P(g,a) P(g,b)
//         g
#include <algorithm>
#include <cmath>
#include <numbers>

#include "meshlod/core/error.hpp"
#include "meshlod/geometry/curvature.hpp"
#include "meshlod/geometry/normals.hpp"
#include "subdivision_schemes.hpp"

namespace meshlod::geometry::detail {
namespace {

constexpr double kPi = std::numbers::pi;

/// The edges of a polygon mesh.
struct PolygonEdges {
  std::vector<Index> corner_face;    ///< face of every corner
  std::vector<Index> corner_next;    ///< the next corner in the same face
  std::vector<Index> corner_prev;
  std::vector<Index> corner_edge;    ///< edge of the half-edge corner → corner_next
  std::vector<Index> corner_twin;    ///< the corner of the other face running the same edge backwards, or invalid
  std::vector<Index> edge_vertices;  ///< 2 per edge (the first half-edge's source and target)
  std::vector<Index> edge_faces;     ///< faces per edge
};

PolygonEdges build_edges(const IndexedMesh& mesh) {
  PolygonEdges pe;
  const std::size_t nc = mesh.indices.size(), nf = mesh.face_count(), nv = mesh.vertex_count();
  pe.corner_face.resize(nc);
  pe.corner_next.resize(nc);
  pe.corner_prev.resize(nc);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto begin = static_cast<Index>(mesh.face_begin(f)), n = static_cast<Index>(mesh.face_size(f));
    for (Index k = 0; k < n; ++k) {
      pe.corner_face[begin + k] = static_cast<Index>(f);
      pe.corner_next[begin + k] = begin + (k + 1) % n;
      pe.corner_prev[begin + k] = begin + (k + n - 1) % n;
    }
  }
  const auto& idx = mesh.indices;
  auto lo = [&](Index c) { return std::min(idx[c], idx[pe.corner_next[c]]); };
  auto hi = [&](Index c) { return std::max(idx[c], idx[pe.corner_next[c]]); };
  std::vector<Index> offsets(nv + 1, 0), order(nc);
  for (Index c = 0; c < nc; ++c) ++offsets[lo(c) + 1];
  for (std::size_t v = 0; v < nv; ++v) offsets[v + 1] += offsets[v];
  {
    std::vector<Index> cursor(offsets.begin(), offsets.end() - 1);
    for (Index c = 0; c < nc; ++c) order[cursor[lo(c)]++] = c;
  }
  pe.corner_edge.resize(nc);
  pe.corner_twin.assign(nc, kInvalidIndex);
  pe.edge_vertices.reserve(nc);
  pe.edge_faces.reserve(nc / 2 + 1);
  for (std::size_t v = 0; v < nv; ++v) {
    auto first = order.begin() + offsets[v], last = order.begin() + offsets[v + 1];
    std::sort(first, last, [&](Index a, Index b) { return hi(a) != hi(b) ? hi(a) < hi(b) : a < b; });
    for (auto run = first; run != last;) {
      auto run_end = run + 1;
      while (run_end != last && hi(*run_end) == hi(*run)) ++run_end;
      const auto e = static_cast<Index>(pe.edge_faces.size());
      for (auto it = run; it != run_end; ++it) pe.corner_edge[*it] = e;
      pe.edge_vertices.push_back(idx[*run]);
      pe.edge_vertices.push_back(idx[pe.corner_next[*run]]);
      pe.edge_faces.push_back(static_cast<Index>(run_end - run));
      if (run_end - run == 2 && idx[run[0]] != idx[run[1]]) {
        pe.corner_twin[run[0]] = run[1];
        pe.corner_twin[run[1]] = run[0];
      }
      run = run_end;
    }
  }
  return pe;
}

/// Marks the input edges that are creases (given pairs or by dihedral angle), for Catmull–Clark.
std::vector<std::uint8_t> initial_creases(const IndexedMesh& mesh, const PolygonEdges& pe, const CreaseSet& creases,
                                          double crease_angle_degrees, SubdivisionResult& result) {
  const std::size_t ne = pe.edge_faces.size();
  std::vector<std::uint8_t> sharp(ne, 0);
  std::vector<Vec3> normals;
  if (crease_angle_degrees < 180) normals = face_normals(mesh);
  const double cos_threshold = std::cos(crease_angle_degrees * kPi / 180);
  std::size_t found = 0;
  for (Index c = 0; c < pe.corner_edge.size(); ++c) {
    const Index e = pe.corner_edge[c], t = pe.corner_twin[c];
    if (t == kInvalidIndex || t < c) continue;  // visit every paired edge once
    bool is_crease = false;
    if (!creases.pairs.empty() && creases.contains(pe.edge_vertices[2 * e], pe.edge_vertices[2 * e + 1])) {
      is_crease = true;
      ++found;
    }
    if (!normals.empty() && normals[pe.corner_face[c]].dot(normals[pe.corner_face[t]]) < cos_threshold) {
      is_crease = true;
    }
    sharp[e] = is_crease;
    result.crease_edges += is_crease;
  }
  result.ignored_creases = creases.pairs.size() - std::min(found, creases.pairs.size());
  return sharp;
}

}  // namespace

void catmull_clark_subdivide(IndexedMesh& mesh, const SubdivisionSettings& settings, SubdivisionResult& result) {
  // Creases are carried from level to level as per-edge flags: the two children of an edge inherit its flag.
  std::vector<std::uint8_t> sharp;
  const CreaseSet creases = make_crease_set(mesh, settings);
  if (settings.iterations == 0) return;
  PolygonEdges pe = build_edges(mesh);
  sharp = initial_creases(mesh, pe, creases, settings.crease_angle_degrees, result);
  for (int iteration = 0; iteration < settings.iterations; ++iteration) {
    const std::vector<Vec3>& p = mesh.positions;
    const std::size_t nv = p.size(), nf = mesh.face_count(), ne = pe.edge_faces.size(), nc = mesh.indices.size();
    auto is_sharp = [&](Index e) { return pe.edge_faces[e] != 2 || sharp[e]; };

    std::vector<Vec3> positions(nv + nf + ne);
    Vec3* face_point = positions.data() + nv;
    Vec3* edge_point = face_point + nf;
    for (std::size_t f = 0; f < nf; ++f) {
      Vec3 sum = Vec3::Zero();
      for (Index v : mesh.face(f)) sum += p[v];
      face_point[f] = sum / static_cast<double>(mesh.face_size(f));
    }
    std::vector<Vec3> edge_face_sum(ne, Vec3::Zero());
    for (Index c = 0; c < nc; ++c) edge_face_sum[pe.corner_edge[c]] += face_point[pe.corner_face[c]];
    std::vector<Vec3> face_sum(nv, Vec3::Zero()), mid_sum(nv, Vec3::Zero()), sharp_sum(nv, Vec3::Zero());
    std::vector<Index> faces_at(nv, 0), edges_at(nv, 0), sharp_at(nv, 0);
    for (Index c = 0; c < nc; ++c) {
      face_sum[mesh.indices[c]] += face_point[pe.corner_face[c]];
      ++faces_at[mesh.indices[c]];
    }
    for (Index e = 0; e < ne; ++e) {
      const Index a = pe.edge_vertices[2 * e], b = pe.edge_vertices[2 * e + 1];
      const Vec3 mid = 0.5 * (p[a] + p[b]);
      mid_sum[a] += mid, mid_sum[b] += mid;
      ++edges_at[a], ++edges_at[b];
      const bool s = is_sharp(e);
      edge_point[e] = s ? mid : Vec3(0.25 * (p[a] + p[b] + edge_face_sum[e]));
      if (s) {
        sharp_sum[a] += p[b], sharp_sum[b] += p[a];
        ++sharp_at[a], ++sharp_at[b];
      }
    }
    for (std::size_t v = 0; v < nv; ++v) {
      const double n = edges_at[v];
      if (sharp_at[v] == 2) {
        positions[v] = 0.75 * p[v] + 0.125 * sharp_sum[v];
      } else if (sharp_at[v] > 2 || n == 0 || faces_at[v] == 0) {
        positions[v] = p[v];
      } else {
        const Vec3 q = face_sum[v] / static_cast<double>(faces_at[v]), r = mid_sum[v] / n;
        positions[v] = (q + 2 * r + (n - 3) * p[v]) / n;
      }
    }
    // One quad per corner.
    std::vector<Index> indices(4 * nc), offsets(nc + 1);
    std::vector<std::int32_t> materials;
    if (!mesh.face_materials.empty()) materials.resize(nc);
    // New vertices: old ones [0, nv), face points [nv, nv + nf), edge points [nv + nf, nv + nf + ne).
    const auto fbase = static_cast<Index>(nv), ebase = static_cast<Index>(nv + nf);
    for (Index c = 0; c < nc; ++c) {
      const Index f = pe.corner_face[c];
      Index* q = &indices[4 * std::size_t{c}];
      q[0] = mesh.indices[c];
      q[1] = ebase + pe.corner_edge[c];
      q[2] = fbase + f;
      q[3] = ebase + pe.corner_edge[pe.corner_prev[c]];
      offsets[c] = 4 * c;
      if (!materials.empty()) materials[c] = mesh.face_materials[f];
    }
    offsets[nc] = static_cast<Index>(4 * nc);
    // The children of edge e are (a, E_e) and (E_e, b): they inherit e's flag. The next level's edges are numbered
    // by build_edges(), so the flags are found again by their endpoint pairs.
    std::vector<std::array<Index, 2>> child_creases;
    for (Index e = 0; e < ne; ++e) {
      if (!sharp[e]) continue;
      for (const Index end : {pe.edge_vertices[2 * e], pe.edge_vertices[2 * e + 1]}) {
        child_creases.push_back({std::min(end, ebase + e), std::max(end, ebase + e)});
      }
    }
    mesh.positions = std::move(positions);
    mesh.indices = std::move(indices);
    mesh.face_offsets = std::move(offsets);
    if (!materials.empty()) mesh.face_materials = std::move(materials);
    if (iteration + 1 == settings.iterations) break;
    pe = build_edges(mesh);
    sharp.assign(pe.edge_faces.size(), 0);
    if (child_creases.empty()) continue;
    CreaseSet next_set{std::move(child_creases)};
    std::sort(next_set.pairs.begin(), next_set.pairs.end());
    for (Index e = 0; e < pe.edge_faces.size(); ++e) {
      sharp[e] = next_set.contains(pe.edge_vertices[2 * e], pe.edge_vertices[2 * e + 1]);
    }
  }
}

void doo_sabin_subdivide(IndexedMesh& mesh, int iterations) {
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const PolygonEdges pe = build_edges(mesh);
    const std::vector<Vec3>& p = mesh.positions;
    const std::size_t nf = mesh.face_count(), nc = mesh.indices.size();
    // One new point per corner: Σ α_k p_{i+k} over the face.
    std::vector<Vec3> positions(nc);
    std::vector<double> alpha;
    for (std::size_t f = 0; f < nf; ++f) {
      const std::size_t begin = mesh.face_begin(f), n = mesh.face_size(f);
      alpha.resize(n);
      for (std::size_t k = 0; k < n; ++k) {
        const double dn = static_cast<double>(n);
        alpha[k] = k == 0 ? (dn + 5) / (4 * dn)
                          : (3 + 2 * std::cos(2 * kPi * static_cast<double>(k) / dn)) / (4 * dn);
      }
      for (std::size_t i = 0; i < n; ++i) {
        Vec3 sum = Vec3::Zero();
        for (std::size_t k = 0; k < n; ++k) sum += alpha[k] * p[mesh.indices[begin + (i + k) % n]];
        positions[begin + i] = sum;
      }
    }
    std::vector<Index> indices, offsets{0};
    indices.reserve(4 * nc);
    std::vector<std::int32_t> materials;
    auto close_face = [&]() { offsets.push_back(static_cast<Index>(indices.size())); };
    // F-faces: the corner points of each face, in its order.
    for (std::size_t f = 0; f < nf; ++f) {
      for (std::size_t c = mesh.face_begin(f); c < mesh.face_begin(f) + mesh.face_size(f); ++c) {
        indices.push_back(static_cast<Index>(c));
      }
      close_face();
      if (!mesh.face_materials.empty()) materials.push_back(mesh.face_materials[f]);
    }
    // E-faces: one quad per paired edge.
    for (Index c = 0; c < nc; ++c) {
      const Index t = pe.corner_twin[c];
      if (t == kInvalidIndex || t < c) continue;
      indices.insert(indices.end(), {pe.corner_next[t], t, pe.corner_next[c], c});
      close_face();
    }
    // V-faces: the corners around each interior vertex, counter-clockwise (across the edge entering the corner).
    std::vector<bool> visited(nc, false);
    std::vector<Index> fan;
    for (Index c = 0; c < nc; ++c) {
      if (visited[c]) continue;
      fan.clear();
      Index x = c;
      bool closed = false;
      while (true) {
        visited[x] = true;
        fan.push_back(x);
        const Index t = pe.corner_twin[pe.corner_prev[x]];
        if (t == kInvalidIndex) break;
        if (t == c) {
          closed = true;
          break;
        }
        if (visited[t]) break;
        x = t;
      }
      if (!closed || fan.size() < 3) continue;
      indices.insert(indices.end(), fan.begin(), fan.end());
      close_face();
    }
    mesh.positions = std::move(positions);
    mesh.indices = std::move(indices);
    mesh.face_offsets = std::move(offsets);
    if (!mesh.face_materials.empty()) {
      // Only the F-faces descend from a face; E- and V-faces take the material of no face (-1 is not allowed), so
      // give them the first material.
      materials.resize(mesh.face_count(), materials.empty() ? 0 : materials.front());
      mesh.face_materials = std::move(materials);
    }
  }
}

}  // namespace meshlod::geometry::detail
