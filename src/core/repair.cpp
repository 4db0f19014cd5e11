#include "meshlod/core/repair.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <unordered_map>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/core/mesh_editing.hpp"
#include "meshlod/core/mesh_measures.hpp"
#include "detail/union_find.hpp"
#include "detail/vertex_fans.hpp"

namespace meshlod {
namespace {

struct CellHash {
  std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
    // Unsigned arithmetic: the products wrap by design (signed overflow would be undefined).
    return std::size_t(std::uint64_t(c[0]) * 73856093u) ^ std::size_t(std::uint64_t(c[1]) * 19349663u) ^
           std::size_t(std::uint64_t(c[2]) * 83492791u);
  }
};

}  // namespace

std::size_t weld_vertices(IndexedMesh& mesh, double tolerance) {
  if (!(tolerance >= 0.0)) throw InvalidInput("weld_vertices: tolerance must be non-negative");
  const std::size_t nv = mesh.vertex_count();
  std::vector<Index> representative(nv);
  // Cells of size `tolerance`: a vertex's match lies in its own cell or one of the 26 around it.
  const double cell = tolerance > 0 ? tolerance : 1.0;
  auto cell_of = [&](const Vec3& p) {
    if (tolerance == 0) {
      std::array<std::int64_t, 3> bits;
      for (int k = 0; k < 3; ++k) {
        const double x = p[k] == 0.0 ? 0.0 : p[k];  // +0 and -0 weld
        std::memcpy(&bits[k], &x, sizeof x);
      }
      return bits;
    }
    return std::array<std::int64_t, 3>{std::int64_t(std::floor(p.x() / cell)), std::int64_t(std::floor(p.y() / cell)),
                                       std::int64_t(std::floor(p.z() / cell))};
  };
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<Index>, CellHash> cells;
  cells.reserve(nv);
  const double tol2 = tolerance * tolerance;
  for (Index v = 0; v < nv; ++v) {
    const Vec3& p = mesh.positions[v];
    const auto c = cell_of(p);
    Index match = kInvalidIndex;
    const int reach = tolerance > 0 ? 1 : 0;
    for (int dx = -reach; dx <= reach; ++dx) {
      for (int dy = -reach; dy <= reach; ++dy) {
        for (int dz = -reach; dz <= reach; ++dz) {
          auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells.end()) continue;
          for (Index w : it->second) {
            if (w < match && (mesh.positions[w] - p).squaredNorm() <= tol2) match = w;
          }
        }
      }
    }
    if (match == kInvalidIndex) {
      representative[v] = v;
      cells[c].push_back(v);
    } else {
      representative[v] = match;
    }
  }
  std::vector<Index> new_index(nv);
  Index next = 0;
  for (Index v = 0; v < nv; ++v) new_index[v] = representative[v] == v ? next++ : new_index[representative[v]];
  remap_vertices(mesh, new_index, next);
  return nv - next;
}

std::size_t remove_degenerate_faces(IndexedMesh& mesh, double area_epsilon) {
  const std::size_t nf = mesh.face_count();
  std::vector<bool> keep(nf, true);
  std::size_t removed = 0;
  std::vector<Index> sorted;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto face = mesh.face(f);
    sorted.assign(face.begin(), face.end());
    std::sort(sorted.begin(), sorted.end());
    bool degenerate = std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end();
    if (!degenerate && area_epsilon > 0 && face.size() == 3) {
      degenerate = triangle_area(mesh.positions[face[0]], mesh.positions[face[1]], mesh.positions[face[2]]) <=
                   area_epsilon;
    }
    if (degenerate) {
      keep[f] = false;
      ++removed;
    }
  }
  if (removed) keep_faces(mesh, keep);
  return removed;
}

