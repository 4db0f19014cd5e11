#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/simplify/quadric.hpp"
#include "meshlod/simplify/simplify.hpp"

/// The editable triangle mesh of the vertex-removal and triangle-collapse methods: the caller's positions and
/// corners, rewritten in place (a dead face has its three corners set to kInvalidIndex, as simplify()'s
/// compaction expects), plus per-vertex face lists and what both methods need to know about the input (vertex
/// kind, the input's unit vertex normals for the flip guard). The collapse engine keeps its own faster structure
/// (src/simplify/detail/edge_collapse.cpp); these two methods rewrite whole 1-rings, for which plain lists are the
/// simpler fit.
namespace meshlod::detail {

/// A vertex's 1-ring in counter-clockwise order: faces[j] = (centre, vertices[j], vertices[j + 1]) (cyclically
/// when closed). An open ring (boundary vertex) has one more vertex than faces; vertices.front() and .back() are
/// the centre's boundary neighbours.
struct Ring {
  std::vector<Index> vertices;
  std::vector<Index> faces;
  bool is_open = false;
};

class MutableTriangles {
 public:
  /// Kinds fixed at construction (the two methods keep every vertex's kind: they never change the topology).
  static constexpr std::uint8_t kBoundary = 1;  ///< one open fan
  static constexpr std::uint8_t kComplex = 2;   ///< several fans, a non-manifold edge, or inconsistent orientation
  static constexpr std::uint8_t kLocked = 4;    ///< SimplifySettings::locked_vertices, or a preserved boundary

  /// Takes a consistent triangle mesh (faces repeating a vertex are dropped). `locked` is empty or one flag per
  /// vertex; with `lock_boundary`, boundary vertices are locked as well.
  MutableTriangles(IndexedMesh& mesh, const std::vector<bool>& locked, bool lock_boundary);

  [[nodiscard]] std::size_t vertex_count() const { return faces_of_.size(); }
  [[nodiscard]] std::size_t face_count() const { return alive_faces_; }
  [[nodiscard]] std::size_t face_slots() const { return indices_.size() / 3; }
  [[nodiscard]] std::span<const Index> faces_of(Index v) const { return faces_of_[v]; }
  [[nodiscard]] const Index* corners(Index f) const { return &indices_[3 * f]; }
  [[nodiscard]] bool is_alive(Index f) const { return indices_[3 * f] != kInvalidIndex; }
  [[nodiscard]] const Vec3& position(Index v) const { return positions_[v]; }
  void set_position(Index v, const Vec3& p) { positions_[v] = p; }
  [[nodiscard]] std::uint8_t kind(Index v) const { return kind_[v]; }
  /// Unit area-weighted normal of the input at v (zero where undefined).
  [[nodiscard]] const Vec3& reference_normal(Index v) const { return reference_normal_[v]; }

  /// Cross product of f's edges (twice its area along its normal).
  [[nodiscard]] Vec3 face_normal(Index f) const;
  /// True if no live face has the directed edge to → from (the half-edge from → to has no partner).
  [[nodiscard]] bool is_boundary_halfedge(Index from, Index to) const;
  /// True if some live face holds the edge a–b (either direction).
  [[nodiscard]] bool has_edge(Index a, Index b) const;
  /// True if some live face other than the faces in `ignore` has the vertices a, b, c (any order).
  [[nodiscard]] bool has_face(Index a, Index b, Index c, std::span<const Index> ignore) const;
  /// v's ring; false if v's faces do not form one fan with distinct neighbours (the ring is then unusable).
  bool ring(Index v, Ring& out) const;

  /// Replaces the corners of live face f, updating the face lists.
  void set_face(Index f, Index a, Index b, Index c);
  void kill_face(Index f);

 private:
  void detach(Index v, Index f);

  std::vector<Vec3>& positions_;
  std::vector<Index>& indices_;
  std::vector<std::vector<Index>> faces_of_;
  std::vector<std::uint8_t> kind_;
  std::vector<Vec3> reference_normal_;
  std::size_t alive_faces_ = 0;
};

/// Garland–Heckbert quadrics of the live faces at each vertex, area-weighted, plus boundary_weight × l² times the
/// perpendicular plane of each boundary edge of length l at both its ends (the collapse engine's border term).
[[nodiscard]] std::vector<Quadric> vertex_quadrics(const MutableTriangles& mesh, double boundary_weight);

/// Face quality 4√3·area / Σ edge² (1 equilateral, 0 degenerate), as the collapse engine's sliver filter.
[[nodiscard]] double triangle_quality(const Vec3& a, const Vec3& b, const Vec3& c);

/// Whether the triangle (a, b, c) at positions pa, pb, pc may replace faces of quality `old_quality`: not folded
/// against the input's normals at its corners (the engine's margin), not degenerate, and not a new sliver below
/// min_quality. On refusal `why` is flip or degenerate.
[[nodiscard]] bool acceptable_triangle(const MutableTriangles& mesh, Index a, Index b, Index c, const Vec3& pa,
                                       const Vec3& pb, const Vec3& pc, double old_quality, double min_quality,
                                       RejectReason& why);

}  // namespace meshlod::detail
