// Out-of-core simplification: quadric clustering streamed from a binary PLY (Lindstrom 2000), then in-core pair
// contraction.
// The algorithm is drawn in include/meshlod/simplify/out_of_core.hpp; the grid, the face quadric and the cell
// representative are the in-core cluster method's (simplify/detail/cell_grid.hpp).
#include "meshlod/simplify/out_of_core.hpp"

#include <sys/resource.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "meshlod/core/error.hpp"
#include "simplify/detail/cell_grid.hpp"
#include "simplify/detail/ply_stream.hpp"

namespace meshlod {
namespace {

using detail::Grid;
using detail::kEmptyKey;
using detail::Triangle;
using detail::Vec3f;

constexpr std::size_t kDefaultClusterCap = 4'000'000;
constexpr int kGridPasses = 8;
constexpr double kGridTolerance = 0.05;

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point& start) {
  const Clock::time_point now = Clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - start).count();
  start = now;
  return ms;
}

Vec3 to_vec3(const Vec3f& p) { return {p[0], p[1], p[2]}; }

// Grid cell key → dense id (numbered by first insertion), open addressing that doubles at half load.
class CellTable {
 public:
  explicit CellTable(std::size_t expected) { rehash(detail::table_size(expected)); }

  [[nodiscard]] std::size_t size() const { return count_; }
  [[nodiscard]] std::size_t bytes() const { return keys_.capacity() * (sizeof(std::uint64_t) + sizeof(Index)); }

  /// The id of `key`, inserted with the next id if absent.
  Index insert(std::uint64_t key) {
    std::size_t i = detail::hash(key) & mask_;
    while (keys_[i] != key) {
      if (keys_[i] == kEmptyKey) {
        if (2 * (count_ + 1) > keys_.size()) {
          rehash(2 * keys_.size());
          return insert(key);
        }
        keys_[i] = key;
        ids_[i] = static_cast<Index>(count_++);
        return ids_[i];
      }
      i = (i + 1) & mask_;
    }
    return ids_[i];
  }
  /// The id of `key`, or kInvalidIndex.
  [[nodiscard]] Index find(std::uint64_t key) const {
    for (std::size_t i = detail::hash(key) & mask_;; i = (i + 1) & mask_) {
      if (keys_[i] == key) return ids_[i];
      if (keys_[i] == kEmptyKey) return kInvalidIndex;
    }
  }
  /// Calls f(key, id) for every entry.
  template <typename F>
  void for_each(F&& f) const {
    for (std::size_t i = 0; i < keys_.size(); ++i) {
      if (keys_[i] != kEmptyKey) f(keys_[i], ids_[i]);
    }
  }

 private:
  void rehash(std::size_t size) {
    std::vector<std::uint64_t> keys(size, kEmptyKey);
    std::vector<Index> ids(size);
    const std::size_t mask = size - 1;
    for (std::size_t j = 0; j < keys_.size(); ++j) {
      if (keys_[j] == kEmptyKey) continue;
      std::size_t i = detail::hash(keys_[j]) & mask;
      while (keys[i] != kEmptyKey) i = (i + 1) & mask;
      keys[i] = keys_[j];
      ids[i] = ids_[j];
    }
    keys_.swap(keys);
    ids_.swap(ids);
    mask_ = size - 1;
  }

  std::vector<std::uint64_t> keys_;
  std::vector<Index> ids_;
  std::size_t mask_ = 0;
  std::size_t count_ = 0;
};

// The kept cell triangles, each once in either orientation (the first seen keeps its orientation): a growing list
// plus an open-addressing set of indices into it.
class TriangleSet {
 public:
  [[nodiscard]] const std::vector<Triangle>& triangles() const { return triangles_; }
  [[nodiscard]] std::size_t bytes() const {
    return triangles_.capacity() * sizeof(Triangle) + slots_.capacity() * sizeof(Index);
  }

