// Loop, modified butterfly and √3 subdivision, and the subdivide() dispatch.
//
// Loop is the fast path: after one Connectivity build for the input, every later level's edges are derived by
// construction (each edge has two children, each face three interior edges), so a level costs a few linear passes
// over flat arrays and no sorting or hashing:
//
//              c                       face f = (a, b, c), edges e0 = ab, e1 = bc, e2 = ca, midpoints m_k = V + e_k
//             / \                      children 4f+0 = (a, m0, m2)   4f+1 = (m0, b, m1)
//           m2---m1                             4f+2 = (m2, m1, c)   4f+3 = (m0, m1, m2)
//           / \ / \                    child edges of e: 2e = (ev0, m), 2e+1 = (m, ev1)
//          a---m0--b                   interior edges 2E + 3f + {0, 1, 2} = m0m1, m1m2, m2m0
#include "meshlod/geometry/subdivision.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <type_traits>

#include <sys/mman.h>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/geometry/curvature.hpp"
#include "subdivision_schemes.hpp"

namespace meshlod::geometry {
namespace detail {
namespace {

constexpr double kPi = std::numbers::pi;

/// Loop's weight per neighbour for an interior vertex of valence n.
double loop_beta(std::size_t n) {
  if (n == 6) return 1.0 / 16;
  const double c = 3.0 / 8 + 0.25 * std::cos(2 * kPi / static_cast<double>(n));
  return (5.0 / 8 - c * c) / static_cast<double>(n);
}

/// Resizes a vector whose every element will be overwritten. Faulting in fresh pages one by one is most of the time
/// of a Loop step on a virtual machine (~14 µs a 4 KiB page here: 2 164 faults were 30 of the 32 ms of icosphere(4)
/// ×3; docs/GEOMETRY.md), so a fresh buffer is asked to be backed by transparent huge pages where it spans whole
/// ones, and all its pages are then populated by one madvise call instead of one fault each (Linux ≥ 5.14; older
/// kernels refuse the advice and the pages fault in as before). Both are hints: the contents are unaffected.
template <typename Vector>
void resize_for_overwrite(Vector& v, std::size_t n) {
  using T = typename Vector::value_type;
  if (v.capacity() < n) {
    Vector fresh;
    fresh.reserve(n);
    const auto data = reinterpret_cast<std::uintptr_t>(fresh.data());
    auto advise = [&](std::uintptr_t unit, int advice) {
      const std::uintptr_t begin = (data + unit - 1) & ~(unit - 1), end = (data + n * sizeof(T)) & ~(unit - 1);
      if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, advice);
    };
    advise(std::uintptr_t{2} << 20, MADV_HUGEPAGE);
#ifdef MADV_POPULATE_WRITE
    advise(std::uintptr_t{4} << 10, MADV_POPULATE_WRITE);
#endif
    v.swap(fresh);
  }
  v.resize(n);
}

/// An allocator that default-initializes: resize() leaves integers uninitialized instead of zeroing them, which
/// saves a memset pass over buffers that are overwritten anyway.
template <typename T>
struct DefaultInitAllocator : std::allocator<T> {
  template <typename U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  using std::allocator<T>::allocator;
  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
template <typename T>
using Buffer = std::vector<T, DefaultInitAllocator<T>>;

/// One level of a triangle mesh with its edges, in flat arrays.
struct TriLevel {
  std::vector<Vec3> positions;
  std::vector<Index> tris;          ///< 3 per face
  Buffer<Index> face_edges;         ///< 3 per face: the edge from corner k to corner k+1
  Buffer<Index> edge_vertices;      ///< 2 per edge
  Buffer<std::uint8_t> sharp;       ///< per edge: boundary, non-manifold or crease
};

/// Level 0 from the Connectivity of the input, with the creases of the settings.
TriLevel make_level(IndexedMesh& mesh, const CreaseSet& creases, double crease_angle_degrees,
                    std::size_t* crease_count) {
  const Connectivity topology(mesh);
  TriLevel level;
  level.tris = std::move(mesh.indices);
  level.positions = std::move(mesh.positions);
  const std::size_t nh = topology.halfedge_count(), ne = topology.edge_count();
  level.face_edges.resize(nh);
  for (Index h = 0; h < nh; ++h) level.face_edges[h] = topology.edge(h);
  level.edge_vertices.resize(2 * ne);
  level.sharp.assign(ne, 0);
  std::vector<double> dihedral;
  if (crease_angle_degrees < 180) {
    IndexedMesh view;  // dihedral_angles reads positions and indices only
    view.positions = level.positions;
    view.indices = level.tris;
    dihedral = dihedral_angles(view, topology);
  }
  const double threshold = crease_angle_degrees * kPi / 180;
  std::size_t marked = 0;
  for (Index e = 0; e < ne; ++e) {
    const Index h = topology.edge_halfedge(e);
    const Index a = topology.source(h), b = topology.target(h);
    level.edge_vertices[2 * e] = a;
    level.edge_vertices[2 * e + 1] = b;
    const bool is_unpaired = topology.edge_face_count(e) != 2;
    const bool is_crease = (!creases.pairs.empty() && creases.contains(a, b)) ||
                           (!dihedral.empty() && std::abs(dihedral[e]) > threshold);
    level.sharp[e] = is_unpaired || is_crease;
    if (is_crease && !is_unpaired) ++marked;
  }
  if (crease_count) *crease_count = marked;
  return level;
}

/// The per-vertex sums the vertex rules need, from one pass over the edges.
struct VertexSums {
  std::vector<Vec3> neighbours, sharp_neighbours;
  std::vector<Index> valence, sharp_count;
};

void accumulate_vertex_sums(const TriLevel& level, VertexSums& sums) {
  const std::size_t nv = level.positions.size(), ne = level.sharp.size();
  sums.neighbours.assign(nv, Vec3::Zero());
  sums.sharp_neighbours.assign(nv, Vec3::Zero());
  sums.valence.assign(nv, 0);
  sums.sharp_count.assign(nv, 0);
  const Vec3* p = level.positions.data();
  for (std::size_t e = 0; e < ne; ++e) {
    const Index a = level.edge_vertices[2 * e], b = level.edge_vertices[2 * e + 1];
    sums.neighbours[a] += p[b];
    sums.neighbours[b] += p[a];
    ++sums.valence[a];
    ++sums.valence[b];
    if (level.sharp[e]) {
      sums.sharp_neighbours[a] += p[b];
      sums.sharp_neighbours[b] += p[a];
      ++sums.sharp_count[a];
      ++sums.sharp_count[b];
    }
  }
}

/// The 1→4 split of the faces, with (if `with_edges`) the edges of the new level.
void split_faces(const TriLevel& level, TriLevel& next, bool with_edges) {
  const auto nv = static_cast<Index>(level.positions.size());
  const auto ne = static_cast<Index>(level.sharp.size());
  const std::size_t nf = level.tris.size() / 3;
  resize_for_overwrite(next.tris, 12 * nf);
  if (with_edges) {
    resize_for_overwrite(next.face_edges, 12 * nf);
    resize_for_overwrite(next.edge_vertices, 2 * (2 * std::size_t{ne} + 3 * nf));
    resize_for_overwrite(next.sharp, 2 * std::size_t{ne} + 3 * nf);
    for (Index e = 0; e < ne; ++e) {
      const Index a = level.edge_vertices[2 * e], b = level.edge_vertices[2 * e + 1], m = nv + e;
      Index* ev = &next.edge_vertices[4 * std::size_t{e}];
      ev[0] = a, ev[1] = m, ev[2] = m, ev[3] = b;
      next.sharp[2 * e] = next.sharp[2 * e + 1] = level.sharp[e];
    }
    std::fill(next.sharp.begin() + 2 * std::size_t{ne}, next.sharp.end(), std::uint8_t{0});
  }
  const Index* ev = level.edge_vertices.data();
  // Every face writes only its own children, so the faces split in parallel (and fault in the fresh pages of the
  // output in parallel); the result does not depend on the thread count.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 1 << 14), [&](const tbb::blocked_range<std::size_t>& range) {
  for (std::size_t f = range.begin(); f < range.end(); ++f) {
    const Index a = level.tris[3 * f], b = level.tris[3 * f + 1], c = level.tris[3 * f + 2];
    const Index e0 = level.face_edges[3 * f], e1 = level.face_edges[3 * f + 1], e2 = level.face_edges[3 * f + 2];
    const Index m0 = nv + e0, m1 = nv + e1, m2 = nv + e2;
    Index* t = &next.tris[12 * f];
    t[0] = a, t[1] = m0, t[2] = m2;
    t[3] = m0, t[4] = b, t[5] = m1;
    t[6] = m2, t[7] = m1, t[8] = c;
    t[9] = m0, t[10] = m1, t[11] = m2;
    if (!with_edges) continue;
    auto child = [&](Index e, Index x) { return ev[2 * e] == x ? 2 * e : 2 * e + 1; };
    const auto interior = static_cast<Index>(2 * std::size_t{ne} + 3 * f);
    Index* fe = &next.face_edges[12 * f];
    fe[0] = child(e0, a), fe[1] = interior + 2, fe[2] = child(e2, a);
    fe[3] = child(e0, b), fe[4] = child(e1, b), fe[5] = interior;
    fe[6] = interior + 1, fe[7] = child(e1, c), fe[8] = child(e2, c);
    fe[9] = interior, fe[10] = interior + 1, fe[11] = interior + 2;
    Index* iv = &next.edge_vertices[2 * std::size_t{interior}];
    iv[0] = m0, iv[1] = m1, iv[2] = m1, iv[3] = m2, iv[4] = m2, iv[5] = m0;
  }
  });
}

/// Per-vertex counters reused from level to level.
struct LoopScratch {
  std::vector<Index> valence, sharp_count;
  std::vector<Vec3> sharp_sum;
};

/// One Loop step. The vertex and edge points are accumulated in place in next.positions (the neighbour sums of the
/// old vertices, then the rule; ⅜(a + b), then ⅛ of each opposite corner), so a step touches no other Vec3 array.
void loop_step(const TriLevel& level, TriLevel& next, LoopScratch& scratch, bool with_edges) {
  const std::size_t nv = level.positions.size(), ne = level.sharp.size(), nf = level.tris.size() / 3;
  const Vec3* p = level.positions.data();
  resize_for_overwrite(next.positions, nv + ne);
  Vec3* vertex_point = next.positions.data();
  Vec3* edge_point = vertex_point + nv;
  const bool has_sharp = std::find(level.sharp.begin(), level.sharp.end(), std::uint8_t{1}) != level.sharp.end();
  scratch.valence.assign(nv, 0);
  if (has_sharp) {
    scratch.sharp_count.assign(nv, 0);
    scratch.sharp_sum.assign(nv, Vec3::Zero());
  }
  std::fill(vertex_point, vertex_point + nv, Vec3::Zero());
  const Index* ev = level.edge_vertices.data();
  for (std::size_t e = 0; e < ne; ++e) {
    const Index a = ev[2 * e], b = ev[2 * e + 1];
    vertex_point[a] += p[b];
    vertex_point[b] += p[a];
    ++scratch.valence[a];
    ++scratch.valence[b];
    if (level.sharp[e]) {
      edge_point[e] = 0.5 * (p[a] + p[b]);
      scratch.sharp_sum[a] += p[b];
      scratch.sharp_sum[b] += p[a];
      ++scratch.sharp_count[a];
      ++scratch.sharp_count[b];
    } else {
      edge_point[e] = 0.375 * (p[a] + p[b]);
    }
  }
  for (std::size_t f = 0; f < nf; ++f) {
    const Index* t = &level.tris[3 * f];
    const Index* fe = &level.face_edges[3 * f];
    for (int k = 0; k < 3; ++k) {
      if (!level.sharp[fe[k]]) edge_point[fe[k]] += 0.125 * p[t[(k + 2) % 3]];
    }
  }
  for (std::size_t v = 0; v < nv; ++v) {
    const Index n = scratch.valence[v], sharp = has_sharp ? scratch.sharp_count[v] : 0;
    if (sharp == 2) {
      vertex_point[v] = 0.75 * p[v] + 0.125 * scratch.sharp_sum[v];
    } else if (sharp > 2 || n == 0) {
      vertex_point[v] = p[v];
    } else {
      const double beta = loop_beta(n);
      vertex_point[v] = (1 - static_cast<double>(n) * beta) * p[v] + beta * vertex_point[v];
    }
  }
  split_faces(level, next, with_edges);
}

void apply_loop_limit(TriLevel& level) {
  VertexSums sums;
  accumulate_vertex_sums(level, sums);
  for (std::size_t v = 0; v < level.positions.size(); ++v) {
    const Index sharp = sums.sharp_count[v], n = sums.valence[v];
    Vec3& x = level.positions[v];
    if (sharp == 2) {
      x = (4 * x + sums.sharp_neighbours[v]) / 6;
    } else if (sharp <= 1 && n > 0) {
      const double epsilon = 3.0 / (8.0 * loop_beta(n));
      x = (epsilon * x + sums.neighbours[v]) / (epsilon + static_cast<double>(n));
    }
  }
}

void repeat_materials(IndexedMesh& mesh, std::size_t children_per_face) {
  if (mesh.face_materials.empty()) return;
  std::vector<std::int32_t> materials(mesh.face_materials.size() * children_per_face);
  for (std::size_t i = 0; i < materials.size(); ++i) materials[i] = mesh.face_materials[i / children_per_face];
  mesh.face_materials = std::move(materials);
}

/// Keeps positions, indices, face_offsets and materials; drops every other attribute.
void drop_vertex_attributes(IndexedMesh& mesh) {
  mesh.normals.clear();
  mesh.colors.clear();
  mesh.uvs.clear();
  mesh.channels.clear();
  mesh.corner_normals = {};
  mesh.corner_uvs = {};
}

void require_triangles(const IndexedMesh& mesh, const char* scheme) {
  if (!mesh.is_triangle_mesh()) {
    throw InvalidInput(fmt::format("subdivide: {} needs a triangle mesh (call triangulate first)", scheme));
  }
}

}  // namespace

