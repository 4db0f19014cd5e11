#pragma once

/// Mesh simplification: edge collapse, vertex removal, triangle collapse, clustering and vertex-pair contraction.
///
/// The edge-collapse engine (methods qem and halfedge):
///
///     classify vertices: interior | boundary | complex (non-manifold) | locked
///     Q[v] = sum of area-weighted plane quadrics of v's faces (+ boundary_weight × perpendicular planes on borders)
///            (+ per-vertex attribute quadrics when normal_weight, color_weight or uv_weight > 0)
///     while no stop rule holds:                  // target_faces | target_ratio | max_error | cancelled
///         evaluate every edge (a, b): placement p, error E = Q(p) / weight(Q)  (a mean squared distance)
///         sort the edges by E; limit = 1.5 × E at half the collapses still needed
///         for each edge, cheapest first, while E ≤ limit:
///             skip it if an endpoint died or changed during this pass (it is re-evaluated in the next one)
///             refuse it if it breaks the link condition, flips or degenerates a face, or touches locked vertices
///             collapse removed → kept at p;  Q[kept] += Q[removed];  report to the observer
///     compact the mesh; vertex_origin / face_origin give each output element's input index
///
/// References: M. Garland, P. Heckbert, "Surface simplification using quadric error metrics", SIGGRAPH 1997;
/// T. Dey et al., "Topology preserving edge contraction", 1999 (link condition);
/// A. Kapoulkine, meshoptimizer (vertex-kind legality table, error normalisation);
/// H. Hoppe, "New quadric metric for simplifying meshes with appearance attributes", IEEE Visualization 1999.

#include <array>
#include <cstddef>
#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Which simplification algorithm runs. Every method shares SimplifySettings' stop rules and SimplifyResult.
enum class SimplifyMethod {
  /// Edge collapse ordered by Garland–Heckbert quadric error, the kept vertex moved to the quadric's optimum
  /// (3×3 solve; on a singular system the best point of the edge segment).
  qem,
  /// Half-edge collapse: the same engine, but the kept vertex stays at its input position (the better direction
  /// of each edge is chosen). The output's positions are a subset of the input's.
  halfedge,
  /// Vertex clustering on a uniform grid of cubic cells (Rossignac–Borrel 1993; Lindstrom 2000): every cell's
  /// vertices merge into one representative (see cluster_representative); faces over fewer than three cells are
  /// dropped, and of duplicate faces (either orientation) the first in input order is kept. With a face target
  /// the cell size is searched until the output is within 1 % of it (StopReason::no_legal_collapse if no grid
  /// gets that close); with max_error the cell size is max_error / √3. `error` is the per-cell bound, the cell
  /// diagonal. Topology is not preserved; locked vertices stay as cells of their own; per-vertex attributes are
  /// averaged per cell; preserve_boundary and the observer's per-collapse callbacks are not used. O(V + F) per
  /// search pass (usually fewer than 10 passes).
  cluster,
  /// Schroeder–Zarge–Lorensen decimation (1992): vertices are classified (simple, boundary, interior edge,
  /// corner, complex) and removed in order of their distance to the average plane of their ring (simple) or to
  /// the line of their two boundary or feature neighbours (boundary, interior edge); the hole is retriangulated by
  /// recursive loop splitting. Corner and complex vertices stay. See SimplifySettings::feature_angle.
  vertex_removal,
  /// Triangle collapse (Hamann 1994): a whole triangle merges into one point (the minimiser of its three
  /// vertices' summed quadrics), smallest curvature-weighted area first; removes two vertices and four faces
  /// (fewer at a boundary) per operation.
  triangle_collapse,
  /// Vertex-pair contraction (Garland–Heckbert 1997, QSlim): the pairs are the edges plus the vertices closer than
  /// SimplifySettings::pair_distance, so separate parts merge and small holes and handles close; each pair's
  /// quadric-optimal point (the pair's best point on their segment when singular) prices it, cheapest first.
  /// A contraction moves one vertex onto the other in all its faces and removes the faces that become degenerate
  /// or duplicated (a face and its reverse both go, a same-orientation copy once). Pairs closer than
  /// pair_distance may change the topology: genus, components and manifoldness may change. Farther pairs (all of
  /// them when pair_distance = 0: edges only) must pass the link condition, so the topology stays as with qem.
  /// A contraction turning a face's normal by more than 90° is refused. Corner attributes are dropped.
  pair,
};

