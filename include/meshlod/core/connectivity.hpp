#pragma once

#include <span>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Half-edge connectivity over a triangle mesh, built once in linear time and immutable afterwards.
///
/// Half-edge h = 3f + k runs from corner k to corner (k+1) mod 3 of face f, so face, next and prev need no storage.
/// An undirected edge joins all half-edges between the same two vertices. Half-edges are paired (opposite()) only
/// across a *regular* edge: exactly two faces, traversing it in opposite directions. Every other edge — boundary
/// (one face), non-manifold (three or more faces) or inconsistently oriented (two faces, same direction) — leaves
/// its half-edges unpaired, so the paired structure is always a manifold and traversals never loop.
/// A face that repeats a vertex has an edge from a vertex to itself and counts twice on its other edge, so boundary
/// and non-manifold counts are meaningful only once such faces are removed (remove_degenerate_faces, as mesh_info
/// does before counting).
///
///                 c               h = source → target, next(h) = target → c, prev(h) = c → source
///      prev(h)  /     ^  next(h)    counter-clockwise rotation around source(h): opposite(prev(h))
///              v   f   \           clockwise: next(opposite(h))
///         source --h--> target
class Connectivity {
 public:
  /// Builds the connectivity. Throws InvalidInput if the mesh is not a triangle mesh or an index is out of range.
  /// O(V + F) time and memory.
  explicit Connectivity(const IndexedMesh& mesh);

  [[nodiscard]] std::size_t vertex_count() const { return vertex_halfedge_.size(); }
  [[nodiscard]] std::size_t face_count() const { return corners_.size() / 3; }
  [[nodiscard]] std::size_t halfedge_count() const { return corners_.size(); }
  [[nodiscard]] std::size_t edge_count() const { return edge_offsets_.size() - 1; }

  // Half-edge navigation. Preconditions: h < halfedge_count().
  [[nodiscard]] static Index face(Index h) { return h / 3; }
  [[nodiscard]] static Index next(Index h) { return h % 3 == 2 ? h - 2 : h + 1; }
  [[nodiscard]] static Index prev(Index h) { return h % 3 == 0 ? h + 2 : h - 1; }
  [[nodiscard]] Index source(Index h) const { return corners_[h]; }
  [[nodiscard]] Index target(Index h) const { return corners_[next(h)]; }
  /// The paired half-edge across a regular edge; kInvalidIndex otherwise.
  [[nodiscard]] Index opposite(Index h) const { return opposite_[h]; }
  /// The undirected edge of h.
  [[nodiscard]] Index edge(Index h) const { return halfedge_edge_[h]; }

  // Edges. Preconditions: e < edge_count().
  /// The first of the edge's half-edges (in half-edge order).
  [[nodiscard]] Index edge_halfedge(Index e) const { return edge_halfedges_[edge_offsets_[e]]; }
  /// All half-edges of the edge, one per incident face, in half-edge order.
  [[nodiscard]] std::span<const Index> edge_halfedges(Index e) const {
    return {edge_halfedges_.data() + edge_offsets_[e], edge_face_count(e)};
  }
  /// Number of faces around the edge (1: boundary, 2: regular or inconsistent, ≥ 3: non-manifold).
  [[nodiscard]] Index edge_face_count(Index e) const { return edge_offsets_[e + 1] - edge_offsets_[e]; }
  [[nodiscard]] bool is_boundary_edge(Index e) const { return edge_face_count(e) == 1; }
  [[nodiscard]] bool is_nonmanifold_edge(Index e) const { return edge_face_count(e) > 2; }
  /// Two faces that traverse the edge in the same direction: their orientations disagree.
  [[nodiscard]] bool is_inconsistent_edge(Index e) const {
    return edge_face_count(e) == 2 && opposite_[edge_halfedge(e)] == kInvalidIndex;
  }

  // Vertices. Preconditions: v < vertex_count().
  /// An outgoing half-edge of v's first fan; for a fan with a boundary, the one whose rotation covers the whole fan
  /// (it has no opposite). kInvalidIndex for a vertex that no face uses.
  [[nodiscard]] Index vertex_halfedge(Index v) const { return vertex_halfedge_[v]; }
  [[nodiscard]] bool is_isolated(Index v) const { return vertex_halfedge_[v] == kInvalidIndex; }
  /// True if v lies on an unpaired edge (boundary, non-manifold or inconsistent).
  [[nodiscard]] bool is_boundary_vertex(Index v) const { return on_unpaired_edge_[v]; }
  /// True if the faces around v form one fan through two-face edges (of either orientation) and v is on no
  /// non-manifold edge. With inconsistent edges around v, rotation (which uses paired edges) covers only part of it.
  [[nodiscard]] bool is_manifold_vertex(Index v) const { return vertex_fans_[v] <= 1 && !on_nonmanifold_edge_[v]; }
  /// Number of fans (groups of faces joined through two-face edges) around v; 0 for an isolated vertex.
  [[nodiscard]] Index fan_count(Index v) const { return vertex_fans_[v]; }

  /// Calls f(h) for each outgoing half-edge of v's first fan, counter-clockwise, starting at vertex_halfedge(v).
  template <typename F>
  void for_each_outgoing(Index v, F&& f) const {
    const Index start = vertex_halfedge_[v];
    if (start == kInvalidIndex) return;
    Index h = start;
    do {
      f(h);
      h = opposite_[prev(h)];
    } while (h != kInvalidIndex && h != start);
  }

  /// The neighbours of v in its first fan, counter-clockwise; for an open fan the last neighbour closes it.
  [[nodiscard]] std::vector<Index> one_ring(Index v) const;
  /// The faces of v's first fan, counter-clockwise.
  [[nodiscard]] std::vector<Index> vertex_faces(Index v) const;

  // Whole-mesh queries.
  /// Each boundary loop as its vertices in order (boundary half-edges chained through vertices of valence-2 fans).
  /// Boundary means edges with exactly one face; non-manifold and inconsistent edges are not part of any loop.
  [[nodiscard]] std::vector<std::vector<Index>> boundary_loops() const;
  /// Component id of every face (faces sharing any edge belong together) and the number of components.
  struct Components {
    std::vector<Index> face_component;
    Index count = 0;
  };
  [[nodiscard]] Components face_components() const;
  [[nodiscard]] std::vector<Index> nonmanifold_edges() const;
  [[nodiscard]] std::vector<Index> nonmanifold_vertices() const;
  [[nodiscard]] std::size_t referenced_vertex_count() const;
  /// V - E + F over the vertices faces use.
  [[nodiscard]] long long euler_characteristic() const;

 private:
  void build_edges();
  void build_vertex_fans();
  [[nodiscard]] Index next_boundary_halfedge(Index h, const std::vector<Index>& offsets,
                                             const std::vector<Index>& outgoing, std::vector<bool>& used) const;

  std::vector<Index> corners_;
  std::vector<Index> opposite_;
  std::vector<Index> halfedge_edge_;
  std::vector<Index> edge_offsets_;    ///< edge e owns edge_halfedges_[edge_offsets_[e] .. edge_offsets_[e+1])
  std::vector<Index> edge_halfedges_;
  std::vector<Index> vertex_halfedge_;
  std::vector<Index> vertex_fans_;
  std::vector<bool> on_nonmanifold_edge_;
  std::vector<bool> on_unpaired_edge_;
};

}  // namespace meshlod
