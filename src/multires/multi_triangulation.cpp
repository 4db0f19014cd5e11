// MultiTriangulation::build: clusters, groups, group simplification with locked borders, errors and spheres.
#include "meshlod/multires/multi_triangulation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <utility>

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include "meshlod/core/error.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "multires/detail/cluster_interior.hpp"
#include "multires/detail/hausdorff_bound.hpp"
#include "multires/detail/region_growing.hpp"

namespace meshlod {
namespace {

constexpr std::size_t kMaxClusterVertices = 255;  // local corners are bytes
constexpr double kMinReduction = 0.85;  // a group that keeps more of its triangles than this is not worth a level

using detail::RegionGraph;

// Triangles (corners over `vertex_count` vertices) as a graph: arcs between triangles sharing an edge, weight 1.
RegionGraph triangle_graph(const std::vector<Index>& corners, const std::vector<Vec3>& positions) {
  const std::size_t t_count = corners.size() / 3, v_count = positions.size();
  std::vector<Index> vt_offset(v_count + 1, 0), vt(corners.size());
  for (const Index v : corners) ++vt_offset[v + 1];
  for (std::size_t v = 0; v < v_count; ++v) vt_offset[v + 1] += vt_offset[v];
  {
    std::vector<Index> fill(vt_offset.begin(), vt_offset.end() - 1);
    for (std::size_t c = 0; c < corners.size(); ++c) vt[fill[corners[c]]++] = static_cast<Index>(c / 3);
  }
  RegionGraph g;
  g.offset.assign(t_count + 1, 0);
  g.point.resize(t_count);
  for (std::size_t t = 0; t < t_count; ++t) {
    const Index* c = &corners[3 * t];
    g.point[t] = (positions[c[0]] + positions[c[1]] + positions[c[2]]) / 3.0;
    for (int k = 0; k < 3; ++k) {
      const Index a = c[k], b = c[(k + 1) % 3];
      for (Index i = vt_offset[a]; i < vt_offset[a + 1]; ++i) {  // triangles at a that also hold b
        const Index u = vt[i];
        if (u == t) continue;
        const Index* d = &corners[3 * u];
        if (d[0] == b || d[1] == b || d[2] == b) {
          g.neighbour.push_back(u);
          g.weight.push_back(1.0f);
        }
      }
    }
    g.offset[t + 1] = static_cast<Index>(g.neighbour.size());
  }
  return g;
}

// Admits a triangle into a cluster while the cluster stays within kMaxClusterVertices vertices.
class VertexBudget {
 public:
  VertexBudget(const std::vector<Index>& corners, std::size_t vertex_count)
      : corners_(corners), stamp_(vertex_count, kInvalidIndex) {}
  void start() {
    ++region_;
    used_ = 0;
  }
  bool operator()(Index t) {
    std::size_t fresh = 0;
    for (int k = 0; k < 3; ++k) fresh += stamp_[corners_[3 * t + k]] != region_;
    if (used_ + fresh > kMaxClusterVertices) return false;
    for (int k = 0; k < 3; ++k) stamp_[corners_[3 * t + k]] = region_;
    used_ += fresh;
    return true;
  }