bool CreaseSet::contains(Index a, Index b) const {
  const std::array<Index, 2> key{std::min(a, b), std::max(a, b)};
  return std::binary_search(pairs.begin(), pairs.end(), key);
}

CreaseSet make_crease_set(const IndexedMesh& mesh, const SubdivisionSettings& settings) {
  CreaseSet set;
  for (const auto& [a, b] : settings.crease_edges) {
    if (a >= mesh.vertex_count() || b >= mesh.vertex_count()) {
      throw InvalidInput(fmt::format("subdivide: crease edge ({}, {}) names a vertex >= {}", a, b,
                                     mesh.vertex_count()));
    }
    set.pairs.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(set.pairs.begin(), set.pairs.end());
  set.pairs.erase(std::unique(set.pairs.begin(), set.pairs.end()), set.pairs.end());
  return set;
}

void loop_subdivide(IndexedMesh& mesh, const SubdivisionSettings& settings, SubdivisionResult& result) {
  require_triangles(mesh, "loop");
  const CreaseSet creases = make_crease_set(mesh, settings);
  TriLevel level = make_level(mesh, creases, settings.crease_angle_degrees, &result.crease_edges);
  if (!creases.pairs.empty()) {
    std::size_t found = 0;
    for (std::size_t e = 0; e < level.sharp.size(); ++e) {
      found += level.sharp[e] && creases.contains(level.edge_vertices[2 * e], level.edge_vertices[2 * e + 1]);
    }
    result.ignored_creases = creases.pairs.size() - std::min(found, creases.pairs.size());
  }
  TriLevel next;
  LoopScratch scratch;
  for (int i = 0; i < settings.iterations; ++i) {
    // The last level needs its edges only for the limit projection.
    const bool with_edges = i + 1 < settings.iterations || settings.limit_positions;
    loop_step(level, next, scratch, with_edges);
    std::swap(level, next);
    repeat_materials(mesh, 4);
  }
  if (settings.limit_positions) apply_loop_limit(level);
  mesh.positions = std::move(level.positions);
  mesh.indices = std::move(level.tris);
}

void butterfly_subdivide(IndexedMesh& mesh, int iterations) {
  require_triangles(mesh, "butterfly");
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const Connectivity topology(mesh);
    const std::vector<Vec3>& p = mesh.positions;
    const std::size_t nv = p.size();
    std::vector<Index> valence(nv, 0);
    for (Index e = 0; e < topology.edge_count(); ++e) {
      const Index h = topology.edge_halfedge(e);
      ++valence[topology.source(h)];
      ++valence[topology.target(h)];
    }
    // The vertex across the edge of half-edge x from x's face, or its reflection when x has no opposite.
    auto wing = [&](Index x) -> Vec3 {
      const Index o = topology.opposite(x);
      if (o != kInvalidIndex) return p[topology.source(Connectivity::prev(o))];
      return p[topology.source(x)] + p[topology.target(x)] - p[topology.source(Connectivity::prev(x))];
    };
    auto is_interior = [&](Index v) { return !topology.is_boundary_vertex(v) && topology.is_manifold_vertex(v); };
    std::vector<Index> ring;
    // Zorin's stencil of extraordinary interior vertex v for the edge towards its neighbour w.
    auto extraordinary = [&](Index v, Index w) -> Vec3 {
      ring.clear();
      topology.for_each_outgoing(v, [&](Index h) { ring.push_back(topology.target(h)); });
      const std::size_t k = ring.size();
      const std::size_t start = static_cast<std::size_t>(std::find(ring.begin(), ring.end(), w) - ring.begin());
      Vec3 sum = 0.75 * p[v];
      for (std::size_t j = 0; j < k; ++j) {
        double s;
        if (k == 3) {
          s = j == 0 ? 5.0 / 12 : -1.0 / 12;
        } else if (k == 4) {
          s = j == 0 ? 3.0 / 8 : (j == 2 ? -1.0 / 8 : 0.0);
        } else {
          const double x = 2 * kPi * static_cast<double>(j) / static_cast<double>(k);
          s = (0.25 + std::cos(x) + 0.5 * std::cos(2 * x)) / static_cast<double>(k);
        }
        sum += s * p[ring[(start + j) % k]];
      }
      return sum;
    };
    std::vector<Vec3> edge_points(topology.edge_count());
    for (Index e = 0; e < topology.edge_count(); ++e) {
      const Index h = topology.edge_halfedge(e), o = topology.opposite(h);
      const Index a = topology.source(h), b = topology.target(h);
      if (topology.is_boundary_edge(e)) {
        // 4-point rule along the boundary: the neighbours of a and b on the boundary loop.
        Index x = h;  // counter-clockwise around a to the boundary half-edge entering a
        while (topology.opposite(Connectivity::prev(x)) != kInvalidIndex) x = topology.opposite(Connectivity::prev(x));
        const Index before = topology.source(Connectivity::prev(x));
        Index y = Connectivity::next(h);  // clockwise around b to the boundary half-edge leaving b
        while (topology.opposite(y) != kInvalidIndex) y = Connectivity::next(topology.opposite(y));
        const Index after = topology.target(y);
        edge_points[e] = 9.0 / 16 * (p[a] + p[b]) - 1.0 / 16 * (p[before] + p[after]);
        continue;
      }
      if (o == kInvalidIndex) {  // non-manifold or inconsistent: no stencil, take the midpoint
        edge_points[e] = 0.5 * (p[a] + p[b]);
        continue;
      }
      const bool a_irregular = is_interior(a) && valence[a] != 6, b_irregular = is_interior(b) && valence[b] != 6;
      if (!a_irregular && !b_irregular) {
        const Vec3 c = p[topology.source(Connectivity::prev(h))], d = p[topology.source(Connectivity::prev(o))];
        edge_points[e] = 0.5 * (p[a] + p[b]) + 0.125 * (c + d) -
                         0.0625 * (wing(Connectivity::next(h)) + wing(Connectivity::prev(h)) +
                                   wing(Connectivity::next(o)) + wing(Connectivity::prev(o)));
      } else if (a_irregular && b_irregular) {
        edge_points[e] = 0.5 * (extraordinary(a, b) + extraordinary(b, a));
      } else {
        edge_points[e] = a_irregular ? extraordinary(a, b) : extraordinary(b, a);
      }
    }
    TriLevel level, next;
    level.positions = std::move(mesh.positions);
    level.tris = std::move(mesh.indices);
    level.face_edges.resize(topology.halfedge_count());
    for (Index h = 0; h < topology.halfedge_count(); ++h) level.face_edges[h] = topology.edge(h);
    level.edge_vertices.resize(2 * topology.edge_count());
    level.sharp.assign(topology.edge_count(), 0);
    for (Index e = 0; e < topology.edge_count(); ++e) {
      level.edge_vertices[2 * e] = topology.source(topology.edge_halfedge(e));
      level.edge_vertices[2 * e + 1] = topology.target(topology.edge_halfedge(e));
    }
    split_faces(level, next, false);
    level.positions.insert(level.positions.end(), edge_points.begin(), edge_points.end());
    mesh.positions = std::move(level.positions);
    mesh.indices = std::move(next.tris);
    repeat_materials(mesh, 4);
  }
}

