#include "meshlod/maps/dk_hierarchy.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "detail/base_charts.hpp"
#include "detail/level_mesh.hpp"
#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/geometry/predicates.hpp"

namespace meshlod::maps {

namespace {

// Rounds of the flip repair (each moves the free vertices of the folded triangles, see repair_folds()).
constexpr int kRepairRounds = 16;

using detail::Face;
using detail::LevelMesh;

void check_settings(const IndexedMesh& mesh, const HierarchySettings& s) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("maps: the mesh must be a triangle mesh");
  check_consistent(mesh);
  if (!(s.area_weight >= 0 && s.area_weight <= 1)) {
    throw InvalidInput(fmt::format("maps: area_weight must be in [0, 1], got {}", s.area_weight));
  }
  if (s.max_outdegree < 3) throw InvalidInput(fmt::format("maps: max_outdegree must be >= 3, got {}", s.max_outdegree));
  if (!(s.feature_angle_degrees >= 0 && s.feature_angle_degrees <= 180)) {
    throw InvalidInput(fmt::format("maps: feature_angle_degrees must be in [0, 180], got {}", s.feature_angle_degrees));
  }
  if (!(s.max_normal_cone_degrees > 0 && s.max_normal_cone_degrees <= 180)) {
    throw InvalidInput(
        fmt::format("maps: max_normal_cone_degrees must be in (0, 180], got {}", s.max_normal_cone_degrees));
  }
  for (const Index v : s.feature_vertices) {
    if (v >= mesh.vertex_count()) throw InvalidInput(fmt::format("maps: feature vertex {} out of range", v));
  }
}

void check_topology(const IndexedMesh& mesh, const Connectivity& topology) {
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
      throw TopologyError(fmt::format("maps: face {} repeats a vertex (run meshlod repair first)", f));
    }
  }
  if (const auto edges = topology.nonmanifold_edges(); !edges.empty()) {
    throw TopologyError(fmt::format("maps: the mesh has {} non-manifold edges (run meshlod repair to split them)",
                                    edges.size()));
  }
  for (Index e = 0; e < topology.edge_count(); ++e) {
    if (topology.is_inconsistent_edge(e)) {
      throw TopologyError(
          "maps: the mesh is not consistently oriented (maps::orient_for_hierarchy or meshlod repair orients it)");
    }
  }
  if (const auto vertices = topology.nonmanifold_vertices(); !vertices.empty()) {
    throw TopologyError(fmt::format("maps: the mesh has {} non-manifold vertices (run meshlod repair to split them)",
                                    vertices.size()));
  }
}

// Boundary edges, dihedral feature edges and user feature edges.
std::unordered_set<std::uint64_t> constrained_edges(const IndexedMesh& mesh, const Connectivity& topology,
                                                    const HierarchySettings& s, std::size_t& feature_count) {
  std::unordered_set<std::uint64_t> constrained;
  auto normal = [&](Index f) {
    const auto t = mesh.triangle(f);
    return (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
  };
  const double threshold = s.feature_angle_degrees * std::numbers::pi / 180;
  feature_count = 0;
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const Index h = topology.edge_halfedge(e);
    const std::uint64_t key = LevelMesh::key(topology.source(h), topology.target(h));
    if (topology.is_boundary_edge(e)) {
      constrained.insert(key);
    } else if (threshold > 0) {
      const Vec3 a = normal(Connectivity::face(h)), b = normal(Connectivity::face(topology.opposite(h)));
      if (std::atan2(a.cross(b).norm(), a.dot(b)) > threshold && constrained.insert(key).second) ++feature_count;
    }
  }
  std::unordered_set<std::uint64_t> mesh_edges;
  for (Index e = 0; e < topology.edge_count(); ++e) {
    const Index h = topology.edge_halfedge(e);
    mesh_edges.insert(LevelMesh::key(topology.source(h), topology.target(h)));
  }
  for (const auto& [a, b] : s.feature_edges) {
    const std::uint64_t key = LevelMesh::key(a, b);
    if (a >= mesh.vertex_count() || b >= mesh.vertex_count() || !mesh_edges.count(key)) {
      throw InvalidInput(fmt::format("maps: feature edge {}-{} is not an edge of the mesh", a, b));
    }
    if (constrained.insert(key).second) ++feature_count;
  }
  return constrained;
}

// |κ1| + |κ2| integrated over the ring, approximated by Σ |e|·|β_e| over the spokes (β_e the angle between the
// normals of the spoke's faces), divided by the ring's area: a pointwise total curvature (1/length).
struct RingMeasures {
  double area = 0;
  double curvature = 0;
};

