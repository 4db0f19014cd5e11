#include "simplify/detail/vertex_clustering.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "simplify/detail/cell_grid.hpp"

namespace meshlod::detail {
namespace {

// A locked vertex v gets the key kLockedBit | v instead of its cell's (cell keys leave the top bit free).
constexpr std::uint64_t kLockedBit = std::uint64_t{1} << 63;
constexpr int kMaxPasses = 64;       // first search, grid shift 0
constexpr int kShiftPasses = 16;     // each further grid shift
constexpr double kTolerance = 0.01;  // the promise: output within 1 % of the target
constexpr double kGoal = 0.008;      // what the search aims for before it stops early (margin to 1 %)

struct Search {
  const IndexedMesh& mesh;
  const std::vector<std::uint8_t>& locked;  // empty or one per vertex
  const BoundingBox& box;
  std::vector<std::uint64_t> keys;
  std::vector<Triple> survivors;
  TripleSet set;
  int passes = 0;

  void compute_keys(const Grid& grid) {
    const std::size_t nv = mesh.vertex_count();
    keys.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) keys[v] = grid.key(mesh.positions[v]);
    if (!locked.empty()) {
      for (std::size_t v = 0; v < nv; ++v) {
        if (locked[v]) keys[v] = kLockedBit | v;
      }
    }
  }

