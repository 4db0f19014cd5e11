// Loop, modified butterfly and √3 subdivision, and the subdivide() dispatch.
//
// Loop is the fast path. After one Connectivity build for the input, every later level's faces and edges follow
// from the split rule in closed form, so they are never stored: a face of level k is found by descending from its
// input face, an edge by halving its input edge or the interior edge of the level where it was born. Only each
// level's positions are kept, and they live in the output's own buffers (LoopBuffers), so a call touches little
// more memory than its output (fresh pages cost more than the arithmetic done on them; docs/GEOMETRY.md):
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
#include <new>
#include <numbers>
#include <type_traits>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/error.hpp"
#include "core/detail/populated_reserve.hpp"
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

/// Resizes a vector whose every element will be overwritten, on populated pages (first touches are most of a Loop
/// call's time on a virtual machine; src/core/detail/populated_reserve.hpp).
template <typename Vector>
void resize_for_overwrite(Vector& v, std::size_t n) {
  meshlod::detail::reserve_populated(v, n);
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

/// Level 0 of a triangle mesh with its edges, in flat arrays; every later level follows from it (see the top).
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

/// Vertex, edge and face counts of one level.
struct LevelSize {
  std::size_t vertices, edges, faces;
};

/// The sizes of levels 0..levels. Throws InvalidInput when the last level would not fit 32-bit indices.
std::vector<LevelSize> level_sizes(const TriLevel& base, int levels) {
  std::vector<LevelSize> sizes{{base.positions.size(), base.sharp.size(), base.tris.size() / 3}};
  for (int k = 0; k < levels; ++k) {
    const LevelSize s = sizes.back();
    sizes.push_back({s.vertices + s.edges, 2 * s.edges + 3 * s.faces, 4 * s.faces});
    if (sizes.back().vertices >= kInvalidIndex || sizes.back().edges >= kInvalidIndex ||
        3 * sizes.back().faces >= kInvalidIndex) {
      throw InvalidInput(fmt::format("subdivide: {} iterations of a mesh with {} faces give {} faces, beyond 32-bit "
                                     "indices",
                                     levels, sizes[0].faces, sizes.back().faces));
    }
  }
  return sizes;
}

/// A face of some level as the split rule derives it: corners, edges (k: corner k → k+1), the first vertex of each
/// edge as stored (it tells which half of a split edge touches which corner) and the edges' sharpness (bit k).
struct Face {
  std::array<Index, 3> v, e, first;
  unsigned sharp;
};

Face base_face(const TriLevel& base, std::size_t f) {
  Face face{};
  for (std::size_t k = 0; k < 3; ++k) {
    face.v[k] = base.tris[3 * f + k];
    face.e[k] = base.face_edges[3 * f + k];
    face.first[k] = base.edge_vertices[2 * std::size_t{face.e[k]}];
    face.sharp |= unsigned{base.sharp[face.e[k]]} << k;
  }
  return face;
}

/// The children 4f + 0..3 of face f of a level of `size`, with the edge numbering of the top of the file.
std::array<Face, 4> children(const Face& p, const LevelSize& size, std::size_t f) {
  const auto nv = static_cast<Index>(size.vertices);
  const Index m0 = nv + p.e[0], m1 = nv + p.e[1], m2 = nv + p.e[2];
  const auto interior = static_cast<Index>(2 * size.edges + 3 * f);
  // The half of edge k that touches corner x (half 2e starts at the edge's first vertex) and its first vertex.
  auto half = [&](std::size_t k, Index x) { return 2 * p.e[k] + static_cast<Index>(p.first[k] != x); };
  auto first = [&](std::size_t k, Index h) { return (h & 1) ? nv + p.e[k] : p.first[k]; };
  const Index s0 = half(0, p.v[0]), t0 = half(0, p.v[1]), s1 = half(1, p.v[1]), t1 = half(1, p.v[2]);
  const Index s2 = half(2, p.v[2]), t2 = half(2, p.v[0]);
  return {{{{p.v[0], m0, m2}, {s0, interior + 2, t2}, {first(0, s0), m2, first(2, t2)}, p.sharp & 0b101u},
           {{m0, p.v[1], m1}, {t0, s1, interior}, {first(0, t0), first(1, s1), m0}, p.sharp & 0b011u},
           {{m2, m1, p.v[2]}, {interior + 1, t1, s2}, {m1, first(1, t1), first(2, s2)}, p.sharp & 0b110u},
           {{m0, m1, m2}, {interior, interior + 1, interior + 2}, {m0, m1, m2}, 0u}}};
}

/// Calls visit(f, face) for the faces of level `depth` that descend from face f of `level`, in the order of f.
template <typename Visit>
void descend(const LevelSize* sizes, int level, int depth, std::size_t f, const Face& face, Visit& visit) {
  if (level == depth) {
    visit(f, face);
    return;
  }
  const std::array<Face, 4> kids = children(face, sizes[level], f);
  for (std::size_t c = 0; c < 4; ++c) {
    if (level + 1 == depth) {
      visit(4 * f + c, kids[c]);  // not a call deeper: most faces are leaves
    } else {
      descend(sizes, level + 1, depth, 4 * f + c, kids[c], visit);
    }
  }
}

/// Calls visit(f, face) for every face of level `depth`, in the order of f.
template <typename Visit>
void for_each_face(const TriLevel& base, const LevelSize* sizes, int depth, Visit&& visit) {
  for (std::size_t f = 0; f < sizes[0].faces; ++f) descend(sizes, 0, depth, f, base_face(base, f), visit);
}

/// Calls visit(e, a, b, sharp) for the edges of level `depth` that descend from edge e = (a, b) of `level`.
template <typename Visit>
void halve(const LevelSize* sizes, int level, int depth, std::size_t e, Index a, Index b, bool sharp,
           Visit& visit) {
  if (level == depth) {
    visit(e, a, b, sharp);
    return;
  }
  const auto m = static_cast<Index>(sizes[level].vertices + e);
  if (level + 1 == depth) {
    visit(2 * e, a, m, sharp);
    visit(2 * e + 1, m, b, sharp);
    return;
  }
  halve(sizes, level + 1, depth, 2 * e, a, m, sharp, visit);
  halve(sizes, level + 1, depth, 2 * e + 1, m, b, sharp, visit);
}

/// Calls visit(e, a, b, sharp) for every edge (a, b) of level `depth`, in the order of e: the halves of the input's
/// edges come first, then those of the interior edges of each level's faces.
template <typename Visit>
void for_each_edge(const TriLevel& base, const LevelSize* sizes, int depth, Visit&& visit) {
  for (std::size_t e = 0; e < sizes[0].edges; ++e) {
    halve(sizes, 0, depth, e, base.edge_vertices[2 * e], base.edge_vertices[2 * e + 1], base.sharp[e] != 0, visit);
  }
  for (int level = 0; level < depth; ++level) {
    const auto nv = static_cast<Index>(sizes[level].vertices);
    for_each_face(base, sizes, level, [&](std::size_t f, const Face& face) {
      const std::array<Index, 3> m{nv + face.e[0], nv + face.e[1], nv + face.e[2]};
      const std::size_t interior = 2 * sizes[level].edges + 3 * f;
      for (std::size_t k = 0; k < 3; ++k) halve(sizes, level + 1, depth, interior + k, m[k], m[(k + 1) % 3], false, visit);
    });
  }
}

/// Writes the triangles of level `levels` ≥ 1 (3 per face) to `out`.
void write_triangles(const TriLevel& base, const LevelSize* sizes, int levels, Index* out) {
  const int depth = levels - 1;
  // Every input face writes only its own descendants, so the input faces are split in parallel; the result does
  // not depend on the thread count.
  const std::size_t grain = std::max<std::size_t>(1, (std::size_t{1} << 14) >> (2 * std::min(depth, 7)));
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, sizes[0].faces, grain),
                    [&](const tbb::blocked_range<std::size_t>& range) {
    const auto nv = static_cast<Index>(sizes[depth].vertices);
    auto write = [&](std::size_t f, const Face& face) {
      const Index m0 = nv + face.e[0], m1 = nv + face.e[1], m2 = nv + face.e[2];
      Index* t = out + 12 * f;
      t[0] = face.v[0], t[1] = m0, t[2] = m2;
      t[3] = m0, t[4] = face.v[1], t[5] = m1;
      t[6] = m2, t[7] = m1, t[8] = face.v[2];
      t[9] = m0, t[10] = m1, t[11] = m2;
    };
    for (std::size_t f = range.begin(); f < range.end(); ++f) descend(sizes, 0, depth, f, base_face(base, f), write);
  });
}