/// How SimplifyMethod::cluster places each cell's representative vertex.
enum class ClusterRepresentative {
  /// Lindstrom's quadric-optimal point: the minimiser of the summed area-weighted plane quadrics of the faces
  /// touching the cell (pseudo-inverse about the cell mean, so a singular system falls back to the mean), clamped
  /// to the cell. The output vertex's birth index is the cell's input vertex nearest to it.
  quadric,
  /// Rossignac–Borrel grading: the cell's input vertex of highest grade, incident area × (1 + 10 × (1 − the
  /// smallest cosine between an incident face normal and the vertex normal)). Positions stay input positions.
  graded,
};

/// Why simplify() stopped.
enum class StopReason {
  target_faces,       ///< the face count reached SimplifySettings::target_faces
  target_ratio,       ///< the face count reached target_ratio × input faces
  max_error,          ///< the next collapse would exceed SimplifySettings::max_error
  no_legal_collapse,  ///< every remaining collapse is refused by a filter (topology, flips, locks, boundary)
  cancelled,          ///< the progress callback returned false
};

/// The kind of filter that refused a candidate collapse (index into SimplifyResult::rejected).
enum class RejectReason {
  flip,            ///< a face would turn over (against its current normal or the input surface's normal, or in UV)
  degenerate,      ///< a face would become a sliver below SimplifySettings::min_triangle_quality
  link_condition,  ///< the collapse would change the topology (pinch, close a hole, create a non-manifold edge)
  boundary,        ///< preserve_boundary forbids moving a boundary vertex
  locked,          ///< both endpoints are locked (or non-manifold, which the engine treats as locked)
  observer,        ///< SimplifyObserver::allow_collapse returned false
  seam,            ///< the collapse would move a UV or normal seam or a material border off its polyline
  count_,
};

/// Options of simplify(). Aggregate: use designated initializers, e.g.
/// `simplify(mesh, {.target_ratio = 0.1, .max_error = 1e-3})`.
///
/// Stop rules: the simplifier stops at the first of target_faces, target_ratio and max_error to be reached. When
/// neither target_faces nor target_ratio is set, target_ratio = 0.5 is used.
struct SimplifySettings {
  SimplifyMethod method = SimplifyMethod::qem;

  /// Stop when the face count would drop below this. 0 = unset. A collapse removes two faces (one on a boundary),
  /// so a closed mesh ends at target_faces or target_faces + 1; it never goes below the target.
  std::size_t target_faces = 0;
  /// Stop when the face count would drop below target_ratio × input faces (rounded). 0 = unset; range (0, 1].
  double target_ratio = 0.0;
  /// Stop before the first collapse whose error exceeds this. Unit: relative to the input's bounding-box diagonal,
  /// or the mesh's length unit when error_is_absolute. The error of a collapse is the RMS distance of the new
  /// position to the (area-weighted) planes of the input faces merged into it. Infinity = unset.
  double max_error = std::numeric_limits<double>::infinity();
  bool error_is_absolute = false;

  /// Boundary vertices are never moved nor removed (the boundary polyline is kept exactly).
  bool preserve_boundary = false;
  /// Weight of the perpendicular-plane quadrics added along boundary edges, relative to the face quadrics
  /// (a boundary edge of length l gets weight boundary_weight × l²). 0 lets borders erode freely.
  double boundary_weight = 10.0;
  /// qem: place each collapsed edge's vertex where the faces around the edge keep their enclosed volume
  /// (Lindstrom–Turk's volume constraint), as near the quadric's optimum as that allows; the cost stays the quadric
  /// error there. Lowers the mean distance to the input (docs/BENCHMARKS.md).
  bool preserve_volume = false;
  /// Vertices that must keep their position and stay in the output. Empty, or one entry per input vertex.
  std::vector<bool> locked_vertices{};