void sqrt3_subdivide(IndexedMesh& mesh, int iterations) {
  require_triangles(mesh, "sqrt3");
  for (int iteration = 0; iteration < iterations; ++iteration) {
    const Connectivity topology(mesh);
    const std::vector<Vec3>& p = mesh.positions;
    const auto nv = static_cast<Index>(p.size());
    const std::size_t nf = mesh.face_count();
    std::vector<Vec3> positions(nv + nf);
    std::vector<Vec3> sum(nv, Vec3::Zero());
    std::vector<Index> valence(nv, 0);
    for (Index e = 0; e < topology.edge_count(); ++e) {
      const Index h = topology.edge_halfedge(e);
      const Index a = topology.source(h), b = topology.target(h);
      sum[a] += p[b], sum[b] += p[a];
      ++valence[a], ++valence[b];
    }
    for (Index v = 0; v < nv; ++v) {
      const double n = valence[v];
      if (topology.is_boundary_vertex(v) || n == 0) {
        positions[v] = p[v];
        continue;
      }
      const double alpha = (4 - 2 * std::cos(2 * kPi / n)) / 9;
      positions[v] = (1 - alpha) * p[v] + alpha / n * sum[v];
    }
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = mesh.triangle(f);
      positions[nv + f] = (p[t[0]] + p[t[1]] + p[t[2]]) / 3;
    }
    // Each old half-edge yields the triangle (its source, its face's centroid, the opposite face's centroid) side:
    // a paired edge becomes two triangles across the flipped edge, an unpaired one keeps (a, b, centroid).
    std::vector<Index> tris;
    tris.reserve(9 * nf);
    std::vector<std::int32_t> materials;
    for (std::size_t f = 0; f < nf; ++f) {
      for (Index k = 0; k < 3; ++k) {
        const Index h = static_cast<Index>(3 * f) + k, o = topology.opposite(h);
        const Index a = topology.source(h), b = topology.target(h), cf = nv + static_cast<Index>(f);
        if (o == kInvalidIndex) {
          tris.insert(tris.end(), {a, b, cf});
        } else {
          // Of the two triangles across the flipped edge, h's face owns the one at h's target.
          tris.insert(tris.end(), {b, cf, nv + Connectivity::face(o)});
        }
        if (!mesh.face_materials.empty()) materials.push_back(mesh.face_materials[f]);
      }
    }
    mesh.positions = std::move(positions);
    mesh.indices = std::move(tris);
    mesh.face_materials = std::move(materials);
  }
}

}  // namespace detail