/// Per-vertex counters of one step.
struct StepCounters {
  Index* valence;
  Index* sharp_count;  ///< with sharp_sum, only when the mesh has sharp edges
  Vec3* sharp_sum;
};

/// One Loop step from level k (positions p) to level k + 1 (positions out: the vertex points, then the edge
/// points). They are accumulated in place in `out` (the neighbour sums of the old vertices, then the rule;
/// ⅜(a + b), then ⅛ of each opposite corner).
void loop_step(const TriLevel& base, const LevelSize* sizes, int k, bool has_sharp, const Vec3* p, Vec3* out,
               const StepCounters& counters) {
  const std::size_t nv = sizes[k].vertices;
  Vec3* vertex_point = out;
  Vec3* edge_point = out + nv;
  Index* valence = counters.valence;
  std::fill_n(valence, nv, Index{0});
  if (has_sharp) {
    std::fill_n(counters.sharp_count, nv, Index{0});
    std::fill_n(counters.sharp_sum, nv, Vec3::Zero());
  }
  std::fill_n(vertex_point, nv, Vec3::Zero());
  for_each_edge(base, sizes, k, [&](std::size_t e, Index a, Index b, bool sharp) {
    vertex_point[a] += p[b];
    vertex_point[b] += p[a];
    ++valence[a];
    ++valence[b];
    if (sharp) {
      edge_point[e] = 0.5 * (p[a] + p[b]);
      counters.sharp_sum[a] += p[b];
      counters.sharp_sum[b] += p[a];
      ++counters.sharp_count[a];
      ++counters.sharp_count[b];
    } else {
      edge_point[e] = 0.375 * (p[a] + p[b]);
    }
  });
  for_each_face(base, sizes, k, [&](std::size_t, const Face& face) {
    for (std::size_t c = 0; c < 3; ++c) {
      if (!((face.sharp >> c) & 1u)) edge_point[face.e[c]] += 0.125 * p[face.v[(c + 2) % 3]];
    }
  });
  for (std::size_t v = 0; v < nv; ++v) {
    const Index n = valence[v], sharp = has_sharp ? counters.sharp_count[v] : 0;
    if (sharp == 2) {
      vertex_point[v] = 0.75 * p[v] + 0.125 * counters.sharp_sum[v];
    } else if (sharp > 2 || n == 0) {
      vertex_point[v] = p[v];
    } else {
      const double beta = loop_beta(n);
      vertex_point[v] = (1 - static_cast<double>(n) * beta) * p[v] + beta * vertex_point[v];
    }
  }
}