  /// qem and halfedge: set each pass limit as if the run went on to no faces, so the collapse order does not depend
  /// on the target: a run to N faces applies exactly the first collapses of any longer run (the prefix a progressive
  /// mesh records). Off by default: the limit counted from the target is finer near it (measured on bunny00 at 1 %:
  /// mean error 2.4 % and Hausdorff 10 % lower with it off, same speed; docs/BENCHMARKS.md).
  bool target_independent_order = false;

  /// A collapse is refused if a changed face's quality 4√3·area / Σ edge² (1 for an equilateral triangle, 0 for a
  /// degenerate one) falls below this and below its quality before the collapse. Range [0, 1).
  double min_triangle_quality = 0.05;

  /// qem and halfedge: weights of the per-vertex attributes (IndexedMesh::normals, colors, uvs) in the error
  /// metric (Hoppe 1999's attribute quadrics). An attribute difference of 1 (between unit normals, colour channels
  /// in [0, 1], UV coordinates) costs as much as a distance of weight × the bounding-box diagonal, so the
  /// collapse order, the placement and `error` (and max_error) then measure geometry and attributes together.
  /// Where qem moves a vertex its attributes are set to the metric's optimum (normals renormalised, colours
  /// clamped to [0, 1]); halfedge keeps input values. 0 (the default) leaves the attributes out of the metric and
  /// carries the kept vertex's values, as without attributes. Ignored by the other methods and for attributes the
  /// mesh does not have; corner attributes are not weighted (their seams are kept, see simplify()). Range [0, ∞).
  /// Useful values: 0.001–0.01 (on scanned meshes at 10 % of the faces, 0.003–0.01 keeps colour borders sharp for
  /// 10–75 % more mean geometric error; docs/BENCHMARKS.md).
  double normal_weight = 0.0;
  double color_weight = 0.0;
  double uv_weight = 0.0;

  /// Called about every 1 % of the work with the fraction done in [0, 1]; returning false stops the simplifier
  /// (StopReason::cancelled) with a valid, partly simplified mesh. May be empty.
  std::function<bool(double)> progress{};

  /// SimplifyMethod::vertex_removal only: an interior edge whose faces' normals differ by more than this many
  /// degrees is a feature edge (a vertex on two is an interior-edge vertex, on one or more than two a corner,
  /// which is never removed). Range [0, 180]; 180 = no feature edges.
  double feature_angle = 30.0;

  /// SimplifyMethod::pair only: non-edge vertex pairs closer than this are contraction candidates, and only pairs
  /// closer than this may change the topology. Unit: relative to the input's bounding-box diagonal, or the mesh's
  /// length unit when error_is_absolute (as max_error). 0 = edges only. The pair count grows with the number of
  /// vertices within this distance of each other (O(V · k) for k vertices per ball). Range [0, ∞).
  double pair_distance = 0.0;

  /// SimplifyMethod::cluster only: how each cell's representative is chosen.
  ClusterRepresentative cluster_representative = ClusterRepresentative::quadric;

  /// Worker threads for the edge-evaluation sweeps and, on meshes of more than 65 536 vertices, the collapse
  /// loop's block phase (qem and halfedge, above 16 384 faces; with an observer or corner attributes the blocks run
  /// on the calling thread); 0 = all hardware threads. The output does not depend on this value.
  int threads = 1;
};

/// What simplify() did.
struct SimplifyResult {
  std::size_t input_vertices = 0;  ///< vertices referenced by the input's faces
  std::size_t input_faces = 0;
  std::size_t output_vertices = 0;
  std::size_t output_faces = 0;
  /// Operations applied: collapses; for vertex_removal, vertices removed; for triangle_collapse, two per triangle
  /// (it is reported as two edge collapses).
  std::size_t collapses = 0;
  /// Candidate collapses refused, by RejectReason. A candidate may be refused once per pass (it is re-examined in
  /// the next pass, when its neighbourhood may have changed). Refusals by vertex kind
  /// (locked, boundary: permanent) are counted once per edge.
  std::array<std::size_t, static_cast<std::size_t>(RejectReason::count_)> rejected{};
  /// Largest error of an applied collapse: relative to the input's bounding-box diagonal, and in mesh units.
  double error = 0.0;
  double error_absolute = 0.0;
  StopReason stop_reason = StopReason::no_legal_collapse;
  double time_ms = 0.0;  ///< wall time of the algorithm (set-up, collapses, compaction), excluding validation

