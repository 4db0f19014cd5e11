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
constexpr int kMaxPasses = 32;       // first search, grid shift 0
constexpr int kShiftPasses = 4;      // each further grid shift (a fresh shift finds more than a longer search)
constexpr double kJump = 1e-3;       // a measured bracket this narrow (relative) holds a jump of the count
constexpr double kTolerance = 0.01;  // the promise: output within 1 % of the target
// Grid shifts after 0 (a van der Corput sequence, so each falls between the earlier ones).
constexpr std::array<double, 14> kShifts = {0.5,    0.25,   0.75,   0.125,  0.625,  0.375,  0.875,
                                            0.0625, 0.5625, 0.3125, 0.8125, 0.1875, 0.6875, 0.4375};
constexpr int kPassBudget = kMaxPasses + static_cast<int>(kShifts.size()) * kShiftPasses;

// The distinct cell triples of one grid's faces: open addressing with 4-byte slots (index + 1 into `triples_`, 0 =
// empty), so the table stays small enough for the cache; grows at half load. Keeps, in input order, the first face
// of every triple (either orientation), which is the output's face list. The slot count is a power of two from
// construction on and the probe mask is derived from it, so add() is safe after any call order.
class DistinctTriangles {
 public:
  /// Room for n triples without growing (the search's passes land near the target).
  void reserve(std::size_t n) {
    slots_.assign(table_size(n), 0);
    triples_.reserve(n);
    faces_.reserve(n);
  }
  void clear() {
    std::fill(slots_.begin(), slots_.end(), 0u);
    triples_.clear();
    faces_.clear();
  }
  void add(const Triple& t, Index face) {
    if (2 * (triples_.size() + 1) > slots_.size()) grow();
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = hash(t) & mask;; i = (i + 1) & mask) {
      const std::uint32_t s = slots_[i];
      if (s == 0) {
        triples_.push_back(t);
        faces_.push_back(face);
        slots_[i] = static_cast<std::uint32_t>(triples_.size());
        return;
      }
      if (triples_[s - 1] == t) return;
    }
  }
  [[nodiscard]] const std::vector<Index>& faces() const { return faces_; }

 private:
  void grow() {
    slots_.assign(2 * slots_.size(), 0);
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t j = 0; j < triples_.size(); ++j) {
      std::size_t i = hash(triples_[j]) & mask;
      while (slots_[i] != 0) i = (i + 1) & mask;
      slots_[i] = static_cast<std::uint32_t>(j + 1);
    }
  }
  std::vector<std::uint32_t> slots_ = std::vector<std::uint32_t>(1024, 0);  // always a power of two
  std::vector<Triple> triples_;
  std::vector<Index> faces_;
};

// Fills `distinct` with the faces over three distinct keys, the first of each duplicate set.
void distinct_faces(const IndexedMesh& mesh, const std::vector<std::uint64_t>& keys, DistinctTriangles& distinct) {
  distinct.clear();
  const Index* idx = mesh.indices.data();
  const std::size_t nf = mesh.indices.size() / 3;
  for (std::size_t f = 0; f < nf; ++f) {
    const std::uint64_t k0 = keys[idx[3 * f]], k1 = keys[idx[3 * f + 1]], k2 = keys[idx[3 * f + 2]];
    if (k0 != k1 && k1 != k2 && k0 != k2) distinct.add(sorted(k0, k1, k2), static_cast<Index>(f));
  }
}

struct Search {
  const IndexedMesh& mesh;
  const std::vector<std::uint8_t>& locked;  // empty or one per vertex
  const BoundingBox& box;
  std::vector<std::uint64_t> keys;  // of the grid (keyed_h, keyed_shift)
  DistinctTriangles distinct;       // of the same grid
  double keyed_h = 0, keyed_shift = 0;
  int passes = 0;

