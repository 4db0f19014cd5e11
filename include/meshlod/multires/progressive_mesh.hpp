#pragma once

/// Progressive meshes (Hoppe 1996): a coarse base mesh plus the vertex splits that invert the simplifier's
/// collapses, so that any level of detail between the base and the full mesh can be reached incrementally.
///
///     build:   simplify(copy of input) with an observer recording every collapse (kept, removed, faces)
///              base      = the simplified mesh (vertices and faces in simplify()'s output order)
///              split i   = collapse n-1-i reversed: it creates vertex base_vertices+i and faces
///                          face_count(i) .. face_count(i+1)-1, and re-points an explicit list of corners
///                          from the split vertex to the new one
///     refine:  copy the new faces' corners, set the re-pointed corners, append the vertex     O(1) amortised
///     coarsen: set the re-pointed corners back, drop the faces and the vertex                  O(1) amortised
///
/// Vertex and face ids are stable across levels: level k uses vertices [0, vertex_count(k)) and faces
/// [0, face_count(k)), so a level is a prefix of the arrays and refining never moves existing elements.
///
/// Reference: H. Hoppe, "Progressive meshes", SIGGRAPH 1996.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/simplify/simplify.hpp"

namespace meshlod {

/// Options of ProgressiveMesh::build().
struct ProgressiveMeshSettings {
  /// The simplification whose collapses are recorded. Its stop rule sets the base mesh (by default: simplify as
  /// far as the topology allows). The default method is halfedge, so that every vertex keeps its input position
  /// (with qem the split vertex moves, and each split also records the two positions of the kept vertex).
  SimplifySettings simplify{.method = SimplifyMethod::halfedge, .target_faces = 1};
};

/// A mesh between two levels whose vertex positions interpolate: geomorph(t) = (1 − t)·coarse + t·fine.
/// `fine` has the finer level's connectivity; at t = 0 every vertex sits at the position, in the coarser level,
/// of the vertex it collapses into (its faces that do not exist in the coarser level are then degenerate).
struct Geomorph {
  IndexedMesh fine;                    ///< the finer level (positions = the t = 1 end)
  std::vector<Vec3> coarse_positions;  ///< per vertex of `fine`: its position at the coarser level
  /// The interpolated mesh. Precondition: 0 <= t <= 1 (clamped). O(V + F).
  [[nodiscard]] IndexedMesh at(double t) const;
};

/// A progressive mesh with a current level (the number of vertex splits applied).
class ProgressiveMesh {
 public:
  ProgressiveMesh() = default;

  /// Builds a progressive mesh by recording simplify(input). Polygon meshes are triangulated first.
  /// Per-vertex attributes (normals, colors, uvs) are kept per vertex in the input's values. The current level is
  /// the full resolution. Throws InvalidInput like simplify(), and for SimplifyMethod::vertex_removal (not a
  /// sequence of edge collapses). O(F log F) time, O(V + F) memory.
  [[nodiscard]] static ProgressiveMesh build(const IndexedMesh& input, const ProgressiveMeshSettings& settings = {});

  /// Assembles a progressive mesh from raw arrays (what the .pm reader produces). See the member docs below for
  /// their meaning. Throws InvalidInput when the arrays are inconsistent (sizes, indices out of range, a
  /// re-pointed corner that does not hold the split vertex). The current level is the base.
  struct Data {
    std::size_t base_vertices = 0;
    std::vector<Vec3> base_positions;      ///< positions of the base vertices at the base level
    std::vector<Index> corners;            ///< 3 per face: base faces, then each split's new faces at creation
    std::vector<Index> face_offset;        ///< per level k (splits + 1 entries): faces at level k
    std::vector<Index> split_vertex;       ///< per split: the vertex that is split (< the new vertex)
    std::vector<Vec3> split_position;      ///< per split: the new vertex's position when created
    std::vector<Vec3> kept_fine;           ///< per split, empty when kept vertices never move: split vertex after
    std::vector<Vec3> kept_coarse;         ///< ... and before the split
    std::vector<Index> repoint_offset;     ///< per split + 1: range into repoint_corner
    std::vector<Index> repoint_corner;     ///< corners (3·face + slot) moved from the split vertex to the new one
    std::vector<double> level_error;       ///< per level k: error of level k, relative to the diagonal
  };
  [[nodiscard]] static ProgressiveMesh from_data(Data data);
  [[nodiscard]] const Data& data() const { return data_; }