std::size_t remove_duplicate_faces(IndexedMesh& mesh) {
  const std::size_t nf = mesh.face_count();
  // Sort faces by their sorted vertex lists; equal neighbours after the sort are duplicates. The sorted lists live
  // in one flat copy of the corners, laid out like the faces themselves (no allocation per face).
  std::vector<Index> sorted = mesh.indices;
  const auto key = [&](std::size_t f) {
    const auto face = mesh.face(f);
    return std::span<Index>(sorted).subspan(static_cast<std::size_t>(face.data() - mesh.indices.data()), face.size());
  };
  for (std::size_t f = 0; f < nf; ++f) std::ranges::sort(key(f));
  const auto same = [&](Index a, Index b) { return std::ranges::equal(key(a), key(b)); };
  std::vector<Index> order(nf);
  for (Index f = 0; f < nf; ++f) order[f] = f;
  std::sort(order.begin(), order.end(), [&](Index a, Index b) {
    const auto ka = key(a), kb = key(b);
    if (ka.size() != kb.size()) return ka.size() < kb.size();
    const auto [ia, ib] = std::ranges::mismatch(ka, kb);
    return ia != ka.end() ? *ia < *ib : a < b;
  });
  std::vector<bool> keep(nf, true);
  std::size_t removed = 0;
  for (std::size_t i = 1; i < nf; ++i) {
    if (same(order[i], order[i - 1])) {
      keep[order[i]] = false;
      ++removed;
    }
  }
  if (removed) keep_faces(mesh, keep);
  return removed;
}

namespace {

void flip_triangle(IndexedMesh& mesh, std::size_t f) {
  std::swap(mesh.indices[3 * f + 1], mesh.indices[3 * f + 2]);
  if (!mesh.corner_normals.empty()) std::swap(mesh.corner_normals.indices[3 * f + 1], mesh.corner_normals.indices[3 * f + 2]);
  if (!mesh.corner_uvs.empty()) std::swap(mesh.corner_uvs.indices[3 * f + 1], mesh.corner_uvs.indices[3 * f + 2]);
}

}  // namespace

std::size_t orient_consistently(IndexedMesh& mesh) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("orient_consistently needs a triangle mesh");
  const Connectivity topology(mesh);
  const std::size_t nf = mesh.face_count();
  const auto components = topology.face_components();
  // flip[f]: whether face f is reversed relative to the input. Breadth-first over two-face edges: a neighbour
  // that traverses the shared edge in the same direction as f (after f's flip) must be flipped.
  std::vector<char> flip(nf, 0), visited(nf, 0);
  std::vector<char> component_closed(components.count, 1);
  std::deque<Index> queue;
  for (Index seed = 0; seed < nf; ++seed) {
    if (visited[seed]) continue;
    visited[seed] = 1;
    queue.push_back(seed);
    while (!queue.empty()) {
      const Index f = queue.front();
      queue.pop_front();
      for (Index h = 3 * f; h < 3 * f + 3; ++h) {
        const Index e = topology.edge(h);
        if (topology.edge_face_count(e) != 2) {
          component_closed[components.face_component[f]] = 0;
          continue;
        }
        const auto pair = topology.edge_halfedges(e);
        const Index g = pair[0] == h ? pair[1] : pair[0];
        const Index other = Connectivity::face(g);
        if (visited[other]) continue;
        const bool same_direction = topology.source(g) == topology.source(h);
        visited[other] = 1;
        flip[other] = static_cast<char>(flip[f] ^ (same_direction ? 1 : 0));
        queue.push_back(other);
      }
    }
  }
  for (std::size_t f = 0; f < nf; ++f) {
    if (flip[f]) flip_triangle(mesh, f);
  }
  // Closed components turn outward: a negative enclosed volume means every face points in.
  std::vector<double> volume(components.count, 0.0);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto [a, b, c] = mesh.triangle(f);
    volume[components.face_component[f]] +=
        signed_tetrahedron_volume(mesh.positions[a], mesh.positions[b], mesh.positions[c]);
  }
  std::size_t flipped = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const Index comp = components.face_component[f];
    if (component_closed[comp] && volume[comp] < 0) {
      flip_triangle(mesh, f);
      flip[f] ^= 1;
    }
    flipped += flip[f] ? 1 : 0;
  }
  return flipped;
}

