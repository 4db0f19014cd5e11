#include "simplify/detail/wedges.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <numeric>

namespace meshlod::detail {
namespace {

// Canonical ids of a value array: equal bit patterns share one id, the group's smallest index (sorting bits, not
// doubles, so a NaN from a bad file cannot break the ordering).
template <std::size_t N, typename T>
std::vector<Index> canonical_ids(const std::vector<T>& values) {
  using Key = std::array<std::uint64_t, N>;
  std::vector<Key> keys(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (std::size_t k = 0; k < N; ++k) keys[i][k] = std::bit_cast<std::uint64_t>(static_cast<double>(values[i][k]));
  }
  std::vector<Index> order(values.size());
  std::iota(order.begin(), order.end(), Index{0});
  std::sort(order.begin(), order.end(), [&](Index a, Index b) { return keys[a] < keys[b] || (keys[a] == keys[b] && a < b); });
  std::vector<Index> ids(values.size());
  for (std::size_t i = 0; i < order.size(); ++i) {
    const bool same = i > 0 && keys[order[i]] == keys[order[i - 1]];
    ids[order[i]] = same ? ids[order[i - 1]] : order[i];  // the smallest index of the group
  }
  return ids;
}

}  // namespace

void Wedges::build(const IndexedMesh& mesh, std::span<const Index> face_old) {
  has_uv_ = !mesh.corner_uvs.empty();
  has_normal_ = !mesh.corner_normals.empty();
  const std::size_t nf = face_old.size();
  // One material everywhere makes no border: leave the engine's attribute-free path untouched.
  const auto& m = mesh.face_materials;
  if (!m.empty() && std::any_of(m.begin(), m.end(), [&](std::int32_t x) { return x != m.front(); })) {
    material_.resize(nf);
    for (std::size_t n = 0; n < nf; ++n) material_[n] = mesh.face_materials[face_old[n]];
  }
  if (!has_uv_ && !has_normal_) return;

  const std::vector<Index> uv_id = has_uv_ ? canonical_ids<2>(mesh.corner_uvs.values) : std::vector<Index>{};
  const std::vector<Index> n_id = has_normal_ ? canonical_ids<3>(mesh.corner_normals.values) : std::vector<Index>{};
  // A wedge is a pair (canonical UV, canonical normal); number the pairs in input corner order.
  const std::size_t corners = mesh.indices.size();
  std::vector<std::uint64_t> pair(corners);
  for (std::size_t c = 0; c < corners; ++c) {
    const std::uint64_t u = has_uv_ ? uv_id[mesh.corner_uvs.indices[c]] : 0;
    const std::uint64_t n = has_normal_ ? n_id[mesh.corner_normals.indices[c]] : 0;
    pair[c] = (u << 32) | n;
  }
  std::vector<Index> order(corners);
  std::iota(order.begin(), order.end(), Index{0});
  std::sort(order.begin(), order.end(), [&](Index a, Index b) { return pair[a] < pair[b] || (pair[a] == pair[b] && a < b); });
  std::vector<Index> wedge_of_corner(corners);
  values_.clear();
  for (std::size_t i = 0; i < corners; ++i) {
    const Index c = order[i];
    if (i == 0 || pair[c] != pair[order[i - 1]]) {
      WedgeValue v;
      if (has_uv_) v.uv = mesh.corner_uvs.at_corner(c);
      if (has_normal_) v.normal = mesh.corner_normals.at_corner(c);
      values_.push_back(v);
    }
    wedge_of_corner[c] = static_cast<Index>(values_.size() - 1);
  }
  corner_.resize(3 * nf);
  for (std::size_t n = 0; n < nf; ++n) {
    for (int k = 0; k < 3; ++k) corner_[3 * n + k] = wedge_of_corner[3 * face_old[n] + k];
  }
}

void Wedges::write_back(IndexedMesh& mesh, std::span<const Index> face_old, std::span<const Index> tri) const {
  if (corner_.empty()) return;
  std::vector<Index> out_id(values_.size(), kInvalidIndex);
  std::vector<Index> indices(mesh.indices.size(), 0);
  std::vector<Vec2> uvs;
  std::vector<Vec3> normals;
  // Live faces in input order, so the value order is the same whatever the engine's internal order.
  std::vector<Index> internal_of_input(mesh.indices.size() / 3, kInvalidIndex);
  for (std::size_t n = 0; n < face_old.size(); ++n) {
    if (tri[3 * n] != kInvalidIndex) internal_of_input[face_old[n]] = static_cast<Index>(n);
  }
  for (std::size_t f = 0; f < internal_of_input.size(); ++f) {
    const Index n = internal_of_input[f];
    if (n == kInvalidIndex) continue;
    for (int k = 0; k < 3; ++k) {
      const Index w = corner_[3 * n + k];
      if (out_id[w] == kInvalidIndex) {
        out_id[w] = static_cast<Index>(has_uv_ ? uvs.size() : normals.size());
        if (has_uv_) uvs.push_back(values_[w].uv);
        if (has_normal_) normals.push_back(values_[w].normal);
      }
      indices[3 * f + k] = out_id[w];
    }
  }
  if (has_uv_) mesh.corner_uvs = {std::move(uvs), indices};
  if (has_normal_) mesh.corner_normals = {std::move(normals), std::move(indices)};
}

Index Wedges::add(WedgeValue v) {
  if (has_normal_) {
    const double len = v.normal.norm();
    if (len > 0) v.normal /= len;
  }
  values_.push_back(v);
  return static_cast<Index>(values_.size() - 1);
}

double Wedges::uv_area(std::span<const Index> tri, Index f, Index v, const Vec2& uv) const {
  if (!has_uv_) return 0;
  std::array<Vec2, 3> p;
  for (int k = 0; k < 3; ++k) p[k] = tri[3 * f + k] == v ? uv : values_[corner_[3 * f + k]].uv;
  const Vec2 a = p[1] - p[0], b = p[2] - p[0];
  return 0.5 * (a.x() * b.y() - a.y() * b.x());
}

WedgeValue blend(const WedgeValue& a, const WedgeValue& b, const WedgeValue& c, const Vec3& w) {
  return {w.x() * a.uv + w.y() * b.uv + w.z() * c.uv, w.x() * a.normal + w.y() * b.normal + w.z() * c.normal};
}

}  // namespace meshlod::detail
