#pragma once

/// Multi-triangulation (De Floriani, Puppo, Magillo) as a cluster DAG, the way Nanite and meshoptimizer's
/// clusterlod make it practical at scale: the nodes are clusters of about 128 triangles; each local update (a
/// *group*) replaces a few clusters by half as many triangles over the same area, with the same border.
///
///     build:    clusters = greedy region growing over the input's triangle adjacency (≤ cluster_triangles
///               triangles, ≤ 255 vertices each); pending = clusters
///               repeat while some group simplifies:
///                   groups = greedy region growing over the pending clusters' adjacency (shared vertices)
///                   for each group G:  sub-mesh of its clusters; lock every vertex another pending cluster uses
///                       simplify(sub-mesh, halfedge, half the triangles, locked vertices)  (positions stay)
///                       if it removed less than 15 %: its clusters stay pending for the next level
///                       sphere(G) ⊇ its vertices and the spheres of the groups that made its clusters
///                       split the result into clusters (made by G); G consumes the old ones
///               for every group G, in parallel (each reads only the clusters G consumed and made):
///                   own(G)   = certified bound on the two-sided Hausdorff distance between the clusters G made and
///                              those it consumed (best-first branch and bound over both sides' triangles)
///               in build order: error(G) = own(G) + max error of the groups that made its clusters  (monotone)
///     select:   refined(G) = needs(G) and every cluster G made is consumed by a refined group (or is a root)
///               cut = the clusters whose consumer is refined (roots: always) and whose maker is not (or none)
///               walked from the roots down through refined groups only: O(cut)
///
/// Vertices are global: a group keeps its border vertices' ids and halfedge collapses create no vertex, so the
/// vertices are the input's and every cut is a conforming (crack-free) triangulation with the input's topology:
/// the clusters a group consumes and those it makes cover the same area with the same border. The error bound of
/// a cut is the largest error of a group that made one of its clusters; error(G) adds the children's bound to the
/// distance G itself introduced, so it bounds the Hausdorff distance of the cut to the input in both directions.
///
/// References: L. De Floriani, P. Magillo, E. Puppo, "Efficient implementation of multi-triangulations", IEEE
/// Visualization 1998; B. Karis et al., "Nanite: a deep dive", SIGGRAPH 2021 course; A. Kapoulkine,
/// meshoptimizer's clusterlod demo (2024).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Options of MultiTriangulation::build().
struct MultiTriangulationSettings {
  /// Largest cluster, in triangles; range [4, 256] (a cluster also has at most 255 vertices).
  std::size_t cluster_triangles = 128;
  /// Clusters simplified together in a group; range [1, 64].
  std::size_t group_clusters = 8;
  /// Stop adding levels once the pending clusters hold at most this many triangles (1: as far as the topology and
  /// the locked borders allow).
  std::size_t base_faces = 1;
  /// Worker threads for the groups' error bounds (the groups are simplified on the calling thread); 0 = all
  /// hardware threads. The result does not depend on this value.
  int threads = 0;
};

/// A camera for view-dependent extraction. The predicate: a group is refined when its bounding sphere meets the
/// view cone (the cone around the view direction that encloses the frustum) and its error, seen from the eye at
/// the sphere's nearest point, spans more than pixel_error pixels.
struct MtView {
  Vec3 eye = Vec3::Zero();
  Vec3 target = Vec3::UnitZ();  ///< a point looked at; target != eye
  double fov_degrees = 60.0;    ///< vertical field of view, in (0, 180)
  int viewport_width = 1920;    ///< pixels, > 0
  int viewport_height = 1080;   ///< pixels, > 0
  double pixel_error = 1.0;     ///< tolerated projected error in pixels, > 0
};

/// An extracted cut.
struct MtCut {
  IndexedMesh mesh;               ///< the cut's triangles over the vertices they use (compacted)
  std::vector<Index> vertex_id;   ///< per vertex of `mesh`: its vertex in the multi-triangulation
  std::size_t nodes_applied = 0;  ///< groups refined (local updates applied)
  std::size_t clusters = 0;       ///< clusters in the cut
  /// The largest error of a group that made one of the cut's clusters (0 at full resolution): a bound on the cut's
  /// Hausdorff distance to the input, relative to the input's bounding-box diagonal and in mesh units.
  double error_bound = 0.0;
  double error_bound_absolute = 0.0;
};

/// The raw arrays of a multi-triangulation (what the MT file stores; docs/FORMATS.md). Groups are numbered in
/// build order, so a cluster's maker comes before its consumer.
struct MultiTriangulationData {
  std::vector<Vec3> positions;                 ///< the vertices, shared by all clusters
  std::vector<Index> cluster_vertex_offset;    ///< per cluster + 1: its range in cluster_vertices
  std::vector<Index> cluster_vertices;         ///< per cluster: the vertices it uses (at most 255)
  std::vector<Index> cluster_triangle_offset;  ///< per cluster + 1: its range of triangles
  std::vector<std::uint8_t> cluster_corners;   ///< 3 per triangle: indices into its cluster's vertex list
  std::vector<Index> cluster_maker;     ///< per cluster: the group that made it; kInvalidIndex for input clusters
  std::vector<Index> cluster_consumer;  ///< per cluster: the group that simplified it; kInvalidIndex for a root
  std::vector<double> group_error;      ///< per group: error(G) in mesh units, never below its children's
  std::vector<Vec3> group_center;       ///< per group: bounding sphere, enclosing its children's
  std::vector<double> group_radius;
  double diagonal = 0.0;  ///< the input's bounding-box diagonal, the unit of relative errors
};

