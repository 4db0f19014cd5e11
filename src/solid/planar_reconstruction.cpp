#include <algorithm>
#include <cmath>
#include <Eigen/Eigenvalues>
#include <stdexcept>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/mesh_measures.hpp"
#include "meshlod/metrics/self_intersections.hpp"
#include "solid/detail/feasible_simplification.hpp"
#include "solid/detail/reconstructions.hpp"

namespace meshlod::solid::detail {
namespace {

/// Quadric error Σ (n_i · (x − p_i))² of a loop's crossings (Ju, Losasso, Schaefer, Warren 2002).
struct Qef {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Vec3 atb = Vec3::Zero();
  double btb = 0;

  void add(const Vec3& normal, const Vec3& point) {
    const double b = normal.dot(point);
    ata += normal * normal.transpose();
    atb += b * normal;
    btb += b * b;
  }
  [[nodiscard]] double error(const Vec3& x) const { return x.dot(ata * x) - 2 * atb.dot(x) + btb; }
};

/// Eigenvalues below this fraction of the largest are dropped: a nearly flat or nearly straight set of planes then
/// keeps the solution near the mass point along the undetermined directions.
constexpr double kTruncation = 0.05;

/// Minimiser of |A x − b|² over the coordinates in `free_axes` (the others fixed at fixed[axis]), nearest the mass
/// point along directions the planes leave undetermined.
Vec3 solve_restricted(const Qef& q, const Vec3& mass_point, const Vec3& fixed, const std::array<bool, 3>& free_axes) {
  int index[3];
  int r = 0;
  for (int a = 0; a < 3; ++a) {
    if (free_axes[a]) index[r++] = a;
  }
  Vec3 x = fixed;
  if (r == 0) return x;
  for (int i = 0; i < r; ++i) x[index[i]] = mass_point[index[i]];
  Eigen::MatrixXd m(r, r);
  Eigen::VectorXd rhs(r);
  const Vec3 gradient = q.atb - q.ata * x;  // residual right-hand side at x
  for (int i = 0; i < r; ++i) {
    rhs[i] = gradient[index[i]];
    for (int j = 0; j < r; ++j) m(i, j) = q.ata(index[i], index[j]);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(m);
  const double largest = eigen.eigenvalues().cwiseAbs().maxCoeff();
  if (!(largest > 0)) return x;
  Eigen::VectorXd step = Eigen::VectorXd::Zero(r);
  for (int i = 0; i < r; ++i) {
    const double lambda = eigen.eigenvalues()[i];
    if (lambda > kTruncation * largest) {
      const Eigen::VectorXd axis = eigen.eigenvectors().col(i);
      step += axis * (axis.dot(rhs) / lambda);
    }
  }
  for (int i = 0; i < r; ++i) x[index[i]] += step[i];
  return x;
}

/// The QEF minimiser within the closed box [lo, hi]: the unconstrained one when it lies inside, else the best over
/// the box's faces, edges and corners (each solved with those coordinates fixed), ties to the mass point.
Vec3 solve_in_box(const Qef& q, const Vec3& mass_point, const Vec3& lo, const Vec3& hi) {
  const double slack = 1e-9 * (hi - lo).maxCoeff();
  const auto inside = [&](const Vec3& x) {
    return (x.array() >= lo.array() - slack).all() && (x.array() <= hi.array() + slack).all();
  };
  const Vec3 free_solution = solve_restricted(q, mass_point, mass_point, {true, true, true});
  if (inside(free_solution)) return free_solution.cwiseMax(lo).cwiseMin(hi);
  Vec3 best = mass_point;
  double best_error = q.error(mass_point), best_distance = 0;
  for (int pattern = 1; pattern < 27; ++pattern) {
    std::array<bool, 3> free_axes{};
    Vec3 fixed = Vec3::Zero();
    int code = pattern;
    for (int a = 0; a < 3; ++a, code /= 3) {
      free_axes[a] = code % 3 == 0;
      fixed[a] = code % 3 == 1 ? lo[a] : hi[a];
    }
    const Vec3 x = solve_restricted(q, mass_point, fixed, free_axes);
    if (!inside(x)) continue;
    const double error = q.error(x), distance = (x - mass_point).squaredNorm();
    const double tie = 1e-12 * std::max(1.0, q.btb);
    if (error < best_error - tie || (error <= best_error + tie && distance < best_distance)) {
      best = x;
      best_error = error;
      best_distance = distance;
    }
  }
  return best.cwiseMax(lo).cwiseMin(hi);
}

/// Where each loop's vertex may go: `in_cell`, the QEF minimiser constrained to the loop's cell, under which every
/// dual quad lies in the convex block of its four grey cells; and `preferred`, the unconstrained minimiser when it
/// stays within one cell of the loop's cell (a sharp edge or corner of the input passing just beside the cell).
/// `corner`: its crossings' planes span three directions (a corner of the input in or beside the cell), which the
/// simplification keeps (an axis-aligned box then keeps its 8 corners and 6 faces even when all cells are grey).
struct VertexChoices {
  std::vector<Vec3> in_cell, preferred, mass_point;
  std::vector<bool> corner;
};

VertexChoices vertex_choices(const LevelSurface& surface) {
  VertexChoices choices;
  choices.in_cell.resize(surface.loop_count());
  choices.preferred.resize(surface.loop_count());
  choices.corner.resize(surface.loop_count());
  choices.mass_point.resize(surface.loop_count());
  for (std::size_t l = 0; l < surface.loop_count(); ++l) {
    Qef q;
    Vec3 mass_point = Vec3::Zero();
    for (Index c = surface.loop_offsets[l]; c < surface.loop_offsets[l + 1]; ++c) {
      const Index v = surface.loop_vertices[c];
      q.add(surface.surface_normals[v], surface.surface_points[v]);
      mass_point += surface.crossings[v];
    }
    mass_point /= static_cast<double>(surface.loop_offsets[l + 1] - surface.loop_offsets[l]);
    choices.mass_point[l] = mass_point;
    const Vec3& lo = surface.loop_cell_lo[l];
    const Vec3 hi = lo + Vec3::Constant(surface.loop_cell_side[l]);
    choices.in_cell[l] = solve_in_box(q, mass_point, lo, hi);
    const Vec3 free_solution = solve_restricted(q, mass_point, mass_point, {true, true, true});
    const Vec3 margin = Vec3::Constant(surface.loop_cell_side[l]);
    const bool near = (free_solution.array() >= (lo - margin).array()).all() &&
                      (free_solution.array() <= (hi + margin).array()).all();
    choices.preferred[l] = near ? free_solution : choices.in_cell[l];
    const Eigen::Vector3d spread = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(q.ata).eigenvalues();
    choices.corner[l] = spread[0] > kTruncation * spread[2];  // ascending: all three above the truncation
  }
  return choices;
}

/// Moves the preferred vertices of every triangle that leaves the grey cells back into their cells, until all
/// triangles are feasible (each vertex moves at most once; with every vertex in its cell all are feasible).
void make_feasible(const SolidOctree& octree, const LevelSurface& surface, const VertexChoices& choices,
                   IndexedMesh& mesh) {
  std::vector<bool> moved(mesh.vertex_count());
  for (std::size_t v = 0; v < moved.size(); ++v) moved[v] = mesh.positions[v] == choices.in_cell[v];
  std::vector<std::vector<Index>> faces_of(mesh.vertex_count());
  for (Index t = 0; t < mesh.face_count(); ++t) {
    for (Index v : mesh.triangle(t)) faces_of[v].push_back(t);
  }
  std::vector<Index> pending(mesh.face_count());
  for (Index t = 0; t < pending.size(); ++t) pending[t] = t;
  while (!pending.empty()) {
    const Index t = pending.back();
    pending.pop_back();
    const auto [a, b, c] = mesh.triangle(t);
    if (in_grey_cells(octree, surface, mesh.positions[a], mesh.positions[b], mesh.positions[c])) continue;
    for (Index v : {a, b, c}) {
      if (moved[v]) continue;
      moved[v] = true;
      mesh.positions[v] = choices.in_cell[v];
      pending.insert(pending.end(), faces_of[v].begin(), faces_of[v].end());
    }
  }
}

/// Rounds of untangle() at most: each moves every vertex of a crossing pair, and on real inputs fewer than 10 end
/// with none (a vertex moves at most twice, so this only bounds inputs whose loops themselves cross).
constexpr int kMaxUntangleRounds = 64;

/// Moves the vertices of the dual's crossing triangles (pairs that share no vertex and meet) until none cross: each
/// round, every such vertex still at its preferred place goes into its cell (in_cell); when all of them are there
/// already, each goes to its loop's mass point (the centroid of its crossings, also in its cell, away from the
/// cell's corners where in-cell minimisers of neighbouring loops crowd). Feasibility is restored after each round.
/// Stops when no vertex of a crossing pair is left to move (where the loops themselves cross, as marching cubes'
/// surface does on inputs that pass through themselves), or after kMaxUntangleRounds rounds.
void untangle(const SolidOctree& octree, const LevelSurface& surface, VertexChoices& choices, IndexedMesh& mesh) {
  std::vector<Index> involved;
  for (int round = 0; round < kMaxUntangleRounds; ++round) {
    const SelfIntersections crossing = find_self_intersections(mesh, mesh.face_count() * mesh.face_count());
    if (crossing.pairs == 0) return;
    involved.clear();
    for (const auto& [s, t] : crossing.examples) {
      for (const Index f : {s, t}) {
        for (const Index v : mesh.triangle(f)) {
          if (v < choices.mass_point.size()) involved.push_back(v);  // split vertices have their one place
        }
      }
    }
    std::sort(involved.begin(), involved.end());
    involved.erase(std::unique(involved.begin(), involved.end()), involved.end());
    bool moved = false;
    for (const Index v : involved) {
      if (mesh.positions[v] == choices.in_cell[v]) continue;
      mesh.positions[v] = choices.in_cell[v];
      moved = true;
    }
    if (!moved) {
      for (const Index v : involved) {
        if (choices.in_cell[v] == choices.mass_point[v]) continue;
        mesh.positions[v] = choices.in_cell[v] = choices.mass_point[v];
        moved = true;
      }
    }
    if (!moved) return;
    make_feasible(octree, surface, choices, mesh);
  }
}

/// The dual of the loops: around every crossing, the loops of its four cells in their cyclic order (each loop
/// holding u → v is followed by the one holding v → u), one quad per crossing. Two loops of neighbouring cells that
/// share two segments of their common cell face (a face with two diagonal inside corners, both cut off within one
/// loop on each side) would be joined by two quads' edges at once, a non-manifold edge; each such dual edge is split
/// at a vertex appended after the loops' ones, the midpoint of its segment, which lies on the common face and so in
/// both cells. Quads are split along their shorter diagonal, split ones fanned from a split vertex.
IndexedMesh dual_triangles(const LevelSurface& surface, std::vector<Vec3> positions) {
  std::vector<std::pair<std::uint64_t, Index>> directed;  // (u << 32 | v) -> loop
  std::vector<std::pair<Index, Index>> a_loop_of(surface.crossings.size(), {kInvalidIndex, 0});
  for (Index l = 0; l < surface.loop_count(); ++l) {
    const Index begin = surface.loop_offsets[l], n = surface.loop_offsets[l + 1] - begin;
    for (Index i = 0; i < n; ++i) {
      const Index u = surface.loop_vertices[begin + i], v = surface.loop_vertices[begin + (i + 1) % n];
      directed.emplace_back((std::uint64_t{u} << 32) | v, l);
      a_loop_of[v] = {l, (i + 1) % n};
    }
  }
  std::sort(directed.begin(), directed.end());
  const auto loop_with_edge = [&](Index u, Index v) {
    const std::uint64_t key = (std::uint64_t{u} << 32) | v;
    const auto it = std::lower_bound(directed.begin(), directed.end(), std::make_pair(key, Index{0}));
    if (it == directed.end() || it->first != key) throw std::logic_error("solid: loops do not close up");
    return it->second;
  };
  const auto pair_key = [](Index a, Index b) { return (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b); };
  // Dual edges (loop pairs) held by more than one segment; a segment is the loop edge u -> v with u < v.
  std::vector<std::uint64_t> loop_pairs, repeated;
  for (const auto& [edge, loop] : directed) {
    const auto u = static_cast<Index>(edge >> 32), v = static_cast<Index>(edge);
    if (u < v) loop_pairs.push_back(pair_key(loop, loop_with_edge(v, u)));
  }
  std::sort(loop_pairs.begin(), loop_pairs.end());
  for (std::size_t n = 1; n < loop_pairs.size(); ++n) {
    if (loop_pairs[n] == loop_pairs[n - 1] && (repeated.empty() || repeated.back() != loop_pairs[n])) {
      repeated.push_back(loop_pairs[n]);
    }
  }
  std::vector<std::pair<std::uint64_t, Index>> split_segments;  // segment (min << 32 | max crossing) -> vertex
  const auto split_vertex = [&](Index u, Index v) {
    const std::uint64_t segment = pair_key(u, v);
    const auto it = std::lower_bound(split_segments.begin(), split_segments.end(), std::make_pair(segment, Index{0}));
    if (it != split_segments.end() && it->first == segment) return it->second;
    if (!std::binary_search(repeated.begin(), repeated.end(), pair_key(loop_with_edge(u, v), loop_with_edge(v, u)))) {
      return kInvalidIndex;
    }
    const auto vertex = static_cast<Index>(positions.size());
    positions.push_back(0.5 * (surface.crossings[u] + surface.crossings[v]));
    split_segments.insert(it, {segment, vertex});
    return vertex;
  };

  IndexedMesh mesh;
  std::vector<Index> ring, polygon;
  std::vector<Index> ring_segment_ends;  // the crossing w of the segment v-w between ring[i] and ring[i + 1]
  for (Index v = 0; v < surface.crossings.size(); ++v) {
    ring.clear();
    ring_segment_ends.clear();
    auto [loop, at] = a_loop_of[v];
    const Index first = loop;
    do {
      ring.push_back(loop);
      const Index begin = surface.loop_offsets[loop], n = surface.loop_offsets[loop + 1] - begin;
      const Index previous = surface.loop_vertices[begin + (at + n - 1) % n];
      ring_segment_ends.push_back(previous);
      loop = loop_with_edge(v, previous);
      const Index nb = surface.loop_offsets[loop], nn = surface.loop_offsets[loop + 1] - nb;
      at = 0;
      while (surface.loop_vertices[nb + at] != v) ++at;
      if (ring.size() > 4 || at >= nn) throw std::logic_error("solid: a crossing is not surrounded by four loops");
    } while (loop != first);
    if (ring.size() != 4) throw std::logic_error("solid: a crossing is not surrounded by four loops");
    polygon.clear();
    std::size_t fan_start = 0;
    for (std::size_t i = 0; i < 4; ++i) {
      polygon.push_back(ring[i]);
      const Index split = split_vertex(v, ring_segment_ends[i]);
      if (split == kInvalidIndex) continue;
      fan_start = polygon.size();
      polygon.push_back(split);
    }
    if (polygon.size() > 4) {
      const std::size_t n = polygon.size();
      for (std::size_t i = 1; i + 1 < n; ++i) {
        mesh.add_triangle(polygon[fan_start], polygon[(fan_start + i) % n], polygon[(fan_start + i + 1) % n]);
      }
      continue;
    }
    const auto& p = positions;
    if ((p[ring[0]] - p[ring[2]]).squaredNorm() <= (p[ring[1]] - p[ring[3]]).squaredNorm()) {
      mesh.add_triangle(ring[0], ring[1], ring[2]);
      mesh.add_triangle(ring[0], ring[2], ring[3]);
    } else {
      mesh.add_triangle(ring[1], ring[2], ring[3]);
      mesh.add_triangle(ring[1], ring[3], ring[0]);
    }
  }
  mesh.positions = std::move(positions);
  return mesh;
}

/// Corners of a merged polygon at most: readers and metrics triangulate longer polygons as fans (core's
/// triangulate()), which is only right for convex ones.
constexpr std::size_t kMaxCorners = 256;

/// A coplanar region: its boundary loop and its triangles.
struct Region {
  std::vector<Index> loop;
  std::vector<Index> triangles;
};

/// Coplanar regions of a closed triangle mesh, each written as one polygon: its boundary loop.
class CoplanarMerger {
 public:
  CoplanarMerger(const IndexedMesh& mesh, double tolerance)
      : mesh_(mesh), connectivity_(mesh), tolerance_(tolerance), region_(mesh.face_count(), kInvalidIndex),
        vertex_stamp_(mesh.vertex_count(), kInvalidIndex) {}

  /// Each region is the whole connected coplanar patch of its seed when that is a topological disk; otherwise it
  /// is grown again from the seed keeping it a disk (a triangle joins when it shares one edge and brings a new
  /// vertex, or shares two edges), and the rest of the patch seeds further regions.
  std::vector<Region> regions() {
    // Largest triangles first: a sliver's normal is too inaccurate to define its region's plane.
    std::vector<std::pair<double, Index>> by_area(mesh_.face_count());
    for (Index f = 0; f < mesh_.face_count(); ++f) {
      const auto [a, b, c] = mesh_.triangle(f);
      const auto& p = mesh_.positions;
      by_area[f] = {-(p[b] - p[a]).cross(p[c] - p[a]).squaredNorm(), f};
    }
    std::sort(by_area.begin(), by_area.end());
    std::vector<Region> out;
    for (const auto& [area, seed] : by_area) {
      if (region_[seed] != kInvalidIndex) continue;
      const Index id = next_id_++;
      grow(seed, id, /*keep_disk=*/false);
      std::vector<Index> loop = boundary_loop(id);
      if (loop.empty()) {
        for (Index f : members_) region_[f] = kInvalidIndex;
        grow(seed, id, /*keep_disk=*/true);
        loop = boundary_loop(id);
      }
      out.push_back({std::move(loop), members_});
    }
    return out;
  }

  /// Splits a region's triangles into disks of at most kMaxCorners boundary edges, each as its boundary loop.
  std::vector<std::vector<Index>> split(const std::vector<Index>& triangles) {
    std::vector<std::pair<double, Index>> by_area;
    for (Index f : triangles) {
      region_[f] = kInvalidIndex;
      const auto [a, b, c] = mesh_.triangle(f);
      const auto& p = mesh_.positions;
      by_area.emplace_back(-(p[b] - p[a]).cross(p[c] - p[a]).squaredNorm(), f);
    }
    std::sort(by_area.begin(), by_area.end());
    std::vector<std::vector<Index>> out;
    for (const auto& [area, seed] : by_area) {
      if (region_[seed] != kInvalidIndex) continue;
      grow(seed, next_id_, /*keep_disk=*/true, /*capped=*/true);
      std::vector<Index> loop = boundary_loop(next_id_++);
      if (!loop.empty()) {
        out.push_back(std::move(loop));
        continue;
      }
      for (Index f : members_) {  // not reached for a disk grown as above; kept as the safe answer
        const auto corners = mesh_.triangle(f);
        out.emplace_back(corners.begin(), corners.end());
      }
    }
    return out;
  }

 private:
  void grow(Index seed, Index id, bool keep_disk, bool capped = false) {
    const auto& p = mesh_.positions;
    const auto [a, b, c] = mesh_.triangle(seed);
    region_[seed] = id;
    members_.assign(1, seed);
    ++stamp_;
    for (Index v : {a, b, c}) vertex_stamp_[v] = stamp_;
    const Vec3 normal_vector = (p[b] - p[a]).cross(p[c] - p[a]);
    if (!(normal_vector.norm() > tolerance_ * tolerance_)) return;  // no plane: a region of its own
    const Vec3 normal = normal_vector.normalized();
    const double offset = normal.dot(p[a]);
    std::size_t boundary = 3;  // edges of the boundary loop, while the region is kept a disk
    const auto on_plane = [&](Index v) { return std::abs(normal.dot(p[v]) - offset) <= tolerance_; };
    std::vector<Index> queue{seed};
    while (!queue.empty()) {
      const Index f = queue.back();
      queue.pop_back();
      for (int k = 0; k < 3; ++k) {
        const Index h = connectivity_.opposite(3 * f + k);
        if (h == kInvalidIndex) continue;
        const Index g = Connectivity::face(h);
        if (region_[g] != kInvalidIndex) continue;
        const auto corners = mesh_.triangle(g);
        if (!on_plane(corners[0]) || !on_plane(corners[1]) || !on_plane(corners[2])) continue;
        if (keep_disk) {
          int shared = 0;
          for (int e = 0; e < 3; ++e) {
            const Index o = connectivity_.opposite(3 * g + e);
            shared += o != kInvalidIndex && region_[Connectivity::face(o)] == id;
          }
          const Index apex = corners[(h % 3 + 2) % 3];
          if (shared == 3 || (shared == 1 && vertex_stamp_[apex] == stamp_)) continue;
          if (capped && shared == 1 && boundary + 1 > kMaxCorners) continue;
          boundary += shared == 1 ? 1 : -1;
        }
        region_[g] = id;
        members_.push_back(g);
        for (Index v : corners) vertex_stamp_[v] = stamp_;
        queue.push_back(g);  // its neighbours, including any refused a moment ago that now share two edges
      }
    }
  }

  /// The boundary of the current region as one loop of vertices, or empty when the region is not a disk
  /// (Euler characteristic other than 1, several loops, or a vertex visited twice).
  std::vector<Index> boundary_loop(Index id) const {
    std::vector<std::pair<Index, Index>> boundary;  // (source, target)
    std::vector<Index> vertices;
    for (Index f : members_) {
      for (int k = 0; k < 3; ++k) {
        const Index h = 3 * f + k, o = connectivity_.opposite(h);
        vertices.push_back(connectivity_.source(h));
        if (o == kInvalidIndex || region_[Connectivity::face(o)] != id) {
          boundary.emplace_back(connectivity_.source(h), connectivity_.target(h));
        }
      }
    }
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    const auto faces = static_cast<long long>(members_.size());
    const long long edges = (3 * faces + static_cast<long long>(boundary.size())) / 2;
    if (static_cast<long long>(vertices.size()) - edges + faces != 1) return {};
    std::sort(boundary.begin(), boundary.end());
    for (std::size_t i = 1; i < boundary.size(); ++i) {
      if (boundary[i].first == boundary[i - 1].first) return {};  // a vertex twice on the boundary
    }
    std::vector<Index> loop{boundary.front().first};
    for (std::size_t step = 0; step < boundary.size(); ++step) {
      const auto it = std::lower_bound(boundary.begin(), boundary.end(), std::make_pair(loop.back(), Index{0}));
      if (it->second == loop.front()) break;
      loop.push_back(it->second);
    }
    if (loop.size() != boundary.size()) return {};  // several loops
    return loop;
  }

  const IndexedMesh& mesh_;
  const Connectivity connectivity_;
  double tolerance_;
  std::vector<Index> region_;
  std::vector<Index> vertex_stamp_;
  Index stamp_ = 0;
  Index next_id_ = 0;
  std::vector<Index> members_;
};

/// Drops the vertices that two polygons share on a straight edge: the surface does not change. A polygon that would
/// keep fewer than three corners keeps them all; one left with more than kMaxCorners keeps its corners too and is
/// split into smaller disks (a vertex must go from both of its polygons or from neither).
/// Returns which regions are to be split.
std::vector<bool> drop_straight_vertices(const std::vector<Vec3>& positions, std::vector<Region>& regions,
                                         double tolerance) {
  std::vector<Index> valence(positions.size(), 0);
  for (const Region& region : regions) {
    for (Index v : region.loop) ++valence[v];
  }
  std::vector<bool> dropped(positions.size(), false);
  for (const Region& region : regions) {
    const auto& loop = region.loop;
    const std::size_t n = loop.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Index v = loop[i];
      if (valence[v] != 2 || dropped[v]) continue;
      const Vec3& u = positions[loop[(i + n - 1) % n]];
      const Vec3& w = positions[loop[(i + 1) % n]];
      const Vec3 direction = w - u;
      const double length = direction.norm();
      if (!(length > 0)) continue;
      const double off_line = direction.cross(positions[v] - u).norm() / length;
      const double along = direction.dot(positions[v] - u) / (length * length);
      if (off_line <= tolerance && along > 0 && along < 1) dropped[v] = true;
    }
  }
  std::vector<bool> to_split(regions.size(), false);
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t r = 0; r < regions.size(); ++r) {
      const auto& loop = regions[r].loop;
      const auto kept = static_cast<std::size_t>(std::count_if(loop.begin(), loop.end(), [&](Index v) { return !dropped[v]; }));
      const bool too_long = kept > kMaxCorners;
      if (kept >= 3 && !too_long) continue;
      if (too_long) to_split[r] = true;
      for (Index v : loop) {
        changed = changed || dropped[v];
        dropped[v] = false;
      }
    }
  }
  for (Region& region : regions) std::erase_if(region.loop, [&](Index v) { return dropped[v]; });
  return to_split;
}

