// MultiTriangulation: validation of raw arrays, the derived DAG, and selective refinement (cut extraction).
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "meshlod/core/error.hpp"
#include "meshlod/multires/multi_triangulation.hpp"
#include "multires/detail/cluster_interior.hpp"

namespace meshlod {
namespace {

constexpr double kDegenerateDistance = 1e-300;  // keeps the view tolerance positive for an eye on a sphere
constexpr Index kPrefetchAhead = 8;             // vertices of a cluster's list prefetched ahead of the lookup

// Per vertex: whether a cluster holds a closed fan of it (`interior`, per cluster) but fewer of the triangles at it
// than the clusters made by the same group (the input, for the leaves) do: a non-manifold vertex whose fans lie in
// different clusters, which no cluster may treat as interior. The link condition keeps manifold vertices manifold,
// and fans held by one cluster are split next among the clusters of the one group that consumes it, so every vertex
// with fans in two clusters of a cut is found. O(corners).
std::vector<bool> singular_vertices(const MultiTriangulationData& d, const std::vector<detail::VertexMask>& interior) {
  const std::size_t c_count = d.cluster_maker.size(), g_count = d.group_error.size();
  // The clusters by maker (the leaves last, as one more maker): each bucket covers its region once.
  std::vector<Index> bucket_offset(g_count + 2, 0), by_maker(c_count);
  const auto bucket = [&](std::size_t c) {
    return d.cluster_maker[c] == kInvalidIndex ? g_count : std::size_t{d.cluster_maker[c]};
  };
  for (std::size_t c = 0; c < c_count; ++c) ++bucket_offset[bucket(c) + 1];
  for (std::size_t b = 0; b <= g_count; ++b) bucket_offset[b + 1] += bucket_offset[b];
  {
    std::vector<Index> fill(bucket_offset.begin(), bucket_offset.end() - 1);
    for (std::size_t c = 0; c < c_count; ++c) by_maker[fill[bucket(c)]++] = static_cast<Index>(c);
  }
  std::vector<bool> singular(d.positions.size(), false);
  std::vector<Index> fan(d.positions.size(), 0);  // triangles at a vertex in the current bucket
  const auto corners_of = [&](Index c, auto&& visit) {
    const Index vb = d.cluster_vertex_offset[c];
    const std::size_t kb = 3 * std::size_t{d.cluster_triangle_offset[c]};
    const std::size_t ke = 3 * std::size_t{d.cluster_triangle_offset[c + 1]};
    for (std::size_t k = kb; k < ke; ++k) visit(d.cluster_vertices[vb + d.cluster_corners[k]]);
  };
  for (std::size_t b = 0; b <= g_count; ++b) {
    const Index first = bucket_offset[b], last = bucket_offset[b + 1];
    for (Index i = first; i < last; ++i) corners_of(by_maker[i], [&](Index v) { ++fan[v]; });
    for (Index i = first; i < last; ++i) {
      const Index c = by_maker[i], vb = d.cluster_vertex_offset[c];
      const std::size_t kb = 3 * std::size_t{d.cluster_triangle_offset[c]};
      const std::size_t ke = 3 * std::size_t{d.cluster_triangle_offset[c + 1]};
      std::array<Index, 256> own{};  // triangles at each local vertex
      for (std::size_t k = kb; k < ke; ++k) ++own[d.cluster_corners[k]];
      for (unsigned l = 0; l < d.cluster_vertex_offset[c + 1] - vb; ++l) {
        const Index v = d.cluster_vertices[vb + l];
        if (detail::has_vertex(interior[c], l) && own[l] < fan[v]) singular[v] = true;
      }
    }
    for (Index i = first; i < last; ++i) corners_of(by_maker[i], [&](Index v) { fan[v] = 0; });
  }
  return singular;
}

}  // namespace

void MultiTriangulation::derive() {
  const MultiTriangulationData& d = data_;
  const std::size_t c_count = d.cluster_maker.size(), g_count = d.group_error.size();
  input_offset_.assign(g_count + 1, 0);
  made_count_.assign(g_count, 0);
  roots_.clear();
  for (std::size_t c = 0; c < c_count; ++c) {
    if (d.cluster_consumer[c] != kInvalidIndex) ++input_offset_[d.cluster_consumer[c] + 1];
    if (d.cluster_maker[c] != kInvalidIndex) ++made_count_[d.cluster_maker[c]];
  }
  for (std::size_t g = 0; g < g_count; ++g) input_offset_[g + 1] += input_offset_[g];
  input_.assign(input_offset_.back(), kInvalidIndex);
  std::vector<Index> fill(input_offset_.begin(), input_offset_.end() - 1);
  std::vector<std::size_t> level(g_count, 1);  // groups in build order: a maker comes before its consumer
  arcs_ = 0;
  levels_ = 1;
  base_faces_ = full_faces_ = 0;
  base_error_ = 0.0;
  for (std::size_t c = 0; c < c_count; ++c) {
    const std::size_t faces = d.cluster_triangle_offset[c + 1] - d.cluster_triangle_offset[c];
    const Index maker = d.cluster_maker[c], consumer = d.cluster_consumer[c];
    if (consumer != kInvalidIndex) input_[fill[consumer]++] = static_cast<Index>(c);
    if (maker == kInvalidIndex) full_faces_ += faces;
    if (consumer == kInvalidIndex) {
      roots_.push_back(static_cast<Index>(c));
      base_faces_ += faces;
      if (maker != kInvalidIndex) base_error_ = std::max(base_error_, d.group_error[maker]);
    }
  }
  for (std::size_t g = 0; g < g_count; ++g) {
    for (Index k = input_offset_[g]; k < input_offset_[g + 1]; ++k) {
      const Index m = d.cluster_maker[input_[k]];
      if (m != kInvalidIndex) level[g] = std::max(level[g], level[m] + 1);
    }
    levels_ = std::max(levels_, level[g] + 1);
    arcs_ += static_cast<std::size_t>(input_offset_[g + 1] - input_offset_[g]) * made_count_[g];
  }
  std::vector<detail::VertexMask> interior(c_count);
  std::vector<std::uint16_t> edges;
  for (std::size_t c = 0; c < c_count; ++c) {
    const Index tb = d.cluster_triangle_offset[c];
    const std::uint8_t* corners = d.cluster_corners.data() + 3 * std::size_t{tb};
    interior[c] = detail::cluster_interior(corners, d.cluster_triangle_offset[c + 1] - tb, edges);
  }
  const std::vector<bool> singular = singular_vertices(d, interior);
  interior_count_.assign(c_count, 0);
  for (std::size_t c = 0; c < c_count; ++c) {
    const Index vb = d.cluster_vertex_offset[c];
    const unsigned n = d.cluster_vertex_offset[c + 1] - vb;
    unsigned leading = 0;
    while (leading < n && detail::has_vertex(interior[c], leading) && !singular[d.cluster_vertices[vb + leading]]) {
      ++leading;
    }
    interior_count_[c] = static_cast<std::uint8_t>(leading);
  }
  cluster_positions_.resize(d.cluster_vertices.size());
  for (std::size_t i = 0; i < d.cluster_vertices.size(); ++i) cluster_positions_[i] = d.positions[d.cluster_vertices[i]];
  group_stamp_.assign(g_count, 0);
  group_reached_.assign(g_count, 0);
  refined_stamp_.assign(g_count, 0);
  vertex_slot_.assign(d.positions.size(), 0);
  epoch_ = 0;
}

MultiTriangulation MultiTriangulation::from_data(MultiTriangulationData data) {
  const auto fail = [](const std::string& what) { throw InvalidInput("multi-triangulation data: " + what); };
  const std::size_t v_count = data.positions.size(), c_count = data.cluster_maker.size();
  const std::size_t g_count = data.group_error.size();
  if (data.cluster_consumer.size() != c_count || data.cluster_vertex_offset.size() != c_count + 1 ||
      data.cluster_triangle_offset.size() != c_count + 1) {
    fail("cluster arrays of different sizes");
  }
  if (data.group_center.size() != g_count || data.group_radius.size() != g_count) fail("group arrays of different sizes");
  if (data.cluster_vertex_offset.front() != 0 || data.cluster_vertex_offset.back() != data.cluster_vertices.size() ||
      data.cluster_triangle_offset.front() != 0 || 3 * std::size_t{data.cluster_triangle_offset.back()} != data.cluster_corners.size()) {
    fail("cluster offsets do not span their arrays");
  }
  if (!std::isfinite(data.diagonal) || data.diagonal < 0.0) fail("the diagonal must be finite and non-negative");
  for (const Vec3& p : data.positions) {
    if (!p.allFinite()) fail("a position is not finite");
  }
  for (const Index v : data.cluster_vertices) {
    if (v >= v_count) fail("a cluster vertex out of range");
  }
  for (std::size_t g = 0; g < g_count; ++g) {
    if (!std::isfinite(data.group_error[g]) || data.group_error[g] < 0.0) fail("group errors must be finite and non-negative");
    if (!data.group_center[g].allFinite() || !std::isfinite(data.group_radius[g]) || data.group_radius[g] < 0.0) {
      fail("a group's sphere is not finite");
    }
  }
  for (std::size_t c = 0; c < c_count; ++c) {
    const Index vb = data.cluster_vertex_offset[c], ve = data.cluster_vertex_offset[c + 1];
    const Index tb = data.cluster_triangle_offset[c], te = data.cluster_triangle_offset[c + 1];
    if (ve < vb || te < tb) fail("cluster offsets decrease");
    if (ve - vb > 255) fail("a cluster has more than 255 vertices");
    for (std::size_t k = 3 * std::size_t{tb}; k < 3 * std::size_t{te}; ++k) {
      if (data.cluster_corners[k] >= ve - vb) fail("a cluster corner out of its vertex range");
    }
    const Index maker = data.cluster_maker[c], consumer = data.cluster_consumer[c];
    if ((maker != kInvalidIndex && maker >= g_count) || (consumer != kInvalidIndex && consumer >= g_count)) {
      fail("a cluster's group out of range");
    }
    if (maker != kInvalidIndex && consumer != kInvalidIndex) {
      if (consumer <= maker) fail("a cluster is consumed by a group before the one that made it");
      if (data.group_error[maker] > data.group_error[consumer]) fail("an error grows along an arc");
    }
  }
  MultiTriangulation mt;
  mt.data_ = std::move(data);
  mt.derive();
  return mt;
}

template <typename Needs>
void MultiTriangulation::extract_where(const Needs& needs, MtCut& cut) const {
  if (++epoch_ == 0) {  // wrapped: old stamps could alias the new epoch
    std::fill(group_stamp_.begin(), group_stamp_.end(), 0);
    std::fill(refined_stamp_.begin(), refined_stamp_.end(), 0);
    std::fill(vertex_slot_.begin(), vertex_slot_.end(), 0);
    epoch_ = 1;
  }
  const std::uint32_t epoch = epoch_;
  const MultiTriangulationData& d = data_;
  {  // keep the arrays' storage, drop anything else a reused cut may carry
    std::vector<Vec3> positions = std::move(cut.mesh.positions);
    std::vector<Index> indices = std::move(cut.mesh.indices);
    cut.mesh = IndexedMesh{};
    cut.mesh.positions = std::move(positions);
    cut.mesh.indices = std::move(indices);
  }
  cut.nodes_applied = cut.clusters = 0;
  // Reached: the clusters whose consumer is refined (or that are roots). A group is refined once every cluster it
  // made has been reached and it needs refining, so the refined set is closed towards the roots whatever the
  // predicate's rounding: each region is covered exactly once.
  std::vector<Index>& reached = reached_;
  std::vector<Index>& stack = stack_;
  reached.clear();
  stack.clear();
  const auto reach = [&](Index c) {
    reached.push_back(c);
    const Index m = d.cluster_maker[c];
    if (m == kInvalidIndex) return;
    if (group_stamp_[m] != epoch) {
      group_stamp_[m] = epoch;
      group_reached_[m] = 0;
    }
    if (++group_reached_[m] == made_count_[m] && needs(m)) {
      refined_stamp_[m] = epoch;
      stack.push_back(m);
    }
  };
  for (const Index c : roots_) reach(c);
  while (!stack.empty()) {
    const Index g = stack.back();
    stack.pop_back();
    ++cut.nodes_applied;
    for (Index k = input_offset_[g]; k < input_offset_[g + 1]; ++k) reach(input_[k]);
  }
  // The cut: reached clusters whose maker is not refined. Sized first, then filled through raw pointers.
  std::size_t selected = 0, triangles = 0, vertex_refs = 0;
  double bound = 0.0;
  for (const Index c : reached) {
    const Index m = d.cluster_maker[c];
    if (m != kInvalidIndex && refined_stamp_[m] == epoch) continue;
    reached[selected++] = c;
    triangles += d.cluster_triangle_offset[c + 1] - d.cluster_triangle_offset[c];
    vertex_refs += d.cluster_vertex_offset[c + 1] - d.cluster_vertex_offset[c];
    if (m != kInvalidIndex) bound = std::max(bound, d.group_error[m]);
  }
  reached.resize(selected);
  cut.clusters = selected;
  cut.mesh.indices.resize(3 * triangles);
  cut.mesh.positions.resize(vertex_refs);
  cut.vertex_id.resize(vertex_refs);
  Index* out = cut.mesh.indices.data();
  Vec3* positions = cut.mesh.positions.data();
  Index* ids = cut.vertex_id.data();
  Index vertices = 0;
  Index local[256];
  for (const Index c : reached) {
    const Index vb = d.cluster_vertex_offset[c], ve = d.cluster_vertex_offset[c + 1], inner_end = vb + interior_count_[c];
    for (Index i = vb; i < inner_end; ++i) {  // this cut's only copies
      positions[vertices] = cluster_positions_[i];
      ids[vertices] = d.cluster_vertices[i];
      local[i - vb] = vertices++;
    }
    for (Index i = inner_end; i < ve; ++i) {
      if (i + kPrefetchAhead < ve) {  // the lookups miss the cache for mid-level clusters: start them early
        __builtin_prefetch(&vertex_slot_[d.cluster_vertices[i + kPrefetchAhead]]);
      }
      const Index v = d.cluster_vertices[i];
      std::uint64_t& slot = vertex_slot_[v];
      if (slot >> 32 != epoch) {
        slot = std::uint64_t{epoch} << 32 | vertices;
        positions[vertices] = cluster_positions_[i];
        ids[vertices] = v;
        ++vertices;
      }
      local[i - vb] = static_cast<Index>(slot);
    }
    const std::uint8_t* corner = d.cluster_corners.data() + 3 * std::size_t{d.cluster_triangle_offset[c]};
    const std::uint8_t* end = d.cluster_corners.data() + 3 * std::size_t{d.cluster_triangle_offset[c + 1]};
    for (; corner != end; ++corner) *out++ = local[*corner];
  }
  cut.mesh.positions.resize(vertices);
  cut.vertex_id.resize(vertices);
  cut.error_bound_absolute = bound;
  cut.error_bound = d.diagonal > 0.0 ? bound / d.diagonal : 0.0;
}

MtCut MultiTriangulation::extract(double error) const {
  MtCut cut;
  extract(error, cut);
  return cut;
}

MtCut MultiTriangulation::extract(const MtView& view) const {
  MtCut cut;
  extract(view, cut);
  return cut;
}

void MultiTriangulation::extract(double error, MtCut& cut) const {
  const double bound = error * data_.diagonal;
  extract_where([&](Index g) { return error < 0.0 || data_.group_error[g] > bound; }, cut);
}

void MultiTriangulation::extract(const MtView& view, MtCut& cut) const {
  const Vec3 direction = view.target - view.eye;
  if (!(direction.norm() > 0.0) || !direction.allFinite() || !view.eye.allFinite()) {
    throw InvalidInput("view-dependent extraction: the eye and the target must be distinct finite points");
  }
  if (!(view.fov_degrees > 0.0 && view.fov_degrees < 180.0) || view.viewport_width <= 0 || view.viewport_height <= 0 ||
      !(view.pixel_error > 0.0) || !std::isfinite(view.pixel_error)) {
    throw InvalidInput("view-dependent extraction: fov in (0, 180), a positive viewport and pixel error are needed");
  }
  const Vec3 axis = direction.normalized();
  const double tan_half = std::tan(0.5 * view.fov_degrees * std::numbers::pi / 180.0);
  const double aspect = static_cast<double>(view.viewport_width) / view.viewport_height;
  const double cone = std::atan(tan_half * std::sqrt(1.0 + aspect * aspect));  // half-angle enclosing the frustum
  // An error e at distance d spans e · H / (2 d tan(fov / 2)) pixels.
  const double pixels_per_unit_at_1 = view.viewport_height / (2.0 * tan_half);
  extract_where([&](Index g) {
    const Vec3 to_center = data_.group_center[g] - view.eye;
    const double dist = to_center.norm();
    const double r = data_.group_radius[g];
    if (dist > r) {
      const double angle = std::acos(std::clamp(to_center.dot(axis) / dist, -1.0, 1.0));
      if (angle - std::asin(std::min(1.0, r / dist)) > cone) return false;  // the sphere's visual cone misses
    }
    const double nearest = std::max(dist - r, kDegenerateDistance);
    return data_.group_error[g] * pixels_per_unit_at_1 / nearest > view.pixel_error;
  }, cut);
}

}  // namespace meshlod
