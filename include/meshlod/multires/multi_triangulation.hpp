#pragma once

/// Multi-triangulation (De Floriani, Puppo, Magillo): a DAG whose nodes are local updates — a fragment of
/// triangles (the floor) replaced by a finer fragment with the same boundary (the top) — built from a half-edge
/// collapse sequence, and selective refinement over it.
///
///     build:    pm = ProgressiveMesh::build(input, halfedge collapses)     (the simplifier's observer records)
///               replay the vertex splits from the base: split i is node i; its floor is the current triangles
///               it re-points, its top those triangles re-pointed plus the faces it creates
///               arc u → w  when w's floor holds a triangle of u's top (u must be applied before w)
///     errors:   error(w) = max( error of w's children,                  (monotone: never below a child's)
///                               over input samples p reaching w's floor: d(p, its floor triangle) + reach(p),
///                               a certified bound on max over q in w's floor of d(q, input) )
///               where input samples (a barycentric grid per input face; every point of the face lies within
///               reach(p) of one) are handed, collapse by collapse in coarsening order, from the top triangles to
///               the nearest floor triangle, and the floor bound comes from a branch and bound with Lipschitz
///               bounds on a subdivision of each floor triangle (within 5 % of the true maximum or 6 levels deep)
///               sphere(w) = bounding sphere of its floor and top, enclosing its children's spheres
///     extract:  a predicate needs(w) that is monotone (a child needs it ⇒ its parents do) selects the nodes;
///               walk from the roots through the children of applied nodes (time linear in the cut);
///               cut = base triangles and tops of applied nodes, minus the floors of applied nodes
///
/// Any parent-closed node set is a valid sequence of local updates whose floor and top share a boundary, so every
/// cut is a conforming (crack-free) triangulation with the input's topology. A cut's error bound is the largest
/// error of a node that removes one of its triangles; it bounds the cut's Hausdorff distance to the input: every
/// point of the input lies within it of the cut (through the sample chain of its owner), every point of the cut
/// within it of the input (through the floor bounds).
///
/// Reference: L. De Floriani, P. Magillo, E. Puppo, "Efficient implementation of multi-triangulations", IEEE
/// Visualization 1998; E. Puppo, "Variable resolution triangulations", CGTA 1998.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/multires/progressive_mesh.hpp"

namespace meshlod {

/// Options of MultiTriangulation::build().
struct MultiTriangulationSettings {
  /// The simplification recorded: its method must be halfedge (every vertex keeps one position, so a triangle's
  /// geometry depends only on its corners). By default as far as the topology allows.
  SimplifySettings simplify{.method = SimplifyMethod::halfedge, .target_faces = 1};
  /// Barycentric grid resolution of the error samples: (n + 1)(n + 2) / 2 samples per triangle, n in [1, 16].
  int samples_per_edge = 4;
};

/// A camera for view-dependent extraction. The predicate: a node is refined when its bounding sphere meets the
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
  IndexedMesh mesh;               ///< the cut's triangles over the vertices they use
  std::vector<Index> vertex_id;   ///< per vertex of `mesh`: its vertex in the multi-triangulation
  std::size_t nodes_applied = 0;  ///< updates applied
  /// The largest error of a node that removes one of the cut's triangles (0 at full resolution): a bound on the
  /// cut's Hausdorff distance to the input, relative to the input's bounding-box diagonal and in mesh units.
  double error_bound = 0.0;
  double error_bound_absolute = 0.0;
};

/// The raw arrays of a multi-triangulation (what the MT file stores; docs/FORMATS.md).
struct MultiTriangulationData {
  /// The vertex splits in progressive-mesh form (kept_fine / kept_coarse empty; level_error derived).
  ProgressiveMesh::Data splits;
  std::vector<double> node_error;  ///< per split: error(w) in mesh units, non-increasing along every arc
  double diagonal = 0.0;           ///< the input's bounding-box diagonal, the unit of relative errors
};