  // The exact output face count of a grid: faces over three distinct cells, duplicates counted once.
  std::size_t count(double h, double shift) {
    ++passes;
    compute_keys(Grid(box, h, shift));
    survivors.clear();
    const Index* idx = mesh.indices.data();
    const std::size_t nf = mesh.indices.size() / 3;
    for (std::size_t f = 0; f < nf; ++f) {
      const std::uint64_t k0 = keys[idx[3 * f]], k1 = keys[idx[3 * f + 1]], k2 = keys[idx[3 * f + 2]];
      if (k0 != k1 && k1 != k2 && k0 != k2) survivors.push_back(sorted(k0, k1, k2));
    }
    set.reset(survivors.size());
    std::size_t n = 0;
    for (const Triple& t : survivors) n += set.insert(t) ? 1 : 0;
    return n;
  }
};

struct Probe {
  double h = 0;
  double shift = 0;
  std::size_t faces = 0;
};

double distance_to(std::size_t faces, std::size_t target) {
  return std::abs(static_cast<double>(faces) - static_cast<double>(target));
}

// Searches the cell size for `target` faces on the grid shifted by `shift` cells, with h in [h_lo, h_hi]
// (count(h_lo) assumed ≥ target, count(h_hi) ≤ target). Updates `best`; returns true once within kGoal.
bool search_cell_size(Search& search, std::size_t target, double shift, double h_lo, double h_hi, double h0,
                      int max_passes, Probe& best, const std::function<bool(double)>& progress, bool& cancelled) {
  Probe lo{h_lo, shift, search.mesh.face_count()};
  Probe hi{h_hi, shift, 0};
  bool lo_measured = false, hi_measured = false;
  const double goal = kGoal * static_cast<double>(target);
  double h = std::clamp(h0, h_lo, h_hi);
  for (int pass = 0; pass < max_passes; ++pass) {
    if (progress && !progress(std::min(0.9, 0.02 * search.passes))) {
      cancelled = true;
      return false;
    }
    const std::size_t faces = search.count(h, shift);
    if (best.h == 0 || distance_to(faces, target) < distance_to(best.faces, target)) best = {h, shift, faces};
    if (distance_to(faces, target) <= goal) return true;
    Probe& side = faces > target ? lo : hi;
    side = {h, shift, faces};
    (faces > target ? lo_measured : hi_measured) = true;
    if (hi.h <= lo.h * (1 + 1e-12)) return false;  // the bracket has closed on a jump of the count

    // Next cell size: a power law F ∝ h⁻² from the latest probe until both sides are measured, then the
    // secant in log-log space; every third pass, and whenever the step leaves the bracket, bisect (in log h).
    double next = h * std::sqrt(static_cast<double>(std::max<std::size_t>(faces, 1)) / static_cast<double>(target));
    if (lo_measured && hi_measured && hi.faces > 0) {
      const double slope = (std::log(static_cast<double>(hi.faces)) - std::log(static_cast<double>(lo.faces))) /
                           (std::log(hi.h) - std::log(lo.h));
      if (slope < 0) {
        next = lo.h * std::exp((std::log(static_cast<double>(target)) - std::log(static_cast<double>(lo.faces))) /
                               slope);
      }
    }
    const double margin = 1e-3 * (hi.h - lo.h);
    if (pass % 3 == 2 || !(next > lo.h + margin && next < hi.h - margin)) next = std::sqrt(lo.h * hi.h);
    h = next;
  }
  return false;
}

// ---- Building the output -----------------------------------------------------------------------------------

// Per-vertex grade (Rossignac–Borrel "importance"): incident area × (1 + 10 × a curvature proxy), where the proxy
// is 1 − the smallest cosine between an incident face normal and the vertex's area-weighted normal.
std::vector<double> vertex_grades(const IndexedMesh& mesh) {
  const std::size_t nv = mesh.vertex_count(), nf = mesh.face_count();
  std::vector<Vec3> normal(nv, Vec3::Zero());
  std::vector<double> area(nv, 0.0), min_cos(nv, 1.0);
  std::vector<Vec3> face_normal(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto t = mesh.triangle(f);
    const Vec3 n = (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    const double len = n.norm();
    face_normal[f] = len > 0 ? Vec3(n / len) : Vec3::Zero();
    for (const Index v : t) normal[v] += n, area[v] += 0.5 * len;
  }
  for (Vec3& n : normal) n.normalize();
  for (std::size_t f = 0; f < nf; ++f) {
    for (const Index v : mesh.triangle(f)) min_cos[v] = std::min(min_cos[v], face_normal[f].dot(normal[v]));
  }
  std::vector<double> grade(nv);
  for (std::size_t v = 0; v < nv; ++v) grade[v] = area[v] * (1.0 + 10.0 * (1.0 - min_cos[v]));
  return grade;
}

template <typename T, typename Sum>
void average_attribute(std::vector<T>& values, const std::vector<Index>& cluster, std::size_t clusters,
                       const std::vector<Index>& counts, const std::vector<Index>& used, Sum zero) {
  if (values.empty()) return;
  std::vector<Sum> sum(clusters, zero);
  for (std::size_t v = 0; v < cluster.size(); ++v) {
    if (cluster[v] != kInvalidIndex) sum[cluster[v]] += values[v].template cast<typename Sum::Scalar>();
  }
  std::vector<T> out(used.size());
  for (std::size_t i = 0; i < used.size(); ++i) {
    out[i] = (sum[used[i]] / static_cast<double>(counts[used[i]])).template cast<typename T::Scalar>();
  }
  values.swap(out);
}

// Replaces `mesh` by its clustering under `keys` (one per vertex). `grid` gives the cell boxes for the quadric
// representative (ignored for locked singletons, whose position is kept).
void build(IndexedMesh& mesh, const std::vector<std::uint64_t>& keys, const Grid* grid,
           ClusterRepresentative representative, SimplifyResult& result) {
  const std::size_t nv = mesh.vertex_count(), nf = mesh.face_count();

  // Dense cluster ids, numbered by first appearance in vertex order (open addressing on the cell key).
  std::vector<std::uint8_t> referenced(nv, 0);
  for (const Index i : mesh.indices) referenced[i] = 1;
  std::vector<Index> cluster(nv, kInvalidIndex);
  std::vector<std::uint64_t> cluster_key;
  {
    std::vector<std::uint64_t> slot_key(table_size(nv), kEmptyKey);
    std::vector<Index> slot_id(slot_key.size());
    const std::size_t mask = slot_key.size() - 1;
    for (std::size_t v = 0; v < nv; ++v) {
      if (!referenced[v]) continue;
      const std::uint64_t k = keys[v];
      std::size_t i = hash(k) & mask;
      while (slot_key[i] != kEmptyKey && slot_key[i] != k) i = (i + 1) & mask;
      if (slot_key[i] == kEmptyKey) {
        slot_key[i] = k;
        slot_id[i] = static_cast<Index>(cluster_key.size());
        cluster_key.push_back(k);
      }
      cluster[v] = slot_id[i];
    }
  }
  const std::size_t nc = cluster_key.size();
  std::vector<Index> counts(nc, 0);
  std::vector<Vec3> sum(nc, Vec3::Zero());
  for (std::size_t v = 0; v < nv; ++v) {
    if (cluster[v] != kInvalidIndex) ++counts[cluster[v]], sum[cluster[v]] += mesh.positions[v];
  }

  // Representatives and their birth vertex.
  std::vector<Vec3> position(nc);
  std::vector<Index> origin(nc, kInvalidIndex);
  if (representative == ClusterRepresentative::graded || grid == nullptr) {
    const std::vector<double> grade = vertex_grades(mesh);
    for (std::size_t v = 0; v < nv; ++v) {
      const Index c = cluster[v];
      if (c != kInvalidIndex && (origin[c] == kInvalidIndex || grade[v] > grade[origin[c]])) origin[c] = static_cast<Index>(v);
    }
    for (std::size_t c = 0; c < nc; ++c) position[c] = mesh.positions[origin[c]];
  } else {
    std::vector<Quadric> quadric(nc);
    for (std::size_t f = 0; f < nf; ++f) {
      const auto t = mesh.triangle(f);
      Quadric q;
      if (!triangle_quadric(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]], q)) continue;
      for (const Index v : t) quadric[cluster[v]] += q;
    }
    for (std::size_t c = 0; c < nc; ++c) {
      const Vec3 mean = sum[c] / static_cast<double>(counts[c]);
      if (cluster_key[c] & kLockedBit) {
        position[c] = mean;  // a locked singleton: the vertex itself
        continue;
      }
      const Vec3 lo = grid->cell_min(cluster_key[c]);
      position[c] = quadric_representative(quadric[c], mean, lo, lo + Vec3::Constant(grid->cell));
    }
    // Birth vertex: the cell's input vertex nearest the representative (lowest index on ties).
    std::vector<double> nearest(nc, std::numeric_limits<double>::infinity());
    for (std::size_t v = 0; v < nv; ++v) {
      const Index c = cluster[v];
      if (c == kInvalidIndex) continue;
      const double d = (mesh.positions[v] - position[c]).squaredNorm();
      if (d < nearest[c]) nearest[c] = d, origin[c] = static_cast<Index>(v);
    }
  }