  // Keys and distinct faces of the grid (h, shift), unless they are the latest grid's.
  void measure(double h, double shift) {
    if (h == keyed_h && shift == keyed_shift) return;
    ++passes;
    const Grid grid(box, h, shift);
    const std::size_t nv = mesh.vertex_count();
    keys.resize(nv);
    for (std::size_t v = 0; v < nv; ++v) keys[v] = grid.key(mesh.positions[v]);
    if (!locked.empty()) {
      for (std::size_t v = 0; v < nv; ++v) {
        if (locked[v]) keys[v] = kLockedBit | v;
      }
    }
    distinct_faces(mesh, keys, distinct);
    keyed_h = h, keyed_shift = shift;
  }

  // The exact output face count of a grid: faces over three distinct cells, duplicates counted once.
  std::size_t count(double h, double shift) {
    measure(h, shift);
    return distinct.faces().size();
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

// Searches the cell size for `target` faces on the grid shifted by `shift` cells, starting at h0, with h in
// [h_lo, h_hi]. Updates `best`; returns true once within kTolerance (the count is the output's, exactly), false after `max_passes` or once the measured
// bracket is narrower than kJump (the count jumps over the target window there: another shift is worth more).
bool search_cell_size(Search& search, std::size_t target, double shift, double h_lo, double h_hi, double h0,
                      int max_passes, Probe& best, const std::function<bool(double)>& progress, bool& cancelled) {
  Probe lo{h_lo, shift, search.mesh.face_count()};
  Probe hi{h_hi, shift, 0};
  bool lo_measured = false, hi_measured = false;
  const double goal = kTolerance * static_cast<double>(target);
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
    const bool bracketed = lo_measured && hi_measured;
    if (bracketed && hi.h <= lo.h * (1 + kJump)) return false;

    // Next cell size: a power law F ∝ h⁻² from the latest probe until both sides are measured, then the secant
    // in log-log space; once bracketed, every third pass and whenever the secant leaves the bracket, bisect (in
    // log h). An unmeasured side is only a bound: the power law is clamped to it, never bisected towards.
    double next = h * std::sqrt(static_cast<double>(std::max<std::size_t>(faces, 1)) / static_cast<double>(target));
    if (bracketed) {
      const double slope = hi.faces > 0 ? (std::log(static_cast<double>(hi.faces)) -
                                           std::log(static_cast<double>(lo.faces))) / (std::log(hi.h) - std::log(lo.h))
                                        : 0.0;
      if (slope < 0) {
        next = lo.h * std::exp((std::log(static_cast<double>(target)) - std::log(static_cast<double>(lo.faces))) /
                               slope);
      }
      const double margin = 1e-3 * (hi.h - lo.h);
      if (pass % 3 == 2 || !(next > lo.h + margin && next < hi.h - margin)) next = std::sqrt(lo.h * hi.h);
    }
    h = std::clamp(next, lo.h, hi.h);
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

// Dense cluster ids (`cluster`, one per vertex, kInvalidIndex where unreferenced), numbered by first appearance in
// vertex order; returns each cluster's key. Open addressing on the cell key, sized for `expected` cells, growing
// at half load.
std::vector<std::uint64_t> number_clusters(const std::vector<std::uint64_t>& keys,
                                           const std::vector<std::uint8_t>& referenced, std::size_t expected,
                                           std::vector<Index>& cluster) {
  const std::size_t nv = keys.size();
  cluster.assign(nv, kInvalidIndex);
  std::vector<std::uint64_t> cluster_key;
  {
    std::vector<std::uint64_t> slot_key(table_size(expected), kEmptyKey);
    std::vector<Index> slot_id(slot_key.size());
    std::size_t mask = slot_key.size() - 1;
    std::uint64_t last_key = kEmptyKey;  // neighbours in vertex order often share a cell: skip their lookup
    Index last_id = kInvalidIndex;
    for (std::size_t v = 0; v < nv; ++v) {
      if (!referenced[v]) continue;
      const std::uint64_t k = keys[v];
      if (k == last_key) {
        cluster[v] = last_id;
        continue;
      }
      std::size_t i = hash(k) & mask;
      while (slot_key[i] != kEmptyKey && slot_key[i] != k) i = (i + 1) & mask;
      if (slot_key[i] == kEmptyKey) {
        if (2 * (cluster_key.size() + 1) > slot_key.size()) {
          slot_key.assign(2 * slot_key.size(), kEmptyKey);
          slot_id.resize(slot_key.size());
          mask = slot_key.size() - 1;
          for (std::size_t c = 0; c < cluster_key.size(); ++c) {
            std::size_t j = hash(cluster_key[c]) & mask;
            while (slot_key[j] != kEmptyKey) j = (j + 1) & mask;
            slot_key[j] = cluster_key[c], slot_id[j] = static_cast<Index>(c);
          }
          i = hash(k) & mask;
          while (slot_key[i] != kEmptyKey) i = (i + 1) & mask;
        }
        slot_key[i] = k;
        slot_id[i] = static_cast<Index>(cluster_key.size());
        cluster_key.push_back(k);
      }
      cluster[v] = last_id = slot_id[i];
      last_key = k;
    }
  }
  return cluster_key;
}

// Lindstrom's quadric representative of every cluster (locked singletons keep their vertex); adds the quadric
// error of the representatives, summed over the clusters, to `*error` when given.
std::vector<Vec3> quadric_representatives(const IndexedMesh& mesh, const std::vector<Index>& cluster,
                                          const std::vector<std::uint64_t>& cluster_key, const std::vector<Vec3>& sum,
                                          const std::vector<Index>& counts, const Grid& grid, double* error) {
  const std::size_t nc = cluster_key.size(), nf = mesh.face_count();
  std::vector<Quadric> quadric(nc);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto t = mesh.triangle(f);
    Quadric q;
    if (!triangle_quadric(mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]], q)) continue;
    for (const Index v : t) quadric[cluster[v]] += q;
  }
  std::vector<Vec3> position(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    const Vec3 mean = sum[c] / static_cast<double>(counts[c]);
    if (cluster_key[c] & kLockedBit) {
      position[c] = mean;  // a locked singleton: the vertex itself
      continue;
    }
    const Vec3 lo = grid.cell_min(cluster_key[c]);
    position[c] = quadric_representative(quadric[c], mean, lo, lo + Vec3::Constant(grid.cell));
    if (error != nullptr) *error += quadric[c].evaluate(position[c]);
  }
  return position;
}