SubdivisionResult subdivide(IndexedMesh& mesh, const SubdivisionSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  if (settings.iterations < 0) throw InvalidInput(fmt::format("subdivide: iterations = {} < 0", settings.iterations));
  check_consistent(mesh);
  SubdivisionResult result;
  result.vertices_before = mesh.vertex_count();
  result.faces_before = mesh.face_count();
  detail::drop_vertex_attributes(mesh);
  switch (settings.scheme) {
    case SubdivisionScheme::loop: detail::loop_subdivide(mesh, settings, result); break;
    case SubdivisionScheme::butterfly: detail::butterfly_subdivide(mesh, settings.iterations); break;
    case SubdivisionScheme::sqrt3: detail::sqrt3_subdivide(mesh, settings.iterations); break;
    case SubdivisionScheme::catmull_clark: detail::catmull_clark_subdivide(mesh, settings, result); break;
    case SubdivisionScheme::doo_sabin: detail::doo_sabin_subdivide(mesh, settings.iterations); break;
  }
  result.iterations = settings.iterations;
  result.vertices_after = mesh.vertex_count();
  result.faces_after = mesh.face_count();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void project_to_loop_limit(IndexedMesh& mesh) {
  detail::require_triangles(mesh, "the Loop limit");
  detail::TriLevel level = detail::make_level(mesh, {}, 180, nullptr);
  detail::apply_loop_limit(level);
  mesh.positions = std::move(level.positions);
  mesh.indices = std::move(level.tris);
}

}  // namespace meshlod::geometry