/// Moves the vertices of level `level` (positions x) to their Loop limit positions.
void apply_loop_limit(const TriLevel& base, const LevelSize* sizes, int level, Vec3* x) {
  const std::size_t nv = sizes[level].vertices;
  std::vector<Vec3> neighbours(nv, Vec3::Zero()), sharp_neighbours(nv, Vec3::Zero());
  std::vector<Index> valence(nv, 0), sharp_count(nv, 0);
  for_each_edge(base, sizes, level, [&](std::size_t, Index a, Index b, bool sharp) {
    neighbours[a] += x[b];
    neighbours[b] += x[a];
    ++valence[a];
    ++valence[b];
    if (sharp) {
      sharp_neighbours[a] += x[b];
      sharp_neighbours[b] += x[a];
      ++sharp_count[a];
      ++sharp_count[b];
    }
  });
  for (std::size_t v = 0; v < nv; ++v) {
    const Index sharp = sharp_count[v], n = valence[v];
    if (sharp == 2) {
      x[v] = (4 * x[v] + sharp_neighbours[v]) / 6;
    } else if (sharp <= 1 && n > 0) {
      const double epsilon = 3.0 / (8.0 * loop_beta(n));
      x[v] = (epsilon * x[v] + neighbours[v]) / (epsilon + static_cast<double>(n));
    }
  }
}

/// Where the levels of one Loop call live. Fresh pages cost more than the arithmetic done on them (docs/GEOMETRY.md),
/// so the intermediate levels live in the output's two buffers, which are written anyway: level 0 is the input's,
/// the level before the last is kept in the output triangles' buffer (it is dead before the triangles are written,
/// last), the earlier ones alternately at the front and the back of the output positions' buffer (each step reads
/// one and writes the other), the per-vertex counters after the borrowed level. What does not fit (isolated
/// vertices, triangle soups) gets a buffer of its own.
struct LoopBuffers {
  std::vector<Vec3> positions;  ///< the output's
  std::vector<Index> tris;      ///< the output's
  std::vector<Vec3*> level;     ///< positions of levels 0 .. L − 1
  StepCounters counters{};