  // Faces over three distinct clusters, the first of each duplicate set (either orientation), in input order.
  std::vector<Index> indices;
  result.face_origin.clear();
  {
    TripleSet set;
    std::size_t candidates = 0;
    for (std::size_t f = 0; f < nf; ++f) {
      const Index c0 = cluster[mesh.indices[3 * f]], c1 = cluster[mesh.indices[3 * f + 1]],
                  c2 = cluster[mesh.indices[3 * f + 2]];
      candidates += (c0 != c1 && c1 != c2 && c0 != c2) ? 1 : 0;
    }
    set.reset(candidates);
    indices.reserve(3 * candidates);
    for (std::size_t f = 0; f < nf; ++f) {
      const Index c0 = cluster[mesh.indices[3 * f]], c1 = cluster[mesh.indices[3 * f + 1]],
                  c2 = cluster[mesh.indices[3 * f + 2]];
      if (c0 == c1 || c1 == c2 || c0 == c2 || !set.insert(sorted(c0, c1, c2))) continue;
      indices.insert(indices.end(), {c0, c1, c2});
      result.face_origin.push_back(static_cast<Index>(f));
    }
  }

  // Output vertices: the clusters the faces use, in cluster order.
  std::vector<Index> remap(nc, kInvalidIndex);
  for (const Index c : indices) remap[c] = 0;
  std::vector<Index> used;
  for (std::size_t c = 0; c < nc; ++c) {
    if (remap[c] == kInvalidIndex) continue;
    remap[c] = static_cast<Index>(used.size());
    used.push_back(static_cast<Index>(c));
  }
  for (Index& i : indices) i = remap[i];

  result.vertex_origin.resize(used.size());
  std::vector<Vec3> positions(used.size());
  for (std::size_t i = 0; i < used.size(); ++i) {
    positions[i] = position[used[i]];
    result.vertex_origin[i] = origin[used[i]];
  }
  average_attribute(mesh.normals, cluster, nc, counts, used, Vec3(Vec3::Zero()));
  for (Vec3& n : mesh.normals) {
    if (n.squaredNorm() > 0) n.normalize();
  }
  average_attribute(mesh.colors, cluster, nc, counts, used, Eigen::Vector4d(Eigen::Vector4d::Zero()));
  average_attribute(mesh.uvs, cluster, nc, counts, used, Vec2(Vec2::Zero()));
  for (NamedChannel& channel : mesh.channels) {
    std::vector<double> s(nc, 0.0);
    for (std::size_t v = 0; v < nv; ++v) {
      if (cluster[v] != kInvalidIndex) s[cluster[v]] += channel.values[v];
    }
    channel.values.resize(used.size());
    for (std::size_t i = 0; i < used.size(); ++i) {
      channel.values[i] = static_cast<float>(s[used[i]] / static_cast<double>(counts[used[i]]));
    }
  }
  if (!mesh.face_materials.empty()) {
    std::vector<std::int32_t> materials;
    materials.reserve(result.face_origin.size());
    for (const Index f : result.face_origin) materials.push_back(mesh.face_materials[f]);
    mesh.face_materials.swap(materials);
  }
  mesh.positions.swap(positions);
  mesh.indices.swap(indices);
  mesh.corner_normals = {};
  mesh.corner_uvs = {};
  result.output_vertices = mesh.vertex_count();
  result.output_faces = mesh.face_count();
}

