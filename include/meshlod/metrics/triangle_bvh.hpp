#pragma once

// Bounding-volume hierarchy over the triangles of an IndexedMesh, for exact closest-point queries.
//
// Build (binned SAH, Wald 2007 "On fast construction of SAH-based bounding volume hierarchies"), then collapse to
// four children per node (Wald, Benthin, Boulos 2008 "Getting rid of packets"; Dammertz et al. 2008 "Shallow BVHs"):
//   work list <- (all triangles)
//   while a range of more than max_leaf_size triangles is left:
//     bin the triangle centroids into `bins` slots along each axis
//     take the split plane of least  area(L)·|L| + area(R)·|R|  (a median split when all centroids coincide)
//     partition the range into two binary children
//   collapse: a node's children <- its two binary children; while fewer than 4 and one is inner, replace the inner
//             child of largest surface area by its two children
// Query (depth first, nearest child first, with branch and bound):
//   best <- hint face if given, else max_distance
//   visit node: squared distance to its four child boxes at once; test the leaf children nearest first, push the
//               inner children within best (farthest first) and continue with the nearest; pop entries whose box
//               distance is still within best
//
// Storage is flat: 128-byte nodes (four child boxes as structure of arrays in float, so the four box distances are
// one vector computation; rounded outwards and stored relative to the mesh's box centre so float keeps its
// precision far from the origin) and the triangles copied in leaf order, so a query reads contiguous memory and
// allocates nothing. Each triangle keeps its corners, unit normal and edge dot products (120 bytes), so the leaf test
// needs two dot products with the query instead of six and no division. Box distances in float are compared with a
// bound widened by their worst rounding error (triangle_bvh.cpp, entry_bound), so no subtree that may hold a closer
// triangle is ever pruned: the distance is that of a brute-force search over closest_point_on_triangle, to the few
// ulps by which the leaf test's arithmetic rounds differently (of faces that tie to that precision, either is given).

#include <cstdint>
#include <limits>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Result of a closest-point query.
struct ClosestPoint {
  double distance = std::numeric_limits<double>::infinity();  ///< Euclidean distance, in mesh units
  Index face = kInvalidIndex;  ///< triangle of the mesh the BVH was built on; kInvalidIndex when nothing was found
  Vec3 point = Vec3::Zero();   ///< closest point on the surface, in mesh units
  Vec3 barycentric = Vec3::Zero();  ///< weights of the corners of mesh.triangle(face), in that order

  [[nodiscard]] bool found() const { return face != kInvalidIndex; }
};

/// Build parameters of TriangleBvh.
struct TriangleBvhSettings {
  int max_leaf_size = 4;  ///< triangles per leaf, in [1, 64]
  int bins = 16;          ///< SAH bins per axis, in [2, 256]
};

/// A static BVH over the triangles of a triangle mesh: build once, query from any number of threads.
class TriangleBvh {
 public:
  TriangleBvh() = default;
  /// Builds the hierarchy over all triangles of `mesh` (a copy of the corners is kept; the mesh may be destroyed).
  /// Zero-area triangles are kept (a query can return a point on a degenerate triangle).
  /// Throws InvalidInput when the mesh is not a triangle mesh, has an index out of range or a non-finite position.
  /// O(T log T) time, O(T) memory.
  explicit TriangleBvh(const IndexedMesh& mesh, const TriangleBvhSettings& settings = {});

  /// The closest point of the surface to `p`, searching only within `max_distance` (mesh units; infinity: the
  /// whole surface). `hint_face`, when valid, is tested first: pass the face found for a nearby previous query
  /// (as consecutive surface samples are) and most of the tree is pruned at once; the result does not depend on it
  /// except for the choice among equidistant faces. Returns a ClosestPoint with found() false when the mesh is empty,
  /// `p` is not finite or nothing lies within max_distance. Thread-safe (const), no allocation. O(log T) expected
  /// for points near the surface.
  [[nodiscard]] ClosestPoint closest_point(const Vec3& p,
                                           double max_distance = std::numeric_limits<double>::infinity(),
                                           Index hint_face = kInvalidIndex) const;

  /// Number of triangles indexed.
  [[nodiscard]] std::size_t triangle_count() const { return face_id_.size(); }
  /// Number of inner nodes (each holds up to four child boxes).
  [[nodiscard]] std::size_t node_count() const { return nodes_.size(); }
  /// Box of all triangles; empty for an empty mesh.
  [[nodiscard]] const BoundingBox& bounds() const { return bounds_; }

 private:
  /// Up to four child boxes (lo[axis][child], hi[axis][child]) and their references. count[i] == 0: child i is
  /// inner node ref[i]; otherwise a leaf of count[i] triangles starting at slot ref[i]. Children i >= size are absent
  /// and never entered.
  struct alignas(64) Node {
    float lo[3][4];
    float hi[3][4];
    std::uint32_t ref[4];
    std::uint16_t count[4];
    std::uint32_t size;
  };
  /// One triangle in leaf order: its corners (mesh units) and what the leaf test needs of it besides the query.
  struct Triangle {
    Vec3 a, b, c;
    Vec3 unit_normal;        ///< zero when the triangle is too thin for the plane distance (see leaf_distance2)
    double ab2, abac, ac2;   ///< |b - a|², (b - a)·(c - a), |c - a|²
  };

  void test_leaf(const Vec3& p, std::uint32_t first, std::uint32_t count, double& best2, std::uint32_t& best_slot) const;

  std::vector<Node> nodes_;
  std::vector<Triangle> triangles_;  ///< by slot (leaf order)
  std::vector<Index> face_id_;       ///< slot -> face of the input mesh
  std::vector<std::uint32_t> slot_of_face_;  ///< face -> slot, for hints
  BoundingBox bounds_;
  Vec3 origin_ = Vec3::Zero();  ///< node boxes are stored relative to this point
  double slack_scale_ = 0;      ///< 2^-40 of the coordinates' magnitude: part of every query's pruning slack
};

}  // namespace meshlod
