// Builds the half-edge structure with counting sorts only (no hashing), so construction is linear in the mesh size
// and its memory access mostly sequential.
#include "meshlod/core/connectivity.hpp"

#include <algorithm>
#include <numeric>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "detail/union_find.hpp"
#include "detail/vertex_fans.hpp"

namespace meshlod {
namespace {

/// Compressed rows: for each key in [0, key_count), the items whose key_of(item) is that key, in item order.
template <typename KeyOf>
void bucket_by_key(std::size_t key_count, std::size_t item_count, KeyOf key_of, std::vector<Index>& offsets,
                   std::vector<Index>& items) {
  offsets.assign(key_count + 1, 0);
  for (std::size_t i = 0; i < item_count; ++i) ++offsets[key_of(i) + 1];
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  items.resize(item_count);
  std::vector<Index> cursor(offsets.begin(), offsets.end() - 1);
  for (std::size_t i = 0; i < item_count; ++i) items[cursor[key_of(i)]++] = static_cast<Index>(i);
}

}  // namespace

Connectivity::Connectivity(const IndexedMesh& mesh) : corners_(mesh.indices) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("Connectivity needs a triangle mesh (call triangulate first)");
  if (corners_.size() % 3 != 0) throw InvalidInput("Connectivity: corner count is not a multiple of 3");
  // Half-edge ids are 32-bit corner numbers.
  if (corners_.size() >= kInvalidIndex) throw InvalidInput("Connectivity: more than 1.4 billion triangles");
  const std::size_t nv = mesh.vertex_count();
  for (std::size_t c = 0; c < corners_.size(); ++c) {
    if (corners_[c] >= nv) {
      throw InvalidInput(fmt::format("corner {} refers to vertex {}, but the mesh has {} vertices", c, corners_[c], nv));
    }
  }
  vertex_halfedge_.assign(nv, kInvalidIndex);
  build_edges();
  build_vertex_fans();
}

void Connectivity::build_edges() {
  const std::size_t nh = corners_.size();
  opposite_.assign(nh, kInvalidIndex);
  halfedge_edge_.assign(nh, kInvalidIndex);
  edge_offsets_.assign(1, 0);
  edge_halfedges_.clear();
  edge_halfedges_.reserve(nh);
  on_unpaired_edge_.assign(vertex_count(), false);
  on_nonmanifold_edge_.assign(vertex_count(), false);

  // Group half-edges by their smaller endpoint, then by the larger one within each (short) group.
  std::vector<Index> offsets, by_min;
  bucket_by_key(
      vertex_count(), nh, [&](std::size_t h) { return std::min(corners_[h], corners_[next(Index(h))]); }, offsets,
      by_min);
  auto larger = [&](Index h) { return std::max(source(h), target(h)); };
  for (std::size_t v = 0; v < vertex_count(); ++v) {
    auto first = by_min.begin() + offsets[v], last = by_min.begin() + offsets[v + 1];
    std::sort(first, last, [&](Index a, Index b) { return larger(a) != larger(b) ? larger(a) < larger(b) : a < b; });
    for (auto run = first; run != last;) {
      auto run_end = std::find_if(run, last, [&](Index h) { return larger(h) != larger(*run); });
      const auto e = static_cast<Index>(edge_offsets_.size() - 1);
      const auto faces = static_cast<Index>(run_end - run);
      edge_halfedges_.insert(edge_halfedges_.end(), run, run_end);
      edge_offsets_.push_back(static_cast<Index>(edge_halfedges_.size()));
      for (auto it = run; it != run_end; ++it) halfedge_edge_[*it] = e;
      // Two half-edges of one face (a face repeating a vertex) are never paired: rotation would stay in it.
      const bool is_regular = faces == 2 && source(run[0]) != source(run[1]) && face(run[0]) != face(run[1]);
      if (is_regular) {
        opposite_[run[0]] = run[1];
        opposite_[run[1]] = run[0];
      } else {
        const Index a = source(*run), b = target(*run);
        on_unpaired_edge_[a] = on_unpaired_edge_[b] = true;
        if (faces > 2) on_nonmanifold_edge_[a] = on_nonmanifold_edge_[b] = true;
      }
      run = run_end;
    }
  }
}