std::size_t split_nonmanifold(IndexedMesh& mesh) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("split_nonmanifold needs a triangle mesh");
  const Connectivity topology(mesh);
  const std::size_t nv = mesh.vertex_count();
  // Corners grouped by vertex, then joined into fans through two-face edges at that vertex.
  std::vector<std::vector<Index>> corners_of(nv);
  for (Index c = 0; c < mesh.indices.size(); ++c) corners_of[mesh.indices[c]].push_back(c);
  std::vector<Index> copy_of;  // for each added vertex, the vertex it duplicates
  detail::UnionFind fans;
  std::vector<std::pair<Index, Index>> edge_corner;
  for (Index v = 0; v < nv; ++v) {
    const auto& corners = corners_of[v];
    if (topology.fan_count(v) <= 1 && topology.is_manifold_vertex(v)) continue;
    detail::group_into_fans(topology, corners, edge_corner, fans);
    // The fan of the first corner keeps v; every other fan gets a copy.
    std::vector<Index> fan_vertex(corners.size(), kInvalidIndex);
    const Index first_root = fans.find(0);
    for (Index i = 0; i < corners.size(); ++i) {
      const Index root = fans.find(i);
      if (root == first_root) continue;
      if (fan_vertex[root] == kInvalidIndex) {
        fan_vertex[root] = static_cast<Index>(nv + copy_of.size());
        copy_of.push_back(v);
      }
      mesh.indices[corners[i]] = fan_vertex[root];
    }
  }
  // A non-manifold edge whose faces stayed joined around both endpoints through other faces: give every face past
  // the second fresh copies of the edge's endpoints.
  {
    IndexedMesh split_view;
    split_view.positions.resize(nv + copy_of.size());
    split_view.indices = mesh.indices;
    const Connectivity after(split_view);
    for (Index e : after.nonmanifold_edges()) {
      const auto halfedges = after.edge_halfedges(e);
      for (std::size_t k = 2; k < halfedges.size(); ++k) {
        for (Index c : {halfedges[k], Connectivity::next(halfedges[k])}) {
          const Index v = mesh.indices[c];
          copy_of.push_back(v < nv ? v : copy_of[v - nv]);
          mesh.indices[c] = static_cast<Index>(nv + copy_of.size() - 1);
        }
      }
    }
  }
  auto duplicate = [&](auto& values) {
    if (values.empty()) return;
    values.reserve(nv + copy_of.size());
    for (Index v : copy_of) values.push_back(values[v]);
  };
  duplicate(mesh.positions);
  duplicate(mesh.normals);
  duplicate(mesh.colors);
  duplicate(mesh.uvs);
  for (NamedChannel& channel : mesh.channels) duplicate(channel.values);
  return copy_of.size();
}

RepairReport repair(IndexedMesh& mesh, const RepairSettings& settings) {
  check_consistent(mesh);
  triangulate(mesh);
  RepairReport report;
  if (settings.weld_tolerance >= 0) report.welded_vertices = weld_vertices(mesh, settings.weld_tolerance);
  if (settings.remove_degenerate) report.degenerate_faces = remove_degenerate_faces(mesh);
  if (settings.remove_duplicates) report.duplicate_faces = remove_duplicate_faces(mesh);
  if (settings.make_manifold) {
    // Detaching faces from a non-manifold edge can leave a bow-tie at their third vertex: split until stable.
    for (int pass = 0; pass < 4; ++pass) {
      const std::size_t added = split_nonmanifold(mesh);
      report.split_vertices += added;
      if (added == 0) break;
    }
  }
  if (settings.orient) report.flipped_faces = orient_consistently(mesh);
  if (settings.remove_unreferenced) {
    const std::size_t before = mesh.vertex_count();
    compact_vertices(mesh);
    report.unreferenced_vertices = before - mesh.vertex_count();
  }
  return report;
}

}  // namespace meshlod