// Per-cell sums and counts of the referenced vertices' positions.
void cluster_sums(const IndexedMesh& mesh, const std::vector<Index>& cluster, std::size_t nc, std::vector<Vec3>& sum,
                  std::vector<Index>& counts) {
  counts.assign(nc, 0);
  sum.assign(nc, Vec3::Zero());
  for (std::size_t v = 0; v < cluster.size(); ++v) {
    if (cluster[v] != kInvalidIndex) ++counts[cluster[v]], sum[cluster[v]] += mesh.positions[v];
  }
}

// The summed quadric error of a grid's representatives (Lindstrom's own measure): what the clustering minimises per
// cell, so it ranks grids whose face counts are equally good.
double grid_quadric_error(const IndexedMesh& mesh, const std::vector<std::uint64_t>& keys,
                          const std::vector<std::uint8_t>& referenced, std::size_t expected, const Grid& grid) {
  std::vector<Index> cluster;
  const std::vector<std::uint64_t> cluster_key = number_clusters(keys, referenced, expected, cluster);
  std::vector<Vec3> sum;
  std::vector<Index> counts;
  cluster_sums(mesh, cluster, cluster_key.size(), sum, counts);
  double error = 0;
  quadric_representatives(mesh, cluster, cluster_key, sum, counts, grid, &error);
  return error;
}