void Connectivity::build_vertex_fans() {
  const std::size_t nv = vertex_count();
  vertex_fans_.assign(nv, 0);
  std::vector<Index> offsets, outgoing;
  bucket_by_key(nv, corners_.size(), [&](std::size_t h) { return corners_[h]; }, offsets, outgoing);

  std::vector<std::pair<Index, Index>> scratch;
  detail::UnionFind fans;
  for (std::size_t v = 0; v < nv; ++v) {
    const Index begin = offsets[v], count = offsets[v + 1] - begin;
    if (count == 0) continue;
    detail::group_into_fans(*this, std::span<const Index>(outgoing).subspan(begin, count), scratch, fans);
    vertex_fans_[v] = fans.set_count();

    // Start the first paired fan where clockwise rotation is blocked, so counter-clockwise rotation covers it.
    const Index start = outgoing[begin];
    Index h = start;
    while (opposite_[h] != kInvalidIndex) {
      const Index cw = next(opposite_[h]);
      if (cw == start) break;
      h = cw;
    }
    vertex_halfedge_[v] = h;
  }
}

std::vector<Index> Connectivity::one_ring(Index v) const {
  std::vector<Index> ring;
  Index last = kInvalidIndex;
  for_each_outgoing(v, [&](Index h) {
    ring.push_back(target(h));
    last = h;
  });
  if (last != kInvalidIndex && opposite_[prev(last)] == kInvalidIndex) ring.push_back(source(prev(last)));
  return ring;
}

std::vector<Index> Connectivity::vertex_faces(Index v) const {
  std::vector<Index> faces;
  for_each_outgoing(v, [&](Index h) { faces.push_back(face(h)); });
  return faces;
}

Index Connectivity::next_boundary_halfedge(Index h, const std::vector<Index>& offsets,
                                           const std::vector<Index>& outgoing, std::vector<bool>& used) const {
  // Rotate clockwise around target(h) from h's face to the fan's other unpaired half-edge.
  Index g = next(h);
  while (opposite_[g] != kInvalidIndex) g = next(opposite_[g]);
  if (is_boundary_edge(edge(g))) return used[g] ? kInvalidIndex : g;  // used: the loop has closed
  // Non-manifold or inconsistent neighbourhood: any unused boundary half-edge leaving the vertex.
  const Index b = target(h);
  for (Index i = offsets[b]; i < offsets[b + 1]; ++i) {
    if (!used[outgoing[i]]) return outgoing[i];
  }
  return kInvalidIndex;
}

std::vector<std::vector<Index>> Connectivity::boundary_loops() const {
  std::vector<Index> boundary;
  for (Index h = 0; h < halfedge_count(); ++h) {
    if (is_boundary_edge(edge(h))) boundary.push_back(h);
  }
  std::vector<Index> offsets, by_source;
  bucket_by_key(vertex_count(), boundary.size(), [&](std::size_t i) { return source(boundary[i]); }, offsets,
                by_source);
  for (Index& i : by_source) i = boundary[i];
  std::vector<bool> used(halfedge_count(), false);
  std::vector<std::vector<Index>> loops;
  for (Index start : boundary) {
    if (used[start]) continue;
    std::vector<Index> loop;
    for (Index h = start; h != kInvalidIndex && !used[h];) {
      used[h] = true;
      loop.push_back(source(h));
      h = next_boundary_halfedge(h, offsets, by_source, used);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

Connectivity::Components Connectivity::face_components() const {
  detail::UnionFind sets(face_count());
  for (Index h = 0; h < halfedge_count(); ++h) sets.unite(face(h), face(edge_halfedge(edge(h))));
  Components result;
  result.face_component.assign(face_count(), kInvalidIndex);
  std::vector<Index> root_id(face_count(), kInvalidIndex);
  for (Index f = 0; f < face_count(); ++f) {
    Index& id = root_id[sets.find(f)];
    if (id == kInvalidIndex) id = result.count++;
    result.face_component[f] = id;
  }
  return result;
}

std::vector<Index> Connectivity::nonmanifold_edges() const {
  std::vector<Index> edges;
  for (Index e = 0; e < edge_count(); ++e) {
    if (is_nonmanifold_edge(e)) edges.push_back(e);
  }
  return edges;
}

std::vector<Index> Connectivity::nonmanifold_vertices() const {
  // As MeshLab counts them: several fans at a vertex that lies on no non-manifold edge (those are counted as edges).
  std::vector<Index> vertices;
  for (Index v = 0; v < vertex_count(); ++v) {
    if (vertex_fans_[v] > 1 && !on_nonmanifold_edge_[v]) vertices.push_back(v);
  }
  return vertices;
}

std::size_t Connectivity::referenced_vertex_count() const {
  return static_cast<std::size_t>(
      std::count_if(vertex_halfedge_.begin(), vertex_halfedge_.end(), [](Index h) { return h != kInvalidIndex; }));
}

long long Connectivity::euler_characteristic() const {
  return static_cast<long long>(referenced_vertex_count()) - static_cast<long long>(edge_count()) +
         static_cast<long long>(face_count());
}

}  // namespace meshlod