/// A multi-triangulation with its DAG in flat arrays.
class MultiTriangulation {
 public:
  MultiTriangulation() = default;

  /// Builds the multi-triangulation of simplify(input) with half-edge collapses. Polygon meshes are triangulated
  /// first; attributes are dropped (geometry only). Throws InvalidInput like simplify(), for a method other than
  /// halfedge, or samples_per_edge out of range. O(F log F + F · samples) time.
  [[nodiscard]] static MultiTriangulation build(const IndexedMesh& input, const MultiTriangulationSettings& settings = {});

  /// Assembles a multi-triangulation from raw arrays (what the MT reader produces). Throws InvalidInput when
  /// they are inconsistent (see ProgressiveMesh::from_data), when an error is negative or not finite, or when
  /// errors grow along an arc. O(T).
  [[nodiscard]] static MultiTriangulation from_data(MultiTriangulationData data);
  [[nodiscard]] const MultiTriangulationData& data() const { return data_; }

  // ---- sizes -------------------------------------------------------------------------------------------------
  [[nodiscard]] std::size_t node_count() const { return data_.node_error.size(); }
  [[nodiscard]] std::size_t arc_count() const { return child_.size(); }
  [[nodiscard]] std::size_t vertex_count() const { return positions_.size(); }
  /// Triangles of the DAG: the base's plus every node's top.
  [[nodiscard]] std::size_t triangle_count() const { return remover_.size(); }
  [[nodiscard]] std::size_t base_faces() const { return data_.splits.face_offset.front(); }
  [[nodiscard]] std::size_t full_faces() const { return data_.splits.face_offset.back(); }
  /// error(w) of node w in mesh units. Precondition: w < node_count().
  [[nodiscard]] double node_error(std::size_t w) const { return data_.node_error[w]; }
  [[nodiscard]] double diagonal() const { return data_.diagonal; }
  /// Bounding sphere of node w (encloses its floor, its top and its descendants).
  [[nodiscard]] Vec3 node_center(std::size_t w) const { return center_[w]; }
  [[nodiscard]] double node_radius(std::size_t w) const { return radius_[w]; }

  // ---- selective refinement (not safe to call concurrently on one object: they share a work array) --------------
  /// The coarsest cut whose error bound is at most `error` (relative to the diagonal): every node whose error
  /// exceeds it is applied. A negative error gives the full resolution, a huge one the base. O(cut).
  [[nodiscard]] MtCut extract(double error) const;
  /// A view-dependent cut (see MtView). Throws InvalidInput for a degenerate camera. O(cut).
  [[nodiscard]] MtCut extract(const MtView& view) const;

  /// Per vertex of the multi-triangulation: the input vertex it is (only after build(); empty from from_data()).
  [[nodiscard]] const std::vector<Index>& vertex_origin() const { return vertex_origin_; }

 private:
  void derive_dag();
  template <typename Needs>
  MtCut extract_where(const Needs& needs) const;

  MultiTriangulationData data_;
  std::vector<Index> vertex_origin_;
  std::vector<Vec3> positions_;            // base vertices, then one per split
  // Triangles: base faces first, then each node's top, contiguous (top_offset_).
  std::vector<std::array<Index, 3>> triangle_;
  std::vector<Index> remover_;             // node whose floor holds the triangle; kInvalidIndex: none
  std::vector<Index> top_offset_;          // per node + 1
  std::vector<Index> child_offset_, child_;    // children of each node (arcs), CSR
  std::vector<Index> parent_offset_, parent_;  // the same arcs by their head
  std::vector<Index> roots_;               // nodes without a parent node
  std::vector<Vec3> center_;
  std::vector<double> radius_;
  mutable std::vector<std::uint32_t> stamp_;  // per node: the extraction that applied it
  mutable std::vector<std::uint32_t> vertex_stamp_;  // per vertex: the extraction that used it
  mutable std::vector<Index> vertex_map_;             // per vertex: its index in that extraction's mesh
  mutable std::uint32_t epoch_ = 0;
};

}  // namespace meshlod