 private:
  const std::vector<Index>& corners_;
  std::vector<Index> stamp_;
  Index region_ = kInvalidIndex;  // wraps to 0 at the first start()
  std::size_t used_ = 0;
};

struct NoBudget {
  void start() {}
  bool operator()(Index /*node*/) { return true; }
};

// Reorders the last cluster's vertex list (from vertex_begin; its corners from corner_begin) so that its interior
// vertices come first: extraction appends those without the shared-vertex lookup (detail/cluster_interior.hpp).
void interior_first(MultiTriangulationData& d, std::size_t vertex_begin, std::size_t corner_begin,
                    std::vector<std::uint16_t>& edges) {
  const std::size_t n = d.cluster_vertices.size() - vertex_begin;
  const detail::VertexMask interior =
      detail::cluster_interior(&d.cluster_corners[corner_begin], (d.cluster_corners.size() - corner_begin) / 3, edges);
  std::array<std::uint8_t, 256> renumbered{};
  std::array<Index, 256> reordered{};
  std::size_t next = 0;
  for (const bool inner : {true, false}) {
    for (std::size_t l = 0; l < n; ++l) {
      if (detail::has_vertex(interior, static_cast<unsigned>(l)) != inner) continue;
      renumbered[l] = static_cast<std::uint8_t>(next);
      reordered[next++] = d.cluster_vertices[vertex_begin + l];
    }
  }
  std::copy(reordered.begin(), reordered.begin() + static_cast<std::ptrdiff_t>(n), d.cluster_vertices.begin() + static_cast<std::ptrdiff_t>(vertex_begin));
  for (std::size_t k = corner_begin; k < d.cluster_corners.size(); ++k) d.cluster_corners[k] = renumbered[d.cluster_corners[k]];
}

// Splits triangles (corners over local vertices, `global` maps them to the MT's) into clusters appended to `d`,
// made by group `maker`; returns the new clusters' ids.
std::vector<Index> append_clusters(const std::vector<Index>& corners, const std::vector<Vec3>& positions,
                                   const std::vector<Index>& global, std::size_t max_triangles, Index maker,
                                   MultiTriangulationData& d) {
  const RegionGraph g = triangle_graph(corners, positions);
  VertexBudget budget(corners, positions.size());
  std::size_t regions = 0;
  const std::vector<Index> region = detail::grow_regions(g, max_triangles, budget, regions);
  std::vector<Index> order(region.size());
  std::iota(order.begin(), order.end(), Index{0});
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return region[a] < region[b]; });
  std::vector<Index> made;
  std::vector<Index> local(positions.size(), kInvalidIndex);
  std::vector<std::uint16_t> edges;
  std::size_t k = 0;
  while (k < order.size()) {
    const Index r = region[order[k]];
    const auto c = static_cast<Index>(d.cluster_maker.size());
    made.push_back(c);
    const std::size_t vertex_begin = d.cluster_vertices.size(), corner_begin = d.cluster_corners.size();
    for (; k < order.size() && region[order[k]] == r; ++k) {
      for (int j = 0; j < 3; ++j) {
        const Index v = corners[3 * order[k] + j];
        if (local[v] == kInvalidIndex || local[v] < vertex_begin || d.cluster_vertices[local[v]] != global[v]) {
          local[v] = static_cast<Index>(d.cluster_vertices.size());
          d.cluster_vertices.push_back(global[v]);
        }
        d.cluster_corners.push_back(static_cast<std::uint8_t>(local[v] - vertex_begin));
      }
    }
    interior_first(d, vertex_begin, corner_begin, edges);
    d.cluster_vertex_offset.push_back(static_cast<Index>(d.cluster_vertices.size()));
    d.cluster_triangle_offset.push_back(static_cast<Index>(d.cluster_corners.size() / 3));
    d.cluster_maker.push_back(maker);
    d.cluster_consumer.push_back(kInvalidIndex);
  }
  return made;
}