/// Tries of restart_crossing_polygons(): the corners a polygon can start at, up to this many.
constexpr std::size_t kMaxRestarts = 32;

/// Core's triangulate() (a fan from the first corner, or ear clipping from it) can lay a diagonal of a merged
/// polygon along one of its straight edges past a corner that neighbouring polygons share there (a vertex of three
/// polygons cannot be dropped); the nearly collinear diagonal then crosses their triangles, though the polygons do
/// not cross. Every polygon whose triangles cross another's is started at its next corner, which changes its
/// triangulation, until nothing crosses or kMaxRestarts tries are used.
void restart_crossing_polygons(IndexedMesh& mesh) {
  std::vector<Index> polygon_of;  // per triangle of the triangulation: its polygon (n - 2 triangles per n corners)
  for (Index f = 0; f < mesh.face_count(); ++f) polygon_of.insert(polygon_of.end(), mesh.face(f).size() - 2, f);
  std::vector<Index> involved;
  for (std::size_t attempt = 0; attempt < kMaxRestarts; ++attempt) {
    const SelfIntersections crossing = find_self_intersections(mesh, polygon_of.size() * polygon_of.size());
    if (crossing.pairs == 0) return;
    involved.clear();
    for (const auto& [s, t] : crossing.examples) {
      involved.push_back(polygon_of[s]);
      involved.push_back(polygon_of[t]);
    }
    std::sort(involved.begin(), involved.end());
    involved.erase(std::unique(involved.begin(), involved.end()), involved.end());
    for (const Index f : involved) {
      const auto begin = mesh.indices.begin() + mesh.face_offsets[f];
      std::rotate(begin, begin + 1, mesh.indices.begin() + mesh.face_offsets[f + 1]);
    }
  }
}