  // ---- sizes -------------------------------------------------------------------------------------------------
  [[nodiscard]] std::size_t split_count() const { return data_.split_vertex.size(); }
  [[nodiscard]] std::size_t base_vertices() const { return data_.base_vertices; }
  [[nodiscard]] std::size_t base_faces() const { return data_.face_offset.front(); }
  /// Vertices / faces at level k (k splits applied). Precondition: k <= split_count().
  [[nodiscard]] std::size_t vertex_count(std::size_t k) const { return data_.base_vertices + k; }
  [[nodiscard]] std::size_t face_count(std::size_t k) const { return data_.face_offset[k]; }
  /// Error of level k: the largest error of the collapses still applied (splits k .. split_count()-1), relative
  /// to the input's bounding-box diagonal; 0 at full resolution.
  [[nodiscard]] double level_error(std::size_t k) const { return data_.level_error[k]; }

  // ---- choosing a level (all O(log n)) -----------------------------------------------------------------------
  /// The coarsest level with at least `faces` faces (the full level if none; the base if faces <= base_faces()).
  [[nodiscard]] std::size_t level_for_faces(std::size_t faces) const;
  /// The coarsest level with at least `vertices` vertices.
  [[nodiscard]] std::size_t level_for_vertices(std::size_t vertices) const;
  /// The coarsest level whose error is at most `error` (relative to the diagonal).
  [[nodiscard]] std::size_t level_for_error(double error) const;

  // ---- the current level -------------------------------------------------------------------------------------
  [[nodiscard]] std::size_t level() const { return level_; }
  /// Applies up to `count` splits (stops at full resolution); returns how many were applied. O(count) amortised.
  std::size_t refine(std::size_t count = 1);
  /// Undoes up to `count` splits (stops at the base); the exact inverse of refine(). O(count) amortised.
  std::size_t coarsen(std::size_t count = 1);
  /// Refines or coarsens to level k (clamped to split_count()).
  void set_level(std::size_t k);
  /// The current level as an indexed mesh (a copy of the array prefixes). O(V + F).
  [[nodiscard]] IndexedMesh mesh() const;
  /// Raw views of the current level: 3·face_count(level()) corners and vertex_count(level()) positions.
  [[nodiscard]] const Index* corners() const { return corners_.data(); }
  [[nodiscard]] const Vec3* positions() const { return positions_.data(); }

  /// Level k as an indexed mesh, leaving the current level unchanged in effect. O(|k − level()| + V + F).
  [[nodiscard]] IndexedMesh extract(std::size_t k);
  /// A geomorph between levels `coarse` <= `fine` (swapped if given the other way round). O(V + F).
  [[nodiscard]] Geomorph geomorph(std::size_t coarse, std::size_t fine);

  /// Per vertex of the full resolution: the input vertex it is (only after build(); empty from from_data()).
  [[nodiscard]] const std::vector<Index>& vertex_origin() const { return vertex_origin_; }
  /// Per face of the full resolution: the input face it is (only after build()).
  [[nodiscard]] const std::vector<Index>& face_origin() const { return face_origin_; }
  /// The simplifier's result for the recorded run (only after build()).
  [[nodiscard]] const SimplifyResult& simplify_result() const { return simplify_result_; }

 private:
  void reset_to_base();

  Data data_;
  std::vector<Index> vertex_origin_, face_origin_;
  SimplifyResult simplify_result_;
  // Per-vertex attributes of the full resolution, in progressive-mesh order (empty when the input had none).
  std::vector<Vec3> normals_;
  std::vector<Color> colors_;
  std::vector<Vec2> uvs_;
  // The current level.
  std::size_t level_ = 0;
  std::vector<Index> corners_;
  std::vector<Vec3> positions_;
};

}  // namespace meshlod