RingMeasures ring_measures(const LevelMesh& level, Index v) {
  RingMeasures m;
  const auto faces = level.vertex_faces(v);
  std::vector<Vec3> normals(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const Face& f = level.face(faces[i]);
    normals[i] = (level.position(f[1]) - level.position(f[0])).cross(level.position(f[2]) - level.position(f[0]));
    m.area += 0.5 * normals[i].norm();
  }
  double bending = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (std::size_t j = i + 1; j < faces.size(); ++j) {
      // Faces i and j share a spoke when they share a vertex other than v.
      const Face& a = level.face(faces[i]);
      const Face& b = level.face(faces[j]);
      for (const Index w : a) {
        if (w == v || std::find(b.begin(), b.end(), w) == b.end()) continue;
        const double beta = std::atan2(normals[i].cross(normals[j]).norm(), normals[i].dot(normals[j]));
        bending += (level.position(w) - level.position(v)).norm() * beta;
      }
    }
  }
  m.curvature = m.area > 0 ? bending / m.area : 0;
  return m;
}

struct Candidate {
  double priority;
  Index vertex;
};

// One DK level: removes an independent set of vertices in increasing priority; returns how many.
std::size_t remove_level(LevelMesh& level, const std::vector<std::uint8_t>& fixed, const HierarchySettings& s,
                         std::vector<Index>& alive) {
  std::vector<Candidate> candidates;
  std::vector<RingMeasures> measures;
  double max_area = 0, max_curvature = 0;
  for (const Index v : alive) {
    if (fixed[v] || level.valence(v) > static_cast<std::size_t>(s.max_outdegree)) continue;
    measures.push_back(ring_measures(level, v));
    candidates.push_back({0, v});
    max_area = std::max(max_area, measures.back().area);
    max_curvature = std::max(max_curvature, measures.back().curvature);
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const double area = max_area > 0 ? measures[i].area / max_area : 0;
    const double curvature = max_curvature > 0 ? measures[i].curvature / max_curvature : 0;
    candidates[i].priority = s.area_weight * area + (1 - s.area_weight) * curvature;
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.priority < b.priority || (a.priority == b.priority && a.vertex < b.vertex);
  });
  std::vector<std::uint8_t> marked(fixed.size(), 0);
  std::vector<Index> neighbours;
  std::size_t removed = 0;
  for (const Candidate& c : candidates) {
    if (marked[c.vertex] || !level.try_remove(c.vertex, neighbours)) continue;
    ++removed;
    marked[c.vertex] = 1;
    for (const Index w : neighbours) marked[w] = 1;
  }
  alive.erase(std::remove_if(alive.begin(), alive.end(), [&](Index v) { return !level.is_alive(v); }), alive.end());
  return removed;
}

// Original triangles folded in the parameter domain (see below); their vertices go to `vertices` when given.
std::size_t find_folds(const IndexedMesh& mesh, const detail::BaseCharts& charts,
                       std::vector<Index>* vertices) {
  std::size_t folded = 0;
  std::vector<Index> candidates;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    charts.candidate_charts(t, candidates);
    // Folded: held by some chart and positive in none. (A triangle whose vertices all lie on base edges is also
    // held, the wrong way round, by the chart on the far side of those edges.)
    bool is_held = false, is_positive = false;
    for (const Index x : candidates) {
      Vec2 a, b, c;
      if (charts.original_point(x, t[0], a) && charts.original_point(x, t[1], b) &&
          charts.original_point(x, t[2], c)) {
        is_held = true;
        is_positive = is_positive || orient2d_fast(a, b, c) > 0;
      }
    }
    const bool is_folded = is_held && !is_positive;
    folded += is_folded;
    if (is_folded && vertices != nullptr) vertices->insert(vertices->end(), t.begin(), t.end());
  }
  return folded;
}

// The paper's flip repair: a vertex of a folded triangle moves to the average of its neighbours, taken in a chart
// that holds its whole 1-ring. Only free vertices move (not base, boundary or feature vertices, whose place on
// their paths is exact). Returns the number of triangles still folded.
std::size_t repair_folds(const IndexedMesh& mesh, const Connectivity& topology,
                         const std::unordered_set<std::uint64_t>& constrained, Hierarchy& h) {
  const detail::BaseCharts charts(h);
  std::vector<Index> vertices;
  std::vector<Index> charts_of_u;
  std::size_t folded = find_folds(mesh, charts, &vertices);
  for (int round = 0; round < kRepairRounds && folded > 0; ++round) {
    // A fold that the 1-rings of its own vertices do not undo is smoothed over a region one ring wider every
    // kRepairRounds / 4 rounds.
    for (int grow = 0; grow < round / (kRepairRounds / 4); ++grow) {
      const std::size_t n = vertices.size();
      for (std::size_t i = 0; i < n; ++i) {
        for (const Index w : topology.one_ring(vertices[i])) vertices.push_back(w);
      }
    }
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    for (const Index u : vertices) {
      if (h.original_to_base[u] != kInvalidIndex || topology.is_boundary_vertex(u)) continue;
      const std::vector<Index> ring = topology.one_ring(u);
      const bool is_free = std::none_of(ring.begin(), ring.end(), [&](Index w) {
        return constrained.count(LevelMesh::key(u, w)) != 0;
      });
      if (!is_free) continue;
      // The charts of u's base triangle's corners first (the least distorted), then every extended chart holding
      // u: where the base is hardly coarser than the input, a ring often reaches past every star.
      const auto corners = h.base.triangle(h.parameter[u].face);
      charts_of_u.assign(corners.begin(), corners.end());
      charts.add_wide_candidates(h.parameter[u], charts_of_u);
      for (const Index x : charts_of_u) {
        Vec2 sum = Vec2::Zero(), p;
        bool holds_ring = true;
        for (const Index w : ring) {
          holds_ring = holds_ring && charts.extended_point(x, h.parameter[w], p);
          sum += p;
        }
        if (!holds_ring) continue;
        DomainPoint moved;
        if (charts.locate_in_extended(x, sum / static_cast<double>(ring.size()), moved) < -1e-12) continue;
        moved.barycentric = moved.barycentric.cwiseMax(0.0);
        moved.barycentric /= moved.barycentric.sum();
        h.parameter[u] = moved;
        break;
      }
    }
    vertices.clear();
    folded = find_folds(mesh, charts, &vertices);
  }
  return folded;
}

}  // namespace