/// A multi-triangulation: the cluster DAG in flat arrays.
class MultiTriangulation {
 public:
  MultiTriangulation() = default;

  /// Builds the cluster DAG of `input` (polygons are triangulated; attributes are dropped: geometry only). Throws
  /// InvalidInput for an inconsistent mesh or settings out of range. O(F log F) time.
  [[nodiscard]] static MultiTriangulation build(const IndexedMesh& input, const MultiTriangulationSettings& settings = {});

  /// Assembles a multi-triangulation from raw arrays (what the MT reader produces). Throws InvalidInput when they
  /// are inconsistent: sizes, offsets or indices out of range, a cluster above 255 vertices, a consumer not after
  /// its maker, an error negative, not finite or above its consumer's, a sphere not finite. O(size).
  [[nodiscard]] static MultiTriangulation from_data(MultiTriangulationData data);
  [[nodiscard]] const MultiTriangulationData& data() const { return data_; }

  // ---- sizes -------------------------------------------------------------------------------------------------
  /// Nodes of the DAG: the clusters.
  [[nodiscard]] std::size_t node_count() const { return data_.cluster_maker.size(); }
  /// Arcs of the DAG: (consumed cluster, made cluster) pairs of every group.
  [[nodiscard]] std::size_t arc_count() const { return arcs_; }
  [[nodiscard]] std::size_t group_count() const { return data_.group_error.size(); }
  /// Levels: the longest chain of groups from an input cluster to a root, plus one.
  [[nodiscard]] std::size_t level_count() const { return levels_; }
  [[nodiscard]] std::size_t vertex_count() const { return data_.positions.size(); }
  /// Triangles of all clusters.
  [[nodiscard]] std::size_t triangle_count() const { return data_.cluster_corners.size() / 3; }
  /// Triangles of the coarsest cut (the roots) and of the full resolution (the input clusters).
  [[nodiscard]] std::size_t base_faces() const { return base_faces_; }
  [[nodiscard]] std::size_t full_faces() const { return full_faces_; }
  [[nodiscard]] std::size_t root_count() const { return roots_.size(); }
  /// The error of node (cluster) c: its maker's error in mesh units, 0 for an input cluster. Precondition: c <
  /// node_count().
  [[nodiscard]] double node_error(std::size_t c) const {
    const Index g = data_.cluster_maker[c];
    return g == kInvalidIndex ? 0.0 : data_.group_error[g];
  }
  /// The coarsest cut's error bound, in mesh units.
  [[nodiscard]] double base_error() const { return base_error_; }
  [[nodiscard]] double diagonal() const { return data_.diagonal; }

  // ---- selective refinement (not safe to call concurrently on one object: they share work arrays) -------------
  /// The coarsest cut whose error bound is at most `error` (relative to the diagonal): every group whose error
  /// exceeds it is refined. A negative error gives the full resolution, a huge one the roots. O(cut).
  [[nodiscard]] MtCut extract(double error) const;
  /// A view-dependent cut (see MtView). Throws InvalidInput for a degenerate camera. O(cut).
  [[nodiscard]] MtCut extract(const MtView& view) const;
  /// The same cuts written into `cut`, reusing its arrays: once they have grown to the largest cut asked for, an
  /// extraction allocates nothing and touches no fresh page (a 1 M-triangle cut writes 26 MB, whose first-touch
  /// page faults cost more than the extraction itself).
  void extract(double error, MtCut& cut) const;
  void extract(const MtView& view, MtCut& cut) const;

  /// Per vertex of the multi-triangulation: the input vertex it is (only after build(); empty from from_data()).
  [[nodiscard]] const std::vector<Index>& vertex_origin() const { return vertex_origin_; }

 private:
  void derive();
  template <typename Needs>
  void extract_where(const Needs& needs, MtCut& cut) const;

  MultiTriangulationData data_;
  std::vector<Index> vertex_origin_;
  std::vector<Index> input_offset_, input_;  // per group, CSR: the clusters it consumes
  std::vector<Index> made_count_;            // per group: clusters it made
  std::vector<Index> roots_;                 // clusters without a consumer
  // Per entry of cluster_vertices: its position. Extraction reads a cluster's positions in one run instead of one
  // cache miss per vertex of a mid-level cluster (whose vertices are spread over the finer levels' ranges).
  std::vector<Vec3> cluster_positions_;
  // Per cluster: how many of its leading vertices are interior (their whole fan lies in it), up to the first
  // singular one. No other cluster of a cut holds them, so extraction appends them without the shared-vertex
  // lookup; build() lists them first.
  std::vector<std::uint8_t> interior_count_;
  std::size_t arcs_ = 0, levels_ = 0, base_faces_ = 0, full_faces_ = 0;
  double base_error_ = 0.0;
  mutable std::vector<std::uint32_t> group_stamp_;   // per group: the extraction that last reached it
  mutable std::vector<Index> group_reached_;         // per group: made clusters reached in that extraction
  mutable std::vector<std::uint32_t> refined_stamp_;  // per group: the extraction that refined it
  // Per vertex: the extraction that last used it (high 32 bits) and its index in that extraction's mesh (low 32
  // bits), in one word so that a lookup costs one cache miss, not two.
  mutable std::vector<std::uint64_t> vertex_slot_;
  mutable std::vector<Index> reached_, stack_;       // extraction scratch: clusters reached, groups to expand
  mutable std::uint32_t epoch_ = 0;
};

}  // namespace meshlod