// Pending clusters as a graph: arcs between clusters sharing vertices, weighted by how many they share.
RegionGraph cluster_graph(const std::vector<Index>& pending, const MultiTriangulationData& d,
                          std::vector<Index>& vertex_users, std::vector<Index>& user_offset) {
  const std::size_t v_count = d.positions.size();
  user_offset.assign(v_count + 1, 0);
  for (const Index c : pending) {
    for (Index i = d.cluster_vertex_offset[c]; i < d.cluster_vertex_offset[c + 1]; ++i) ++user_offset[d.cluster_vertices[i] + 1];
  }
  for (std::size_t v = 0; v < v_count; ++v) user_offset[v + 1] += user_offset[v];
  vertex_users.resize(user_offset[v_count]);
  std::vector<Index> fill(user_offset.begin(), user_offset.end() - 1);
  for (std::size_t p = 0; p < pending.size(); ++p) {
    const Index c = pending[p];
    for (Index i = d.cluster_vertex_offset[c]; i < d.cluster_vertex_offset[c + 1]; ++i) {
      vertex_users[fill[d.cluster_vertices[i]]++] = static_cast<Index>(p);
    }
  }
  RegionGraph g;
  g.offset.assign(pending.size() + 1, 0);
  g.point.resize(pending.size());
  std::vector<float> shared(pending.size(), 0.0f);
  std::vector<Index> touched;
  for (std::size_t p = 0; p < pending.size(); ++p) {
    const Index c = pending[p];
    Vec3 sum = Vec3::Zero();
    for (Index i = d.cluster_vertex_offset[c]; i < d.cluster_vertex_offset[c + 1]; ++i) {
      const Index v = d.cluster_vertices[i];
      sum += d.positions[v];
      for (Index u = user_offset[v]; u < user_offset[v + 1]; ++u) {
        const Index q = vertex_users[u];
        if (q == p) continue;
        if (shared[q] == 0.0f) touched.push_back(q);
        shared[q] += 1.0f;
      }
    }
    g.point[p] = sum / std::max<double>(1.0, d.cluster_vertex_offset[c + 1] - d.cluster_vertex_offset[c]);
    std::sort(touched.begin(), touched.end());
    for (const Index q : touched) {
      g.neighbour.push_back(q);
      g.weight.push_back(shared[q]);
      shared[q] = 0.0f;
    }
    touched.clear();
    g.offset[p + 1] = static_cast<Index>(g.neighbour.size());
  }
  return g;
}

// The triangles of clusters [first, last) of `list` (cluster ids) as a mesh over the vertices they use.
IndexedMesh clusters_mesh(const MultiTriangulationData& d, const Index* first, const Index* last, std::vector<Index>& ids) {
  ids.clear();
  for (const Index* c = first; c != last; ++c) {
    ids.insert(ids.end(), d.cluster_vertices.begin() + d.cluster_vertex_offset[*c],
               d.cluster_vertices.begin() + d.cluster_vertex_offset[*c + 1]);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  IndexedMesh mesh;
  mesh.positions.reserve(ids.size());
  for (const Index v : ids) mesh.positions.push_back(d.positions[v]);
  for (const Index* c = first; c != last; ++c) {
    const Index vb = d.cluster_vertex_offset[*c];
    for (std::size_t k = 3 * std::size_t{d.cluster_triangle_offset[*c]}; k < 3 * std::size_t{d.cluster_triangle_offset[*c + 1]}; ++k) {
      const Index v = d.cluster_vertices[vb + d.cluster_corners[k]];
      mesh.indices.push_back(static_cast<Index>(std::lower_bound(ids.begin(), ids.end(), v) - ids.begin()));
    }
  }
  return mesh;
}

// error(G) = own(G) + the largest error of the groups that made G's clusters, own(G) the certified Hausdorff bound
// between the clusters G consumed and those it made. The bounds are independent (each reads only its group's
// clusters), so they run in parallel; the sums follow in build order, where a maker comes before its consumer.
void assign_group_errors(MultiTriangulationData& d, int threads) {
  const std::size_t g_count = d.group_error.size(), c_count = d.cluster_maker.size();
  // Per group, CSR: the clusters it consumed, then those it made.
  std::vector<Index> offset(2 * g_count + 1, 0), list(2 * c_count);
  for (std::size_t c = 0; c < c_count; ++c) {
    if (d.cluster_consumer[c] != kInvalidIndex) ++offset[2 * std::size_t{d.cluster_consumer[c]} + 1];
    if (d.cluster_maker[c] != kInvalidIndex) ++offset[2 * std::size_t{d.cluster_maker[c]} + 2];
  }
  for (std::size_t k = 0; k < 2 * g_count; ++k) offset[k + 1] += offset[k];
  std::vector<Index> fill(offset.begin(), offset.end() - 1);
  for (std::size_t c = 0; c < c_count; ++c) {
    if (d.cluster_consumer[c] != kInvalidIndex) list[fill[2 * std::size_t{d.cluster_consumer[c]}]++] = static_cast<Index>(c);
    if (d.cluster_maker[c] != kInvalidIndex) list[fill[2 * std::size_t{d.cluster_maker[c]} + 1]++] = static_cast<Index>(c);
  }
  std::vector<double> own(g_count, 0.0);
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, g_count, 1), [&](const tbb::blocked_range<std::size_t>& r) {
      std::vector<Index> ids;
      for (std::size_t g = r.begin(); g != r.end(); ++g) {
        const Index* at = list.data();
        const IndexedMesh consumed = clusters_mesh(d, at + offset[2 * g], at + offset[2 * g + 1], ids);
        const IndexedMesh made = clusters_mesh(d, at + offset[2 * g + 1], at + offset[2 * g + 2], ids);
        own[g] = detail::hausdorff_bound(consumed, made);
      }
    });
  });
  for (std::size_t g = 0; g < g_count; ++g) {
    double children = 0.0;
    for (Index k = offset[2 * g]; k < offset[2 * g + 1]; ++k) {
      if (const Index m = d.cluster_maker[list[k]]; m != kInvalidIndex) children = std::max(children, d.group_error[m]);
    }
    d.group_error[g] = children + own[g];
  }
}