  /// `positions` and `tris` are the output's buffers; whatever capacity they have is reused.
  LoopBuffers(TriLevel& base, const std::vector<LevelSize>& sizes, bool has_sharp, std::vector<Vec3> positions_in,
              std::vector<Index> tris_in)
      : positions(std::move(positions_in)), tris(std::move(tris_in)) {
    const std::size_t last = sizes.size() - 1, nv_last = sizes[last].vertices, nv_before = sizes[last - 1].vertices;
    resize_for_overwrite(positions, nv_last);
    resize_for_overwrite(tris, 3 * sizes[last].faces);
    level.assign(last, nullptr);
    level[0] = base.positions.data();
    static_assert(sizeof(Vec3) % sizeof(Index) == 0 && alignof(Vec3) <= __STDCPP_DEFAULT_NEW_ALIGNMENT__);
    if (last >= 2) {
      if (nv_before * (sizeof(Vec3) / sizeof(Index)) <= tris.size()) {
        auto* raw = reinterpret_cast<Vec3*>(tris.data());
        std::uninitialized_default_construct_n(raw, nv_before);  // begins the Vec3s' lifetimes; writes nothing
        level[last - 1] = std::launder(raw);
        borrowed_ = nv_before * (sizeof(Vec3) / sizeof(Index));
      } else {
        level[last - 1] = own(nv_before);
      }
    }
    // The front level k and the back level k − 1 must not overlap; the largest such pair is L − 2, L − 3.
    const bool alternate = last < 4 || sizes[last - 2].vertices + sizes[last - 3].vertices <= nv_last;
    for (std::size_t k = 1; k + 1 < last; ++k) {
      if (!alternate) {
        level[k] = own(sizes[k].vertices);
      } else {
        level[k] = (last - 2 - k) % 2 == 0 ? positions.data() : positions.data() + nv_last - sizes[k].vertices;
      }
    }
    // Every step counts over at most the vertices of level L − 1.
    const std::size_t units = nv_before * (has_sharp ? 2 : 1);
    Index* count = tris.data() + borrowed_;
    if (borrowed_ + units > tris.size()) {
      resize_for_overwrite(own_counters_, units);
      count = own_counters_.data();
    }
    counters.valence = count;
    if (has_sharp) {
      counters.sharp_count = count + nv_before;
      resize_for_overwrite(sharp_sum_, nv_before);
      counters.sharp_sum = sharp_sum_.data();
    }
  }

  /// Gives the borrowed part of `tris` back to its Index elements (the level there is dead).
  void end_borrowing() { std::uninitialized_default_construct_n(tris.data(), borrowed_); }

 private:
  Vec3* own(std::size_t n) {
    own_positions_.emplace_back();
    resize_for_overwrite(own_positions_.back(), n);
    return own_positions_.back().data();
  }

  std::size_t borrowed_ = 0;  ///< leading elements of `tris` that hold a level's positions
  std::vector<std::vector<Vec3>> own_positions_;
  std::vector<Index> own_counters_;
  std::vector<Vec3> sharp_sum_;
};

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