  void insert(const Triangle& t) {
    if (2 * (triangles_.size() + 1) > slots_.size()) rehash(std::max<std::size_t>(1024, 2 * slots_.size()));
    const detail::Triple key = detail::sorted(t[0], t[1], t[2]);
    for (std::size_t i = detail::hash(key) & mask_;; i = (i + 1) & mask_) {
      if (slots_[i] == kInvalidIndex) {
        slots_[i] = static_cast<Index>(triangles_.size());
        triangles_.push_back(t);
        return;
      }
      const Triangle& s = triangles_[slots_[i]];
      if (detail::sorted(s[0], s[1], s[2]) == key) return;
    }
  }

 private:
  void rehash(std::size_t size) {
    slots_.assign(size, kInvalidIndex);
    mask_ = size - 1;
    for (std::size_t k = 0; k < triangles_.size(); ++k) {
      const Triangle& t = triangles_[k];
      std::size_t i = detail::hash(detail::sorted(t[0], t[1], t[2])) & mask_;
      while (slots_[i] != kInvalidIndex) i = (i + 1) & mask_;
      slots_[i] = static_cast<Index>(k);
    }
  }

  std::vector<Triangle> triangles_;
  std::vector<Index> slots_;
  std::size_t mask_ = 0;
};

// Occupied cells of the grid with cell size h, counted up to `limit` (a finer grid stops there: its exact count does
// not matter, only that it is too fine).
std::size_t occupied_cells(const std::vector<Vec3f>& positions, const BoundingBox& box, double h, std::size_t limit) {
  const Grid grid(box, h, 0.0);
  std::vector<std::uint64_t> slots(detail::table_size(limit), kEmptyKey);
  const std::size_t mask = slots.size() - 1;
  std::size_t count = 0;
  for (const Vec3f& p : positions) {
    const std::uint64_t key = grid.key(to_vec3(p));
    std::size_t i = detail::hash(key) & mask;
    while (slots[i] != kEmptyKey && slots[i] != key) i = (i + 1) & mask;
    if (slots[i] == kEmptyKey) {
      slots[i] = key;
      if (++count >= limit) break;
    }
  }
  return count;
}

// The cell size that occupies about `cells` cells: a surface occupies ∝ h⁻² cells, so each pass rescales h by
// √(count / cells), starting from the bounding box's surface area spread over `cells` squares.
double choose_cell_size(const std::vector<Vec3f>& positions, const BoundingBox& box, std::size_t cells, double h_min) {
  const Vec3 e = box.max - box.min;
  const double area = 2.0 * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
  double h = std::max(h_min, std::sqrt((area > 0 ? area : e.maxCoeff() * e.maxCoeff()) / static_cast<double>(cells)));
  for (int pass = 0; pass < kGridPasses; ++pass) {
    const std::size_t count = occupied_cells(positions, box, h, 4 * cells);
    const double ratio = static_cast<double>(count) / static_cast<double>(cells);
    if (std::abs(ratio - 1.0) <= kGridTolerance) break;
    const double next = std::max(h_min, h * std::sqrt(std::clamp(ratio, 1.0 / 16, 16.0)));
    if (next == h) break;
    h = next;
  }
  return h;
}

std::size_t peak_rss_bytes() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return static_cast<std::size_t>(usage.ru_maxrss) * 1024;  // kilobytes on Linux
}

// The final face target of settings.simplify, for the input's declared face count; 0 when only max_error stops it
// (as simplify() reads the settings: half the faces only when nothing at all is asked).
std::size_t final_target(const SimplifySettings& s, std::uint64_t faces) {
  if (s.target_faces > 0) return s.target_faces;
  if (s.target_ratio <= 0 && std::isfinite(s.max_error)) return 0;
  const double ratio = s.target_ratio > 0 ? s.target_ratio : 0.5;
  return static_cast<std::size_t>(std::llround(ratio * static_cast<double>(faces)));
}

void check_settings(const OutOfCoreSettings& s) {
  if (!(s.cell_size >= 0) || !std::isfinite(s.cell_size)) {
    throw InvalidInput(fmt::format("cell_size {} is not a finite length >= 0", s.cell_size));
  }
  if (!s.simplify.locked_vertices.empty()) throw InvalidInput("locked_vertices are not supported out of core");
  if (s.simplify.target_ratio < 0 || s.simplify.target_ratio > 1) {
    throw InvalidInput(fmt::format("target_ratio {} is outside (0, 1]", s.simplify.target_ratio));
  }
}

}  // namespace