// Grows (center, radius) to enclose the sphere (other_center, other_radius).
void enclose(Vec3& center, double& radius, const Vec3& other_center, double other_radius) {
  const double d = (other_center - center).norm();
  if (d + other_radius <= radius) return;
  if (d + radius <= other_radius) {
    center = other_center;
    radius = other_radius;
    return;
  }
  const double r = 0.5 * (d + radius + other_radius);
  center += (other_center - center) * ((r - radius) / d);
  radius = r * (1.0 + 1e-12);  // rounding must not let a child's sphere poke out
}

}  // namespace

MultiTriangulation MultiTriangulation::build(const IndexedMesh& input, const MultiTriangulationSettings& settings) {
  if (settings.cluster_triangles < 4 || settings.cluster_triangles > 256) {
    throw InvalidInput("multi-triangulation: cluster_triangles must be in [4, 256]");
  }
  if (settings.group_clusters < 1 || settings.group_clusters > 64) {
    throw InvalidInput("multi-triangulation: group_clusters must be in [1, 64]");
  }
  if (settings.threads < 0) throw InvalidInput("multi-triangulation: threads must be >= 0");
  check_consistent(input);
  IndexedMesh storage;
  const IndexedMesh& mesh = as_triangle_mesh(input, storage);
  MultiTriangulation mt;
  MultiTriangulationData& d = mt.data_;
  d.positions = mesh.positions;
  d.diagonal = mesh.bounding_box().diagonal();
  d.cluster_vertex_offset.assign(1, 0);
  d.cluster_triangle_offset.assign(1, 0);
  std::vector<Index> identity(d.positions.size());
  std::iota(identity.begin(), identity.end(), Index{0});
  std::vector<Index> pending =
      append_clusters(mesh.indices, d.positions, identity, settings.cluster_triangles, kInvalidIndex, d);

  std::vector<Index> vertex_users, user_offset, local(d.positions.size(), kInvalidIndex), group_of, next;
  std::vector<Index> global, neighbours;
  std::vector<char> in_group, is_neighbour;
  std::vector<Index> context_clusters;
  std::vector<std::pair<Index, Index>> replaced;  // per pending cluster: the clusters made from it this level
  std::size_t group_size = settings.group_clusters;
  while (!pending.empty()) {
    std::size_t pending_faces = 0;
    for (const Index c : pending) pending_faces += d.cluster_triangle_offset[c + 1] - d.cluster_triangle_offset[c];
    if (pending_faces <= settings.base_faces) break;
    const RegionGraph cg = cluster_graph(pending, d, vertex_users, user_offset);
    NoBudget any;
    std::size_t group_regions = 0;
    group_of = detail::grow_regions(cg, group_size, any, group_regions);
    std::vector<std::vector<Index>> members(group_regions);
    for (std::size_t p = 0; p < pending.size(); ++p) members[group_of[p]].push_back(static_cast<Index>(p));
    next.clear();
    in_group.assign(pending.size(), 0);
    replaced.assign(pending.size(), {kInvalidIndex, kInvalidIndex});
    is_neighbour.assign(pending.size(), 0);
    bool progress = false;
    for (const std::vector<Index>& group : members) {
      // The group's sub-mesh over local vertices: its triangles, then as context the other pending clusters'
      // triangles at its vertices (so that the link condition sees the edges outside the group). Locked: every
      // vertex another pending cluster uses, and every context vertex.
      IndexedMesh sub;
      global.clear();
      const auto local_of = [&](Index v) {
        if (local[v] == kInvalidIndex) {
          local[v] = static_cast<Index>(global.size());
          global.push_back(v);
          sub.positions.push_back(d.positions[v]);
        }
        return local[v];
      };
      const auto corner = [&](Index c, Index t, int k) {
        return d.cluster_vertices[d.cluster_vertex_offset[c] + d.cluster_corners[3 * t + k]];
      };
      for (const Index p : group) {
        const Index c = pending[p];
        for (Index t = d.cluster_triangle_offset[c]; t < d.cluster_triangle_offset[c + 1]; ++t) {
          for (int k = 0; k < 3; ++k) sub.indices.push_back(local_of(corner(c, t, k)));
        }
      }
      const std::size_t faces = sub.face_count(), inner_vertices = global.size();
      std::vector<Index> inside(inner_vertices, 0);  // uses by the group's clusters
      for (const Index p : group) {
        const Index c = pending[p];
        for (Index i = d.cluster_vertex_offset[c]; i < d.cluster_vertex_offset[c + 1]; ++i) ++inside[local[d.cluster_vertices[i]]];
        in_group[p] = 1;
      }
      neighbours.clear();
      for (std::size_t l = 0; l < inner_vertices; ++l) {
        const Index v = global[l];
        for (Index u = user_offset[v]; u < user_offset[v + 1]; ++u) {
          const Index q = vertex_users[u];
          if (!in_group[q] && !is_neighbour[q]) {
            is_neighbour[q] = 1;
            neighbours.push_back(q);
          }
        }
      }
      // A neighbour simplified earlier in this level is seen as it is now: the clusters its group made.
      context_clusters.clear();
      for (const Index q : neighbours) {
        is_neighbour[q] = 0;
        const auto [first, last] = replaced[q];
        for (Index c = first == kInvalidIndex ? pending[q] : first; c < (first == kInvalidIndex ? pending[q] + 1 : last); ++c) {
          if (std::find(context_clusters.begin(), context_clusters.end(), c) == context_clusters.end()) {
            context_clusters.push_back(c);
          }
        }
      }
      for (const Index c : context_clusters) {
        for (Index t = d.cluster_triangle_offset[c]; t < d.cluster_triangle_offset[c + 1]; ++t) {
          const Index a = corner(c, t, 0), b = corner(c, t, 1), e = corner(c, t, 2);
          const auto in_sub = [&](Index v) { return local[v] != kInvalidIndex && local[v] < inner_vertices; };
          if (in_sub(a) || in_sub(b) || in_sub(e)) sub.add_triangle(local_of(a), local_of(b), local_of(e));
        }
      }
      for (const Index p : group) in_group[p] = 0;
      std::vector<bool> locked(global.size(), true);
      for (std::size_t l = 0; l < inner_vertices; ++l) {
        locked[l] = user_offset[global[l] + 1] - user_offset[global[l]] > inside[l];
      }
      for (const Index v : global) local[v] = kInvalidIndex;
      const std::size_t context = sub.face_count() - faces;
      IndexedMesh coarse = sub;
      const SimplifyResult result = simplify(coarse, {.method = SimplifyMethod::halfedge,
                                                      .target_faces = context + std::max<std::size_t>(1, faces / 2),
                                                      .locked_vertices = locked});
      // Back to the group's own triangles (context triangles have only locked corners: they come out unchanged).
      IndexedMesh after;
      after.positions = coarse.positions;
      for (std::size_t f = 0; f < coarse.face_count(); ++f) {
        if (result.face_origin[f] < faces) after.add_triangle(coarse.indices[3 * f], coarse.indices[3 * f + 1], coarse.indices[3 * f + 2]);
      }
      if (after.face_count() == 0 || static_cast<double>(after.face_count()) > kMinReduction * static_cast<double>(faces)) {
        for (const Index p : group) next.push_back(pending[p]);
        continue;
      }
      progress = true;
      const auto g = static_cast<Index>(d.group_error.size());
      BoundingBox box;
      for (std::size_t l = 0; l < inner_vertices; ++l) box.add(sub.positions[l]);
      Vec3 center = 0.5 * (box.min + box.max);
      double radius = 0.0;
      for (std::size_t l = 0; l < inner_vertices; ++l) radius = std::max(radius, (sub.positions[l] - center).norm());
      for (const Index p : group) {
        const Index c = pending[p];
        d.cluster_consumer[c] = g;
        if (const Index m = d.cluster_maker[c]; m != kInvalidIndex) enclose(center, radius, d.group_center[m], d.group_radius[m]);
      }
      d.group_error.push_back(0.0);  // set by assign_group_errors
      d.group_center.push_back(center);
      d.group_radius.push_back(radius);
      std::vector<Index> coarse_global(after.positions.size());
      for (std::size_t v = 0; v < coarse_global.size(); ++v) coarse_global[v] = global[result.vertex_origin[v]];
      const std::vector<Index> made =
          append_clusters(after.indices, after.positions, coarse_global, settings.cluster_triangles, g, d);
      next.insert(next.end(), made.begin(), made.end());
      for (const Index p : group) replaced[p] = {made.front(), made.back() + 1};
    }
    if (!progress) {
      // Stalled: larger groups lock fewer vertices (the last try is one group without locks).
      if (group_size >= pending.size()) break;
      group_size *= 2;
      continue;
    }
    group_size = settings.group_clusters;
    pending.swap(next);
  }
  assign_group_errors(d, settings.threads);
  // Vertices renumbered in order of first use by the clusters, coarsest (last made) first: the vertices of a cut
  // are then those of its level and the levels above, a prefix of the array, and a cluster's own vertices lie
  // together, which the extraction's stamp and position lookups need (on a 3.3 M-triangle subdivided mesh the
  // input order made the full cut 3x slower, and finest-first a 1 M-triangle cut 1.2x slower).
  std::vector<Index> renumbered(d.positions.size(), kInvalidIndex);
  std::vector<Index>& origin = identity;
  origin.clear();
  for (std::size_t i = d.cluster_vertices.size(); i-- > 0;) {
    Index& v = d.cluster_vertices[i];
    if (renumbered[v] == kInvalidIndex) {
      renumbered[v] = static_cast<Index>(origin.size());
      origin.push_back(v);
    }
    v = renumbered[v];
  }
  for (std::size_t v = 0; v < renumbered.size(); ++v) {
    if (renumbered[v] == kInvalidIndex) origin.push_back(static_cast<Index>(v));  // unused: kept at the end
  }
  std::vector<Vec3> positions(origin.size());
  for (std::size_t v = 0; v < origin.size(); ++v) positions[v] = d.positions[origin[v]];
  d.positions = std::move(positions);
  mt.vertex_origin_ = std::move(origin);
  mt.derive();
  return mt;
}

}  // namespace meshlod
