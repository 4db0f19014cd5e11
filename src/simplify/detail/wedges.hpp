#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

/// The corner (wedge) attributes of the edge-collapse engine: per internal corner a wedge id, per wedge its UV and
/// normal, per internal face its material. Equal values share one id (an OBJ may repeat a `vt` line), so "same
/// attribute on both sides of an edge" is one integer comparison. An edge whose two faces differ in material, or in
/// the wedge of either endpoint, is a seam edge; seams are what the engine preserves like a boundary. A vertex is on
/// a seam where the edge's faces differ at that vertex (a seam edge can differ at one end only: the tip of a slit,
/// or the edges around a pole whose corners all have their own u).
namespace meshlod::detail {

/// One wedge's values (the members the mesh does not have stay zero).
struct WedgeValue {
  Vec2 uv = Vec2::Zero();
  Vec3 normal = Vec3::Zero();
};

class Wedges {
 public:
  /// Reads mesh.corner_uvs, mesh.corner_normals and mesh.face_materials; `face_old[n]` is the input face of the
  /// engine's face n (its corners 3n..3n+2 follow the input face's order). Inactive when the mesh has none of them.
  void build(const IndexedMesh& mesh, std::span<const Index> face_old);
  /// Writes the corner attributes of the live faces back into mesh (input face order; the values of wedges no live
  /// corner uses are dropped), for simplify()'s compaction to gather.
  void write_back(IndexedMesh& mesh, std::span<const Index> face_old, std::span<const Index> tri) const;

  [[nodiscard]] bool is_active() const { return !corner_.empty() || !material_.empty(); }
  /// True if corners carry values (else only materials make seams).
  [[nodiscard]] bool has_values() const { return !corner_.empty(); }
  [[nodiscard]] bool has_uvs() const { return has_uv_; }

  /// The wedge of vertex v in face f (v must be a corner of f).
  [[nodiscard]] Index at(std::span<const Index> tri, Index f, Index v) const {
    if (corner_.empty()) return 0;
    const Index* t = &tri[3 * f];
    return corner_[3 * f + (t[0] == v ? 0 : (t[1] == v ? 1 : 2))];
  }
  /// True if faces f and g, which share vertex v, agree on material and on the wedge of v.
  [[nodiscard]] bool same_at(std::span<const Index> tri, Index f, Index g, Index v) const {
    return (material_.empty() || material_[f] == material_[g]) && at(tri, f, v) == at(tri, g, v);
  }
  /// Sets the wedge of v in face f.
  void set(std::span<const Index> tri, Index f, Index v, Index wedge) {
    if (corner_.empty()) return;
    const Index* t = &tri[3 * f];
    corner_[3 * f + (t[0] == v ? 0 : (t[1] == v ? 1 : 2))] = wedge;
  }

  [[nodiscard]] const WedgeValue& value(Index wedge) const { return values_[wedge]; }
  /// Appends a wedge with value `v` (normals renormalised) and returns its id.
  Index add(WedgeValue v);
  /// Signed area of the UV triangle of face f with v's wedge replaced by `uv` (pass v = kInvalidIndex for none).
  [[nodiscard]] double uv_area(std::span<const Index> tri, Index f, Index v, const Vec2& uv) const;

 private:
  std::vector<Index> corner_;       // per internal corner (empty: no corner attributes, only materials)
  std::vector<WedgeValue> values_;  // per wedge id
  std::vector<std::int32_t> material_;  // per internal face (empty: no materials)
  bool has_uv_ = false;
  bool has_normal_ = false;
};

/// Blends wedge values: Σ w[i] · value[i] (normals renormalised by Wedges::add).
[[nodiscard]] WedgeValue blend(const WedgeValue& a, const WedgeValue& b, const WedgeValue& c, const Vec3& w);

}  // namespace meshlod::detail