OutOfCoreResult cluster_out_of_core(const std::filesystem::path& input, IndexedMesh& output,
                                    const OutOfCoreSettings& settings) {
  check_settings(settings);
  OutOfCoreResult result;
  const Clock::time_point start = Clock::now();
  Clock::time_point stage = start;
  detail::PlyStream in(input, settings.chunk_bytes);
  const std::size_t buffer_bytes = settings.chunk_bytes;

  // Pass 1: positions and bounding box.
  std::vector<Vec3f> positions;
  positions.reserve(static_cast<std::size_t>(in.vertex_count()));  // checked against the file size
  Vec3f lo{std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
           std::numeric_limits<float>::infinity()};
  Vec3f hi{-lo[0], -lo[1], -lo[2]};
  in.read_vertices([&](std::span<const Vec3f> chunk) {
    for (const Vec3f& p : chunk) {
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
    }
    positions.insert(positions.end(), chunk.begin(), chunk.end());
  });
  result.input_vertices = positions.size();
  result.vertices_ms = ms_since(stage);
  output = IndexedMesh{};
  if (positions.empty()) {
    result.time_ms = result.vertices_ms;
    result.peak_rss_bytes = peak_rss_bytes();
    result.stop_reason = StopReason::target_faces;
    return result;
  }
  BoundingBox box;
  box.add(to_vec3(lo));
  box.add(to_vec3(hi));
  const double extent = std::max((box.max - box.min).maxCoeff(), 1e-300);
  const double h_min = extent / static_cast<double>(detail::kAxisMax - 2);

  // The grid.
  std::size_t cluster_faces = settings.cluster_faces;
  if (cluster_faces == 0) {
    const std::size_t target = final_target(settings.simplify, in.face_count());
    cluster_faces = target == 0 ? std::min<std::size_t>(kDefaultClusterCap, in.face_count())
                                : std::min(2 * target, std::max(kDefaultClusterCap, target));
  }
  const std::size_t expected_cells = std::max<std::size_t>(cluster_faces / 2, 1);
  double h = settings.cell_size;
  if (h == 0) {
    h = choose_cell_size(positions, box, expected_cells, h_min);
  } else if (h < h_min) {
    throw InvalidInput(fmt::format("cell_size {} gives more than {} cells along an axis of length {}", h,
                                   detail::kAxisMax - 2, extent));
  }
  const Grid grid(box, h, 0.0);
  result.cell_size = h;
  result.grid_ms = ms_since(stage);

  // Pass 2: per-cell quadrics and the kept triangles.
  CellTable cells(expected_cells);
  std::vector<Quadric> quadric;
  quadric.reserve(expected_cells + expected_cells / 4);  // doubling past the goal would waste up to 88 B per cell
  TriangleSet kept;
  std::size_t triangles = 0;
  in.read_faces([&](std::span<const Triangle> chunk) {
    triangles += chunk.size();
    for (const Triangle& t : chunk) {
      const Vec3 p0 = to_vec3(positions[t[0]]), p1 = to_vec3(positions[t[1]]), p2 = to_vec3(positions[t[2]]);
      const Triangle c{cells.insert(grid.key(p0)), cells.insert(grid.key(p1)), cells.insert(grid.key(p2))};
      if (quadric.size() < cells.size()) quadric.resize(cells.size());
      Quadric q;
      if (detail::triangle_quadric(p0, p1, p2, q)) {
        for (const Index id : c) quadric[id] += q;
      }
      if (c[0] != c[1] && c[1] != c[2] && c[0] != c[2]) kept.insert(c);
    }
  });
  result.input_faces = triangles;
  result.occupied_cells = cells.size();
  result.faces_ms = ms_since(stage);

  // Cell means over the vertices in vertex order (as the in-core method sums them), then the representatives.
  const std::size_t nc = cells.size();
  std::vector<Vec3> sum(nc, Vec3::Zero());
  std::vector<Index> count(nc, 0);
  for (const Vec3f& p : positions) {
    const Vec3 x = to_vec3(p);
    const Index id = cells.find(grid.key(x));
    if (id != kInvalidIndex) sum[id] += x, ++count[id];
  }
  result.streaming_peak_bytes = positions.capacity() * sizeof(Vec3f) + cells.bytes() +
                                quadric.capacity() * sizeof(Quadric) + kept.bytes() + buffer_bytes +
                                nc * (sizeof(Vec3) + sizeof(Index));
  positions = {};
  std::vector<Vec3> representative(nc);
  cells.for_each([&](std::uint64_t key, Index id) {
    const Vec3 cell_lo = grid.cell_min(key);
    representative[id] = detail::quadric_representative(quadric[id], sum[id] / static_cast<double>(count[id]),
                                                        cell_lo, cell_lo + Vec3::Constant(h));
  });

  // The clustered mesh: the cells its triangles use, in id order.
  std::vector<Index> remap(nc, kInvalidIndex);
  for (const Triangle& t : kept.triangles()) {
    for (const Index c : t) remap[c] = 0;
  }
  for (std::size_t c = 0; c < nc; ++c) {
    if (remap[c] == kInvalidIndex) continue;
    remap[c] = static_cast<Index>(output.positions.size());
    output.positions.push_back(representative[c]);
  }
  output.indices.reserve(3 * kept.triangles().size());
  for (const Triangle& t : kept.triangles()) {
    for (const Index c : t) output.indices.push_back(remap[c]);
  }
  result.clustered_vertices = result.output_vertices = output.vertex_count();
  result.clustered_faces = result.output_faces = output.face_count();
  result.representatives_ms = ms_since(stage);

  result.diagonal = box.diagonal() > 0 ? box.diagonal() : 1.0;
  result.error_absolute = std::sqrt(3.0) * h;
  result.error = result.error_absolute / result.diagonal;
  result.stop_reason = StopReason::target_faces;
  result.time_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  result.triangles_per_second = result.time_ms > 0 ? 1e3 * static_cast<double>(triangles) / result.time_ms : 0.0;
  result.peak_rss_bytes = peak_rss_bytes();
  return result;
}