void loop_subdivide(IndexedMesh& mesh, const SubdivisionSettings& settings, SubdivisionResult& result,
                    std::vector<Vec3> positions, std::vector<Index> tris) {
  require_triangles(mesh, "loop");
  const CreaseSet creases = make_crease_set(mesh, settings);
  TriLevel base = make_level(mesh, creases, settings.crease_angle_degrees, &result.crease_edges);
  if (!creases.pairs.empty()) {
    std::size_t found = 0;
    for (std::size_t e = 0; e < base.sharp.size(); ++e) {
      found += base.sharp[e] && creases.contains(base.edge_vertices[2 * e], base.edge_vertices[2 * e + 1]);
    }
    result.ignored_creases = creases.pairs.size() - std::min(found, creases.pairs.size());
  }
  const int levels = settings.iterations;
  const std::vector<LevelSize> sizes = level_sizes(base, levels);
  for (int i = 0; i < levels; ++i) repeat_materials(mesh, 4);
  if (levels == 0) {
    if (settings.limit_positions) apply_loop_limit(base, sizes.data(), 0, base.positions.data());
    mesh.positions = std::move(base.positions);
    mesh.indices = std::move(base.tris);
    return;
  }
  // Children inherit their edge's sharpness and interior edges are smooth: a level has sharp edges iff level 0 has.
  const bool has_sharp = std::find(base.sharp.begin(), base.sharp.end(), std::uint8_t{1}) != base.sharp.end();
  LoopBuffers buffers(base, sizes, has_sharp, std::move(positions), std::move(tris));
  for (int k = 0; k < levels; ++k) {
    Vec3* out = k + 1 < levels ? buffers.level[static_cast<std::size_t>(k) + 1] : buffers.positions.data();
    loop_step(base, sizes.data(), k, has_sharp, buffers.level[static_cast<std::size_t>(k)], out, buffers.counters);
  }
  buffers.end_borrowing();
  write_triangles(base, sizes.data(), levels, buffers.tris.data());
  if (settings.limit_positions) apply_loop_limit(base, sizes.data(), levels, buffers.positions.data());
  mesh.positions = std::move(buffers.positions);
  mesh.indices = std::move(buffers.tris);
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
    TriLevel level;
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
    const std::vector<LevelSize> sizes = level_sizes(level, 1);
    std::vector<Index> tris(3 * sizes[1].faces);
    write_triangles(level, sizes.data(), 1, tris.data());
    level.positions.insert(level.positions.end(), edge_points.begin(), edge_points.end());
    mesh.positions = std::move(level.positions);
    mesh.indices = std::move(tris);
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

namespace {

/// Loop and butterfly split every triangle in four, so the size of the last level is known before anything moves:
/// an output beyond 32-bit indices is refused with the mesh untouched. Edges are bounded by three per face, which
/// refuses only outputs within a factor ~1.5 of the limit (over a billion faces).
void check_one_to_four_fits(const IndexedMesh& mesh, int iterations) {
  std::size_t vertices = mesh.vertex_count(), edges = 3 * mesh.face_count(), faces = mesh.face_count();
  for (int k = 0; k < iterations; ++k) {
    vertices += edges;
    edges = 2 * edges + 3 * faces;
    faces *= 4;
    if (vertices >= kInvalidIndex || edges >= kInvalidIndex || 3 * faces >= kInvalidIndex) {
      throw InvalidInput(fmt::format("subdivide: {} iterations of a mesh with {} faces give {} or more faces, "
                                     "beyond 32-bit indices",
                                     iterations, mesh.face_count(), faces));
    }
  }
}

/// subdivide() with buffers for a Loop output (their capacity is reused; the other schemes allocate their own).
SubdivisionResult run(IndexedMesh& mesh, const SubdivisionSettings& settings, std::vector<Vec3> positions,
                      std::vector<Index> tris) {
  const auto start = std::chrono::steady_clock::now();
  if (settings.iterations < 0) throw InvalidInput(fmt::format("subdivide: iterations = {} < 0", settings.iterations));
  check_consistent(mesh);
  SubdivisionResult result;
  result.vertices_before = mesh.vertex_count();
  result.faces_before = mesh.face_count();
  const bool one_to_four =
      settings.scheme == SubdivisionScheme::loop || settings.scheme == SubdivisionScheme::butterfly;
  if (one_to_four && mesh.face_count() > 0) check_one_to_four_fits(mesh, settings.iterations);
  detail::drop_vertex_attributes(mesh);
  const int iterations = mesh.face_count() > 0 ? settings.iterations : 0;  // no face: nothing to split, however often
  SubdivisionSettings effective = settings;
  effective.iterations = iterations;
  switch (settings.scheme) {
    case SubdivisionScheme::loop:
      detail::loop_subdivide(mesh, effective, result, std::move(positions), std::move(tris));
      break;
    case SubdivisionScheme::butterfly: detail::butterfly_subdivide(mesh, iterations); break;
    case SubdivisionScheme::sqrt3: detail::sqrt3_subdivide(mesh, iterations); break;
    case SubdivisionScheme::catmull_clark: detail::catmull_clark_subdivide(mesh, effective, result); break;
    case SubdivisionScheme::doo_sabin: detail::doo_sabin_subdivide(mesh, iterations); break;
  }
  result.iterations = settings.iterations;
  result.vertices_after = mesh.vertex_count();
  result.faces_after = mesh.face_count();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace

SubdivisionResult subdivide(IndexedMesh& mesh, const SubdivisionSettings& settings) {
  return run(mesh, settings, {}, {});
}

SubdivisionResult subdivide(const IndexedMesh& input, IndexedMesh& output, const SubdivisionSettings& settings) {
  if (&input == &output) return subdivide(output, settings);
  std::vector<Vec3> positions = std::move(output.positions);
  std::vector<Index> tris = std::move(output.indices);
  output = input;  // O(input); the output-sized buffers are the two taken above
  return run(output, settings, std::move(positions), std::move(tris));
}

void project_to_loop_limit(IndexedMesh& mesh) {
  detail::require_triangles(mesh, "the Loop limit");
  detail::TriLevel level = detail::make_level(mesh, {}, 180, nullptr);
  const std::vector<detail::LevelSize> sizes = detail::level_sizes(level, 0);
  detail::apply_loop_limit(level, sizes.data(), 0, level.positions.data());
  mesh.positions = std::move(level.positions);
  mesh.indices = std::move(level.tris);
}

}  // namespace meshlod::geometry