/// P_k's polygons (mesh units) from the dual's triangles (grid units): the feasible simplification (when `simplify`; with
/// `refuse_crossings`, no collapse may make two triangles that share no vertex meet), coplanar regions merged,
/// straight vertices dropped, polygons restarted where their triangulation crosses a neighbour.
IndexedMesh polygons_of(const SolidOctree& octree, const LevelSurface& surface, const std::vector<bool>& corner,
                        IndexedMesh triangles, bool simplify, bool refuse_crossings) {
  if (simplify) simplify_feasibly(octree, surface, corner, refuse_crossings, triangles);
  const double tolerance = 1e-7 * surface.cell_side;
  CoplanarMerger merger(triangles, tolerance);
  std::vector<Region> regions = merger.regions();
  const std::vector<bool> to_split = drop_straight_vertices(triangles.positions, regions, tolerance);
  std::vector<std::vector<Index>> polygons;
  for (std::size_t r = 0; r < regions.size(); ++r) {
    if (!to_split[r]) {
      polygons.push_back(std::move(regions[r].loop));
      continue;
    }
    for (auto& piece : merger.split(regions[r].triangles)) polygons.push_back(std::move(piece));
  }

  IndexedMesh mesh;
  std::vector<Index> remap(triangles.vertex_count(), kInvalidIndex);
  mesh.face_offsets.push_back(0);
  for (const auto& polygon : polygons) {
    for (Index v : polygon) {
      if (remap[v] == kInvalidIndex) {
        remap[v] = static_cast<Index>(mesh.positions.size());
        mesh.positions.push_back(triangles.positions[v]);
      }
      mesh.indices.push_back(remap[v]);
    }
    mesh.face_offsets.push_back(static_cast<Index>(mesh.indices.size()));
  }
  // In mesh units from here: rounding can make a nearly collinear diagonal cross where it did not in grid units.
  for (Vec3& p : mesh.positions) p = octree.to_mesh_units(p);
  restart_crossing_polygons(mesh);
  return mesh;
}

}  // namespace

