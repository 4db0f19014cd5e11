#include "meshlod/simplify/simplify.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "simplify/detail/edge_collapse.hpp"
#include "simplify/detail/pair_contraction.hpp"
#include "simplify/detail/triangle_collapse.hpp"
#include "simplify/detail/vertex_clustering.hpp"
#include "simplify/detail/vertex_removal.hpp"

namespace meshlod {
namespace {

void validate(const IndexedMesh& mesh, const SimplifySettings& s) {
  check_consistent(mesh);
  if (!(s.target_ratio >= 0.0 && s.target_ratio <= 1.0)) {
    throw InvalidInput(fmt::format("target_ratio must be in [0, 1], got {}", s.target_ratio));
  }
  if (!(s.max_error >= 0.0)) throw InvalidInput(fmt::format("max_error must be >= 0, got {}", s.max_error));
  if (!(s.boundary_weight >= 0.0) || !std::isfinite(s.boundary_weight)) {
    throw InvalidInput(fmt::format("boundary_weight must be finite and >= 0, got {}", s.boundary_weight));
  }
  if (!(s.min_triangle_quality >= 0.0 && s.min_triangle_quality < 1.0)) {
    throw InvalidInput(fmt::format("min_triangle_quality must be in [0, 1), got {}", s.min_triangle_quality));
  }
  if (!(s.feature_angle >= 0.0 && s.feature_angle <= 180.0)) {
    throw InvalidInput(fmt::format("feature_angle must be in [0, 180] degrees, got {}", s.feature_angle));
  }
  if (!(s.pair_distance >= 0.0) || !std::isfinite(s.pair_distance)) {
    throw InvalidInput(fmt::format("pair_distance must be finite and >= 0, got {}", s.pair_distance));
  }
  for (const auto& [name, w] : {std::pair{"normal_weight", s.normal_weight}, std::pair{"color_weight", s.color_weight},
                                std::pair{"uv_weight", s.uv_weight}}) {
    if (!(w >= 0.0) || !std::isfinite(w)) throw InvalidInput(fmt::format("{} must be finite and >= 0, got {}", name, w));
  }
  if (!s.locked_vertices.empty() && s.locked_vertices.size() != mesh.vertex_count()) {
    throw InvalidInput(fmt::format("locked_vertices has {} entries, expected 0 or one per vertex ({})",
                                   s.locked_vertices.size(), mesh.vertex_count()));
  }
}

detail::StopRule resolve_stop_rule(const IndexedMesh& mesh, const SimplifySettings& s) {
  detail::StopRule rule;
  const std::size_t faces = mesh.face_count();
  const bool has_error = std::isfinite(s.max_error);
  double ratio = s.target_ratio;
  if (s.target_faces == 0 && ratio == 0.0 && !has_error) ratio = 0.5;

  const std::size_t from_ratio =
      ratio > 0.0 ? static_cast<std::size_t>(std::llround(ratio * static_cast<double>(faces))) : 0;
  if (s.target_faces > 0 && (ratio == 0.0 || s.target_faces >= from_ratio)) {
    rule.target_faces = s.target_faces;
    rule.target_reason = StopReason::target_faces;
  } else {
    rule.target_faces = from_ratio;
    rule.target_reason = StopReason::target_ratio;
  }
  const double diagonal = mesh.bounding_box().diagonal();
  rule.diagonal = diagonal > 0 ? diagonal : 1.0;
  rule.max_error_absolute = s.error_is_absolute ? s.max_error : s.max_error * rule.diagonal;
  return rule;
}

template <typename T>
void gather(std::vector<T>& values, const std::vector<Index>& origin) {
  if (values.empty()) return;
  std::vector<T> out;
  out.reserve(origin.size());
  for (const Index v : origin) out.push_back(values[v]);
  values.swap(out);
}

// The corners of the surviving faces (an attribute whose values the method kept current), else nothing.
template <typename T>
void gather_corners(CornerAttribute<T>& a, const std::vector<Index>& face_origin, bool keep) {
  if (!keep || a.empty()) {
    a = {};
    return;
  }
  std::vector<Index> out;
  out.reserve(3 * face_origin.size());
  for (const Index f : face_origin) out.insert(out.end(), a.indices.begin() + 3 * f, a.indices.begin() + 3 * f + 3);
  a.indices.swap(out);
}

// Removes deleted faces and unused vertices; fills the birth indices; carries per-vertex and per-face attributes,
// and the corner attributes when the method maintained them (else they are dropped).
void compact(IndexedMesh& mesh, SimplifyResult& result, bool keep_corners) {
  const std::size_t nv = mesh.vertex_count();
  const std::size_t nf = mesh.indices.size() / 3;
  std::vector<Index> remap(nv, kInvalidIndex);
  result.face_origin.clear();
  for (std::size_t f = 0; f < nf; ++f) {
    if (mesh.indices[3 * f] == kInvalidIndex) continue;
    result.face_origin.push_back(static_cast<Index>(f));
    for (int k = 0; k < 3; ++k) remap[mesh.indices[3 * f + k]] = 0;
  }
  result.vertex_origin.clear();
  for (std::size_t v = 0; v < nv; ++v) {
    if (remap[v] == kInvalidIndex) continue;
    remap[v] = static_cast<Index>(result.vertex_origin.size());
    result.vertex_origin.push_back(static_cast<Index>(v));
  }
  std::vector<Index> indices;
  indices.reserve(3 * result.face_origin.size());
  for (const Index f : result.face_origin) {
    for (int k = 0; k < 3; ++k) indices.push_back(remap[mesh.indices[3 * f + k]]);
  }
  mesh.indices.swap(indices);

  gather(mesh.positions, result.vertex_origin);
  gather(mesh.normals, result.vertex_origin);
  gather(mesh.colors, result.vertex_origin);
  gather(mesh.uvs, result.vertex_origin);
  for (NamedChannel& c : mesh.channels) gather(c.values, result.vertex_origin);
  gather(mesh.face_materials, result.face_origin);
  gather_corners(mesh.corner_uvs, result.face_origin, keep_corners);
  gather_corners(mesh.corner_normals, result.face_origin, keep_corners);

  result.output_vertices = mesh.vertex_count();
  result.output_faces = mesh.face_count();
}

std::size_t referenced_vertices(const IndexedMesh& mesh) {
  std::vector<std::uint8_t> used(mesh.vertex_count(), 0);  // bytes, not vector<bool>: 0.4 ms -> 0.1 on bunny00
  for (const Index i : mesh.indices) used[i] = 1;
  return static_cast<std::size_t>(std::count(used.begin(), used.end(), std::uint8_t{1}));
}

}  // namespace

SimplifyResult simplify(IndexedMesh& mesh, const SimplifySettings& settings, SimplifyObserver* observer) {
  validate(mesh, settings);
  if (!mesh.is_triangle_mesh()) triangulate(mesh);

  const auto start = std::chrono::steady_clock::now();
  SimplifyResult result;
  result.input_faces = mesh.face_count();
  result.input_vertices = referenced_vertices(mesh);
  const detail::StopRule rule = resolve_stop_rule(mesh, settings);
  if (observer) observer->on_start(mesh);

  switch (settings.method) {
    case SimplifyMethod::qem:
      detail::collapse_edges(mesh, settings, rule, detail::Placement::optimal, observer, result);
      break;
    case SimplifyMethod::halfedge:
      detail::collapse_edges(mesh, settings, rule, detail::Placement::endpoint, observer, result);
      break;
    case SimplifyMethod::cluster:
      detail::cluster_vertices(mesh, settings, rule, result);  // compacts its own output
      break;
    case SimplifyMethod::vertex_removal:
      detail::remove_vertices(mesh, settings, rule, observer, result);
      break;
    case SimplifyMethod::triangle_collapse:
      detail::collapse_triangles(mesh, settings, rule, observer, result);
      break;
    case SimplifyMethod::pair:
      detail::contract_pairs(mesh, settings, rule, observer, result);
      break;
  }
  const bool keeps_corners = settings.method == SimplifyMethod::qem || settings.method == SimplifyMethod::halfedge;
  if (settings.method != SimplifyMethod::cluster) compact(mesh, result, keeps_corners);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (observer) observer->on_finish(result);
  return result;
}

}  // namespace meshlod