  /// Birth indices: the input vertex each output vertex is (its position may have moved), and the input face each
  /// output face is (its corners may have been replaced by the vertices they collapsed into).
  std::vector<Index> vertex_origin;
  std::vector<Index> face_origin;

  [[nodiscard]] std::size_t rejected_by(RejectReason r) const { return rejected[static_cast<std::size_t>(r)]; }
};

/// One applied edge collapse, in input indices (vertex and face ids are stable during the run: the kept vertex
/// keeps its input index, surviving faces keep theirs). A triangle collapse (a, b, c) → p is reported as the two
/// collapses b → a and c → a. A vertex removal has kept = kInvalidIndex and new_position = removed_position; its
/// retriangulated faces reuse the ids of the ring's faces, and removed_faces are the ids left over.
struct CollapseRecord {
  Index kept = kInvalidIndex;     ///< the vertex that stays
  Index removed = kInvalidIndex;  ///< the vertex that disappears
  Vec3 kept_position_before;      ///< kept's position before the collapse
  Vec3 removed_position;          ///< removed's position before the collapse
  Vec3 new_position;              ///< kept's position after the collapse
  double error = 0.0;             ///< the collapse's error, relative to the bounding-box diagonal
  std::span<const Index> removed_faces;  ///< faces deleted (1 or 2); valid only during the callback
};

/// Receives the simplifier's events, so that progressive meshes, LOD chains or logging can be built on top without
/// the simplifier knowing them. All callbacks run on the calling thread, in collapse order.
struct SimplifyObserver {
  virtual ~SimplifyObserver() = default;
  /// Before the first collapse, with the input as given.
  virtual void on_start(const IndexedMesh& /*input*/) {}
  /// An extra filter: return false to refuse the collapse (counted as RejectReason::observer).
  virtual bool allow_collapse(Index /*kept*/, Index /*removed*/, const Vec3& /*new_position*/) { return true; }
  /// After each applied collapse.
  virtual void on_collapse(const CollapseRecord& /*record*/) {}
  /// After compaction, with the final result (vertex_origin and face_origin set).
  virtual void on_finish(const SimplifyResult& /*result*/) {}
};

/// Simplifies a triangle mesh in place.
///
/// Polygon meshes are triangulated first. Per-vertex attributes (normals, colors, uvs, channels) and face materials
/// are carried to the surviving vertices and faces; with qem and halfedge, normals, colors and uvs also enter the
/// error metric when their weight is positive (SimplifySettings::normal_weight, color_weight, uv_weight). Corner
/// (wedge) attributes — corner_uvs, corner_normals — are carried by qem and halfedge: seams (edges where the corners
/// of the two faces differ, or the materials do) are kept like a boundary (a seam vertex moves only along its seam,
/// seam corners never move), no UV triangle turns over, and where qem moves a vertex its corners get the attributes
/// interpolated at the new position (halfedge keeps input values); the other methods drop them.
/// Vertices no face uses are dropped. Non-manifold vertices are kept fixed; the topology of the manifold part
/// (Euler characteristic, genus, boundary loops, no new non-manifold edge) is preserved — except by cluster, and by
/// pair with pair_distance > 0, which may change it. Deterministic.
///
/// Throws InvalidInput if the mesh is inconsistent (see check_consistent), a setting is out of range, or
/// locked_vertices has the wrong size. "Target not reached" is not an error: see SimplifyResult::stop_reason.
/// Complexity: O(F log F) time, O(V + F) memory.
SimplifyResult simplify(IndexedMesh& mesh, const SimplifySettings& settings = {}, SimplifyObserver* observer = nullptr);

}  // namespace meshlod
