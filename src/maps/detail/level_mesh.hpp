#pragma once

#include <array>
#include <span>
#include <unordered_set>
#include <vector>

#include "meshlod/maps/dk_hierarchy.hpp"

/// The mutable mesh of one DK level and the vertex removal MAPS performs on it (Lee et al. 1998, §3.2–3.4).
///
///      w2 ---- w1            w2 ---- w1      the 1-ring of v, flattened with z^a, is retriangulated by CDT;
///     /  \    /  \          /   \    | \     every original vertex mapped into it moves to the new
///   w3 --- v ---- w0   ->   w3 -- w5 --- w0    triangle that contains its flattened position
///     \  /    \  /          \    |    /
///      w4 ---- w5            w4 -- w5 -
///
/// Faces are never reused: a removal kills its ring's faces and appends the new ones, so face ids stay valid
/// as keys of face_points. Constrained edges (boundary and feature edges) are kept as a set of vertex pairs;
/// they split a ring into sides that are flattened and retriangulated separately (half disks), which keeps
/// every feature path on mesh edges of every level.
namespace meshlod::maps::detail {

using Face = std::array<Index, 3>;

class LevelMesh {
 public:
  /// Takes the finest level. Preconditions: `mesh` is a consistently oriented manifold triangle mesh without
  /// repeated-vertex faces, and `constrained_edges` holds its boundary edges and its feature edges.
  /// `max_normal_cone_degrees`, `keep_triangles_in_stars`: see HierarchySettings.
  LevelMesh(const IndexedMesh& mesh, std::unordered_set<std::uint64_t> constrained_edges,
            double max_normal_cone_degrees = 75, bool keep_triangles_in_stars = false);

  [[nodiscard]] bool is_alive(Index v) const { return !vertex_faces_[v].empty(); }
  [[nodiscard]] std::size_t valence(Index v) const;
  /// Number of constrained edges at v.
  [[nodiscard]] std::size_t constrained_degree(Index v) const;
  [[nodiscard]] std::span<const Index> vertex_faces(Index v) const { return vertex_faces_[v]; }
  [[nodiscard]] const Face& face(Index f) const { return faces_[f]; }
  [[nodiscard]] bool is_face_alive(Index f) const { return face_alive_[f] != 0; }
  [[nodiscard]] std::size_t face_slots() const { return faces_.size(); }
  [[nodiscard]] const Vec3& position(Index v) const { return positions_[v]; }
  [[nodiscard]] bool is_constrained(Index a, Index b) const { return constrained_.count(key(a, b)) != 0; }
  [[nodiscard]] const std::unordered_set<std::uint64_t>& constrained_edges() const { return constrained_; }

  /// Removes v if that keeps the mesh a valid manifold with the same topology and a one-to-one
  /// parameterization (see the file comment), and, with keep_triangles_in_stars, every original triangle at a
  /// moved vertex within the star of one vertex of the coarser level. On success `neighbours` receives v's former
  /// neighbours.
  /// Returns false (and changes nothing) otherwise.
  bool try_remove(Index v, std::vector<Index>& neighbours);

  /// Π of original vertex v at this level: (face, barycentrics) for removed vertices; face kInvalidIndex for
  /// vertices still alive (they map to themselves).
  [[nodiscard]] const DomainPoint& parameter(Index v) const { return parameter_[v]; }

  [[nodiscard]] static std::uint64_t key(Index a, Index b) {
    return a < b ? (std::uint64_t{a} << 32) | b : (std::uint64_t{b} << 32) | a;
  }

 private:
  struct Ring {
    std::vector<Index> vertices;  ///< w_0 .. w_{k-1}, counter-clockwise around the centre
    std::vector<Index> faces;     ///< faces[j] = (centre, w_j, w_{j+1})
    bool is_open = false;         ///< boundary vertex: w_0 and w_{k-1} are its boundary neighbours
  };
  /// One side of a ring to retriangulate: ring vertices first .. first+count (cyclic), the faces between them.
  struct Side {
    std::size_t first = 0;
    std::size_t count = 0;  ///< faces of the side; count + 1 polygon corners when open, count when closed
    bool is_open = false;
  };
  struct Replacement {
    std::vector<Face> faces;
    std::vector<std::pair<Index, DomainPoint>> moved;  ///< original vertex -> new face index (into faces), bary
  };

  bool ring(Index v, Ring& out) const;
  bool edge_exists(Index a, Index b) const;
  bool face_exists(Index a, Index b, Index c) const;
  /// Moves point p, which lies on the ring side of `old_face` opposite its centre corner, onto the new face of
  /// out.faces[first_face..] that holds that side; false if none does.
  bool place_on_side(const Face& old_face, int centre, const Vec3& w, std::size_t first_face, Replacement& out,
                     Index p) const;
  /// Moves point p to `along` (0 at a, 1 at b) on the edge (a, b) of the new face of out.faces[first_face..] that
  /// holds it; false if none does.
  bool place_on_path(Index a, Index b, double along, std::size_t first_face, Replacement& out, Index p) const;
  /// Whether every original triangle at a vertex the replacement moves still has its three vertices in the star
  /// of one vertex of the coarser level (see try_remove()).
  bool keeps_triangles_in_stars(Index v, const Replacement& replacement) const;
  /// Retriangulates one side of v's ring into `out`; false if that side cannot be removed.
  bool retriangulate_side(Index v, const Ring& ring, const Side& side, bool takes_centre, Replacement& out) const;

  const std::vector<Vec3>& positions_;
  std::vector<Face> faces_;  ///< the original triangles first (faces are never reused)
  std::vector<Index> original_face_offsets_;  ///< CSR: original vertex -> its original triangles
  std::vector<Index> original_faces_;
  std::vector<std::uint8_t> face_alive_;
  std::vector<std::vector<Index>> vertex_faces_;
  std::vector<std::vector<Index>> face_points_;  ///< removed original vertices whose Π lies in the face
  std::vector<DomainPoint> parameter_;
  std::unordered_set<std::uint64_t> constrained_;
  double min_normal_cosine_ = 0;  ///< cos(max_normal_cone_degrees), 0 when the cone is 90° or wider
  bool keep_triangles_in_stars_ = false;
};

}  // namespace meshlod::maps::detail