OutOfCoreResult simplify_out_of_core(const std::filesystem::path& input, IndexedMesh& output,
                                     const OutOfCoreSettings& settings) {
  OutOfCoreResult result = cluster_out_of_core(input, output, settings);
  SimplifySettings s = settings.simplify;
  // Pair contraction, not qem: clustering leaves folds and non-manifold edges inside cells, whose vertices qem keeps
  // fixed (it stalled at 4.2 M of a 1 M target on the 200 M-triangle torus); pairs closer than a cell may fuse them.
  s.method = SimplifyMethod::pair;
  s.progress = {};
  // The target counts the input's triangles, and relative lengths the input's diagonal: both fixed here, since
  // the in-core stage sees only the clustered mesh.
  s.target_faces = final_target(settings.simplify, result.input_faces);
  s.target_ratio = 0;
  const double unit = s.error_is_absolute ? 1.0 : result.diagonal;
  // The clustering spent part of an error budget: the in-core stage gets what is left.
  if (std::isfinite(s.max_error)) s.max_error = std::max(0.0, s.max_error * unit - result.error_absolute);
  s.pair_distance = s.pair_distance > 0 ? s.pair_distance * unit : result.cell_size;
  s.error_is_absolute = true;
  const Clock::time_point start = Clock::now();
  if (output.face_count() > s.target_faces) {
    result.in_core = simplify(output, s);
    result.stop_reason = result.in_core.stop_reason;
  } else {
    result.stop_reason = settings.simplify.target_faces > 0 ? StopReason::target_faces : StopReason::target_ratio;
  }
  result.in_core_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  result.output_vertices = output.vertex_count();
  result.output_faces = output.face_count();
  result.error_absolute += result.in_core.error_absolute;
  result.error = result.error_absolute / result.diagonal;
  result.time_ms += result.in_core_ms;
  result.triangles_per_second =
      result.time_ms > 0 ? 1e3 * static_cast<double>(result.input_faces) / result.time_ms : 0.0;
  result.peak_rss_bytes = peak_rss_bytes();
  return result;
}

}  // namespace meshlod