// Replaces `mesh` by its clustering under `keys` (one per vertex), keeping `faces` (the distinct_faces() of the
// same keys). `referenced` flags the vertices some face uses. `grid` gives the cell boxes for the quadric
// representative (ignored for locked singletons, whose position is kept).
void build(IndexedMesh& mesh, const std::vector<std::uint64_t>& keys, const std::vector<Index>& faces,
           const std::vector<std::uint8_t>& referenced, const Grid* grid, ClusterRepresentative representative,
           SimplifyResult& result) {
  const std::size_t nv = mesh.vertex_count();
  std::vector<Index> cluster;
  const std::vector<std::uint64_t> cluster_key = number_clusters(keys, referenced, faces.size(), cluster);
  const std::size_t nc = cluster_key.size();
  std::vector<Index> counts;
  std::vector<Vec3> sum;
  cluster_sums(mesh, cluster, nc, sum, counts);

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
    position = quadric_representatives(mesh, cluster, cluster_key, sum, counts, *grid, nullptr);
    // Birth vertex: the cell's input vertex nearest the representative (lowest index on ties).
    std::vector<double> nearest(nc, std::numeric_limits<double>::infinity());
    for (std::size_t v = 0; v < nv; ++v) {
      const Index c = cluster[v];
      if (c == kInvalidIndex) continue;
      const double d = (mesh.positions[v] - position[c]).squaredNorm();
      if (d < nearest[c]) nearest[c] = d, origin[c] = static_cast<Index>(v);
    }
  }

  // The kept faces (three distinct clusters, the first of each duplicate set), in input order.
  std::vector<Index> indices;
  indices.reserve(3 * faces.size());
  for (const Index f : faces) {
    for (int k = 0; k < 3; ++k) indices.push_back(cluster[mesh.indices[3 * f + k]]);
  }
  result.face_origin = faces;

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
void build_identity(IndexedMesh& mesh, const std::vector<std::uint8_t>& referenced, SimplifyResult& result) {
  std::vector<std::uint64_t> keys(mesh.vertex_count());
  for (std::size_t v = 0; v < keys.size(); ++v) keys[v] = v;
  DistinctTriangles distinct;
  distinct_faces(mesh, keys, distinct);
  build(mesh, keys, distinct.faces(), referenced, nullptr, ClusterRepresentative::graded, result);
}

// The surface area from a deterministic sample of at most ~4096 faces (the initial guess needs no more).
double sampled_area(const IndexedMesh& mesh) {
  const std::size_t nf = mesh.face_count();
  const std::size_t stride = std::max<std::size_t>(1, nf / 4096);
  double area = 0;
  for (std::size_t f = 0; f < nf; f += stride) {
    const auto t = mesh.triangle(f);
    area += (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]).norm();
  }
  return 0.5 * area * static_cast<double>(stride);
}

// On a count that jumps (the grid had to be shifted), the grids that land in the window differ in error by up to 3x
// (fandisk at 1 %: summed quadric error 2.6e-3 to 8.0e-3 over 88 such grids); the found cell size is measured again
// at kAlternativeShifts other shifts, one pass each within the pass budget, and the in-window grid with the lowest
// summed quadric error of its representatives is kept. `found` is in the window and the latest grid measured.
constexpr int kAlternativeShifts = 32;  // shifts j / 32 (fandisk 1 %: 3 more in the window, mean error 8.0 -> 5.2e-3)
Probe lowest_error_grid(Search& search, std::size_t target, const std::vector<std::uint8_t>& referenced,
                        Probe found, const std::function<bool(double)>& progress, bool& cancelled) {
  const double goal = kTolerance * static_cast<double>(target);
  Probe chosen = found;
  double lowest =
      grid_quadric_error(search.mesh, search.keys, referenced, target, Grid(search.box, found.h, found.shift));
  for (int j = 0; j < kAlternativeShifts && search.passes < kPassBudget; ++j) {
    const double shift = static_cast<double>(j) / kAlternativeShifts;
    if (shift == found.shift) continue;
    if (progress && !progress(std::min(0.9, 0.02 * search.passes))) {
      cancelled = true;
      return found;
    }
    const std::size_t faces = search.count(found.h, shift);
    if (distance_to(faces, target) > goal) continue;
    const double error =
        grid_quadric_error(search.mesh, search.keys, referenced, target, Grid(search.box, found.h, shift));
    if (error < lowest) lowest = error, chosen = {found.h, shift, faces};
  }
  return chosen;
}

}  // namespace