IndexedMesh planar_mesh(const SolidOctree& octree, const LevelSurface& surface, bool simplify) {
  VertexChoices choices = vertex_choices(surface);
  IndexedMesh triangles = dual_triangles(surface, choices.preferred);
  // The split vertices lie on their cell face already: their only place.
  const auto loops = static_cast<std::ptrdiff_t>(choices.in_cell.size());
  choices.in_cell.insert(choices.in_cell.end(), triangles.positions.begin() + loops, triangles.positions.end());
  choices.corner.resize(triangles.vertex_count(), false);
  make_feasible(octree, surface, choices, triangles);
  if (signed_volume(triangles) < 0) {
    for (std::size_t t = 0; t < triangles.face_count(); ++t) std::swap(triangles.indices[3 * t + 1], triangles.indices[3 * t + 2]);
  }
  // Sharp features placed a cell out can make the dual cross itself where the simplification then folds it flat
  // (a rotated box: 6 faces). Only when the result still crosses itself is the dual untangled and simplified again
  // with every collapse that would make it cross refused.
  IndexedMesh mesh = polygons_of(octree, surface, choices.corner, triangles, simplify, /*refuse_crossings=*/false);
  if (find_self_intersections(mesh, 0).pairs == 0) return mesh;
  untangle(octree, surface, choices, triangles);
  return polygons_of(octree, surface, choices.corner, std::move(triangles), simplify, /*refuse_crossings=*/true);
}

}  // namespace meshlod::solid::detail