Hierarchy build_hierarchy(const IndexedMesh& mesh, const HierarchySettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  check_settings(mesh, settings);
  const Connectivity topology(mesh);
  check_topology(mesh, topology);

  Hierarchy result;
  const std::unordered_set<std::uint64_t> constrained = constrained_edges(mesh, topology, settings, result.feature_edges);
  LevelMesh level(mesh, constrained, settings.max_normal_cone_degrees, settings.keep_triangles_in_stars);
  const std::size_t n = mesh.vertex_count();
  std::vector<std::uint8_t> fixed(n, 0);
  for (const Index v : settings.feature_vertices) fixed[v] = 1;
  std::vector<Index> alive;
  for (Index v = 0; v < n; ++v) {
    if (!level.is_alive(v)) continue;
    alive.push_back(v);
    const std::size_t degree = level.constrained_degree(v);
    if (degree != 0 && degree != 2) fixed[v] = 1;  // darts and corners
  }
  // A triangle holding both constrained edges of a vertex would collapse onto the straightened path if that
  // vertex went (a boundary corner of valence 2, a sharp turn of a feature path): keep such vertices.
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (int k = 0; k < 3; ++k) {
      const Index v = t[k];
      if (level.is_constrained(v, t[(k + 1) % 3]) && level.is_constrained(v, t[(k + 2) % 3])) fixed[v] = 1;
    }
  }
  for (const Index v : alive) result.fixed_vertices += fixed[v];
  result.level_vertices.push_back(alive.size());
  while (remove_level(level, fixed, settings, alive) > 0) result.level_vertices.push_back(alive.size());
  result.levels = static_cast<int>(result.level_vertices.size());

  // Compact the last level into the base domain.
  result.original_to_base.assign(n, kInvalidIndex);
  for (const Index v : alive) {
    result.original_to_base[v] = static_cast<Index>(result.base_to_original.size());
    result.base_to_original.push_back(v);
    result.base.positions.push_back(mesh.positions[v]);
  }
  std::vector<Index> face_to_base(level.face_slots(), kInvalidIndex);
  for (Index f = 0; f < level.face_slots(); ++f) {
    if (!level.is_face_alive(f)) continue;
    face_to_base[f] = static_cast<Index>(result.base.face_count());
    const Face& t = level.face(f);
    result.base.add_triangle(result.original_to_base[t[0]], result.original_to_base[t[1]],
                             result.original_to_base[t[2]]);
  }
  result.parameter.resize(n);
  for (Index v = 0; v < n; ++v) {
    DomainPoint& p = result.parameter[v];
    if (result.original_to_base[v] != kInvalidIndex) {
      const Index f = level.vertex_faces(v).front();
      p.face = face_to_base[f];
      const Face& t = level.face(f);
      p.barycentric = Vec3(t[0] == v, t[1] == v, t[2] == v);
    } else if (level.parameter(v).face != kInvalidIndex) {
      p.face = face_to_base[level.parameter(v).face];
      p.barycentric = level.parameter(v).barycentric;
    }
  }
  for (const std::uint64_t key : level.constrained_edges()) {
    const Index a = static_cast<Index>(key >> 32), b = static_cast<Index>(key & 0xffffffffu);
    const Index ba = result.original_to_base[a], bb = result.original_to_base[b];
    result.base_feature_edges.push_back({std::min(ba, bb), std::max(ba, bb)});
  }
  std::sort(result.base_feature_edges.begin(), result.base_feature_edges.end());
  result.folded_triangles = repair_folds(mesh, topology, constrained, result);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace meshlod::maps