void cluster_vertices(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                      SimplifyResult& result) {
  std::vector<std::uint8_t> locked;
  if (!settings.locked_vertices.empty()) {
    locked.assign(settings.locked_vertices.begin(), settings.locked_vertices.end());
  }
  std::vector<std::uint8_t> referenced(mesh.vertex_count(), 0);
  for (const Index i : mesh.indices) referenced[i] = 1;
  BoundingBox box;
  for (std::size_t v = 0; v < referenced.size(); ++v) {
    if (referenced[v]) box.add(mesh.positions[v]);
  }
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
    build_identity(mesh, referenced, result);
    return finish(target > 0 ? stop.target_reason : StopReason::max_error, 0.0);
  }
  const double extent = std::max((box.max - box.min).maxCoeff(), 1e-300);
  // The finest grid the 21-bit cell coordinates allow, and a grid of one cell (no face survives).
  const double h_min = extent / static_cast<double>(kAxisMax - 2);
  const double h_error = has_error ? stop.max_error_absolute / std::sqrt(3.0) : std::numeric_limits<double>::infinity();
  if ((target > 0 && target >= input_faces) || h_error < h_min) {
    build_identity(mesh, referenced, result);
    return finish(target > 0 && target >= input_faces ? stop.target_reason : StopReason::max_error, 0.0);
  }

  Search search{mesh, locked, box, {}, {}, 0.0, 0.0, 0};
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
      search.distinct.reserve(target + target / 8);
      // Initial guess: about 2.5 output faces per h² of surface (2.3-2.7 on the libcgal-demo meshes).
      const double h0 = std::sqrt(2.5 * sampled_area(mesh) / static_cast<double>(target));
      Probe best;
      bool found = search_cell_size(search, target, 0.0, h_min, h_hi, h0, kMaxPasses, best, settings.progress,
                                    cancelled);
      // A count that jumps over the target window near the best size: shift the grid by fractions of a cell
      // (a van der Corput sequence, so each shift falls between the earlier ones) and search again from there.
      for (const double shift : kShifts) {
        if (found || cancelled || distance_to(best.faces, target) <= kTolerance * static_cast<double>(target)) break;
        const double hi_shift = std::min(h_hi, extent / (1.0 - shift));
        found = search_cell_size(search, target, shift, h_min, hi_shift, best.h, kShiftPasses, best,
                                 settings.progress, cancelled);
      }
      // Ranked by the quadric representatives' error: only when those are what the build will place.
      if (found && best.shift != 0.0 && !cancelled &&
          settings.cluster_representative == ClusterRepresentative::quadric) {
        best = lowest_error_grid(search, target, referenced, best, settings.progress, cancelled);
      }
      chosen = best;
      const bool within = distance_to(best.faces, target) <= kTolerance * static_cast<double>(target);
      reason = within ? stop.target_reason : StopReason::no_legal_collapse;
    }
  }
  if (cancelled) {
    build_identity(mesh, referenced, result);
    return finish(StopReason::cancelled, 0.0);
  }
  search.measure(chosen.h, chosen.shift);  // no pass when the chosen grid was the last one measured
  const Grid grid(box, chosen.h, chosen.shift);
  build(mesh, search.keys, search.distinct.faces(), referenced, &grid, settings.cluster_representative, result);
  if (settings.progress) settings.progress(1.0);
  finish(reason, chosen.h);
}

}  // namespace meshlod::detail
