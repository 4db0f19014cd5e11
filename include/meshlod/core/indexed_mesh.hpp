#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "meshlod/core/types.hpp"

namespace meshlod {

/// A per-vertex scalar channel with a name (PLY "quality", "confidence", a curvature written by meshlod).
struct NamedChannel {
  std::string name;
  std::vector<float> values;  ///< one per vertex
};

/// An attribute stored per corner through an index: corner c of the mesh uses values[indices[c]].
/// This is OBJ's v/vt/vn model; it lets UV and normal seams survive a round trip without splitting positions.
template <typename T>
struct CornerAttribute {
  std::vector<T> values;
  std::vector<Index> indices;  ///< one per corner (size == IndexedMesh::indices.size()) or empty

  [[nodiscard]] bool empty() const { return indices.empty(); }
  [[nodiscard]] const T& at_corner(std::size_t corner) const { return values[indices[corner]]; }
};

/// The interchange mesh: what readers produce, writers consume and algorithms take.
///
/// Faces are stored corner after corner in `indices`. When `face_offsets` is empty every face is a triangle and
/// face f owns corners 3f, 3f+1, 3f+2; otherwise face f owns corners face_offsets[f] .. face_offsets[f+1]-1
/// (polygons, kept only when a reader is asked to keep them or an algorithm produces them).
/// Optional attributes are either empty or have exactly one entry per vertex / corner / face.
struct IndexedMesh {
  std::vector<Vec3> positions;
  std::vector<Index> indices;
  std::vector<Index> face_offsets;  ///< empty: triangles only; else size face_count()+1, starts at 0

  // Per-vertex attributes.
  std::vector<Vec3> normals;
  std::vector<Color> colors;
  std::vector<Vec2> uvs;
  std::vector<NamedChannel> channels;

  // Per-corner (wedge) attributes.
  CornerAttribute<Vec3> corner_normals;
  CornerAttribute<Vec2> corner_uvs;

  // Per-face attributes.
  std::vector<std::int32_t> face_materials;  ///< index into material_names
  std::vector<std::string> material_names;

  [[nodiscard]] std::size_t vertex_count() const { return positions.size(); }
  [[nodiscard]] std::size_t face_count() const {
    return face_offsets.empty() ? indices.size() / 3 : face_offsets.size() - 1;
  }
  [[nodiscard]] bool is_triangle_mesh() const { return face_offsets.empty(); }
  [[nodiscard]] std::size_t face_begin(std::size_t f) const { return face_offsets.empty() ? 3 * f : face_offsets[f]; }
  [[nodiscard]] std::size_t face_size(std::size_t f) const {
    return face_offsets.empty() ? 3 : face_offsets[f + 1] - face_offsets[f];
  }
  /// The corners of face f. Precondition: f < face_count().
  [[nodiscard]] std::span<const Index> face(std::size_t f) const {
    return {indices.data() + face_begin(f), face_size(f)};
  }
  /// Triangle t of a triangle mesh. Precondition: is_triangle_mesh() and t < face_count().
  [[nodiscard]] std::array<Index, 3> triangle(std::size_t t) const {
    return {indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
  }
  /// Appends a triangle (valid only while the mesh is a triangle mesh).
  void add_triangle(Index a, Index b, Index c) { indices.insert(indices.end(), {a, b, c}); }

  [[nodiscard]] BoundingBox bounding_box() const;
};

/// Checks the structural invariants: every index below vertex_count(), face_offsets monotone with faces of at
/// least 3 corners, attributes either empty or sized one per element, no NaN or infinite position.
/// Throws InvalidInput naming the first violation. O(V + corners).
void check_consistent(const IndexedMesh& mesh);

/// Splits every polygon into triangles in its best-fit plane: a fan from its first corner when it is convex (or has
/// more than 256 corners), ear clipping otherwise. Corner attributes and face materials are carried; a triangle mesh
/// is returned unchanged. O(corners) for convex polygons.
void triangulate(IndexedMesh& mesh);

/// The mesh itself when it is a triangle mesh; otherwise `storage` receives a triangulated copy of its positions and
/// faces (attributes dropped) and is returned. Lets code that only needs geometry accept polygon meshes without
/// copying triangle meshes.
[[nodiscard]] const IndexedMesh& as_triangle_mesh(const IndexedMesh& mesh, IndexedMesh& storage);

}  // namespace meshlod