// Every referenced vertex its own cluster: the input, minus degenerate and duplicate faces.
void build_identity(IndexedMesh& mesh, SimplifyResult& result) {
  std::vector<std::uint64_t> keys(mesh.vertex_count());
  for (std::size_t v = 0; v < keys.size(); ++v) keys[v] = v;
  build(mesh, keys, nullptr, ClusterRepresentative::graded, result);
}

}  // namespace

void cluster_vertices(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                      SimplifyResult& result) {
  std::vector<std::uint8_t> locked;
  if (!settings.locked_vertices.empty()) {
    locked.assign(settings.locked_vertices.begin(), settings.locked_vertices.end());
  }
  BoundingBox box;
  for (const Index i : mesh.indices) box.add(mesh.positions[i]);
  const std::size_t input_faces = mesh.face_count();
  const std::size_t target = stop.target_faces;
  const bool has_error = std::isfinite(stop.max_error_absolute);
  const auto finish = [&](StopReason reason, double cell) {
    result.stop_reason = reason;
    result.error_absolute = std::sqrt(3.0) * cell;
    result.error = result.error_absolute / stop.diagonal;
    result.collapses = result.input_vertices > result.output_vertices ? result.input_vertices - result.output_vertices : 0;
  };
  if (input_faces == 0 || box.is_empty()) {
    build_identity(mesh, result);
    return finish(target > 0 ? stop.target_reason : StopReason::max_error, 0.0);
  }
  const double extent = std::max((box.max - box.min).maxCoeff(), 1e-300);
  // The finest grid the 21-bit cell coordinates allow, and a grid of one cell (no face survives).
  const double h_min = extent / static_cast<double>(kAxisMax - 2);
  const double h_error = has_error ? stop.max_error_absolute / std::sqrt(3.0) : std::numeric_limits<double>::infinity();
  if ((target > 0 && target >= input_faces) || h_error < h_min) {
    build_identity(mesh, result);
    return finish(target > 0 && target >= input_faces ? stop.target_reason : StopReason::max_error, 0.0);
  }

  Search search{mesh, locked, box, {}, {}, {}, 0};
  Probe chosen;
  StopReason reason = stop.target_reason;
  bool cancelled = false;
  if (target == 0) {
    chosen = {h_error, 0.0, 0};
    reason = StopReason::max_error;
  } else {
    // A finer grid keeps more faces: when the grid the error bound allows still has more faces than the target,
    // the error bound is the rule reached first; otherwise the target is searched below h_error.
    double h_hi = 1.01 * extent;
    if (has_error && h_error < h_hi) {
      const std::size_t faces = search.count(h_error, 0.0);
      if (faces > target) {
        chosen = {h_error, 0.0, faces};
        reason = distance_to(faces, target) <= kTolerance * static_cast<double>(target) ? stop.target_reason
                                                                                         : StopReason::max_error;
      }
      h_hi = h_error;
    }
    if (chosen.h == 0) {
      // Initial guess: about three output faces per h² of surface.
      double area = 0;
      for (std::size_t f = 0; f < input_faces; ++f) {
        const auto t = mesh.triangle(f);
        area += 0.5 * (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]).norm();
      }
      const double h0 = std::sqrt(3.0 * area / static_cast<double>(target));
      Probe best;
      bool found = search_cell_size(search, target, 0.0, h_min, h_hi, h0, kMaxPasses, best, settings.progress,
                                    cancelled);
      // A count that jumps over the target window at every cell size: shift the grid by a fraction of a cell.
      for (const double shift : {0.5, 0.25, 0.75}) {
        if (found || cancelled || distance_to(best.faces, target) <= kTolerance * static_cast<double>(target)) break;
        const double hi_shift = std::min(h_hi, extent / (1.0 - shift));
        found = search_cell_size(search, target, shift, h_min, hi_shift, best.h, kShiftPasses, best,
                                 settings.progress, cancelled);
      }
      chosen = best;
      const bool within = distance_to(best.faces, target) <= kTolerance * static_cast<double>(target);
      reason = within ? stop.target_reason : StopReason::no_legal_collapse;
    }
  }
  if (cancelled) {
    build_identity(mesh, result);
    return finish(StopReason::cancelled, 0.0);
  }
  const Grid grid(box, chosen.h, chosen.shift);
  search.compute_keys(grid);
  const std::vector<std::uint64_t> keys = std::move(search.keys);
  build(mesh, keys, &grid, settings.cluster_representative, result);
  if (settings.progress) settings.progress(1.0);
  finish(reason, chosen.h);
}

}  // namespace meshlod::detail
