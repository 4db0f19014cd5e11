// Greedy insertion (Garland & Heckbert 1995). The Delaunay kernel works in grid coordinates (column, row), where
// every vertex is an integer point: the predicates' filters almost never fail and the rasteriser is exact.
// World coordinates are applied only when the mesh is written out.
#include "meshlod/terrain/greedy_insertion.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/detail/populated_reserve.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/geometry/delaunay_2d.hpp"
#include "terrain/detail/greedy_fixed_frame.hpp"
#include "terrain/detail/pruned_scan.hpp"
#include "terrain/detail/triangle_heap.hpp"
#include "terrain/detail/triangle_raster.hpp"
#include "terrain/detail/vertex_removal.hpp"

namespace meshlod {

const char* stop_reason_name(TerrainStopReason reason) {
  switch (reason) {
    case TerrainStopReason::max_error: return "max_error";
    case TerrainStopReason::max_faces: return "max_faces";
    case TerrainStopReason::exact: return "exact";
  }
  return "unknown";
}

namespace {

class GreedyBuilder {
 public:
  // `frame` null: the plain method. Otherwise the frame's samples are settled beforehand: its vertices are
  // inserted first and its samples are never scanned (see greedy_fixed_frame.hpp).
  GreedyBuilder(const HeightField& field, const GreedySettings& settings,
                const std::vector<std::array<std::uint32_t, 2>>* frame)
      : field_(field), settings_(settings), frame_vertices_(frame) {
    scan_frame_.xmax = static_cast<std::int64_t>(field.width()) - 1;
    scan_frame_.ymax = static_cast<std::int64_t>(field.height()) - 1;
    if (field.is_complete()) {
      blocks_ = terrain_detail::HeightBlocks(field.heights().data(), static_cast<std::int64_t>(field.width()),
                                             static_cast<std::int64_t>(field.height()));
    }
  }

  GreedyResult run() {
    const auto start = std::chrono::steady_clock::now();
    const std::size_t w = field_.width(), h = field_.height();
    const bool flip = field_.geo.cell_x * field_.geo.cell_y < 0;  // grid CCW -> world CW
    TerrainSequence& seq = result_.sequence;
    seq.width = w;
    seq.height = h;
    seq.geo = field_.geo;
    dt_.reserve(1024);
    const std::uint32_t xmax = static_cast<std::uint32_t>(w - 1), ymax = static_cast<std::uint32_t>(h - 1);
    for (const auto& [x, y] : {std::pair{0u, 0u}, {xmax, 0u}, {xmax, ymax}, {0u, ymax}}) add_vertex(x, y);
    if (frame_vertices_ != nullptr) {
      for (const auto& [x, y] : *frame_vertices_) add_vertex(x, y);
    }
    std::size_t level = result_.sequence.vertices.size();
    seq.base = level;
    for (Index t = 0; t < dt_.triangle_count(); ++t) refresh(t, static_cast<std::uint32_t>(level));
    seq.level_error.assign(level, 0.0);
    seq.level_faces.assign(level, 0);

    TerrainStopReason reason = TerrainStopReason::max_error;
    while (true) {
      // The heap holds exactly the triangles above the tolerance; once it is empty, the level's error is the
      // largest of the others.
      const double err = heap_.empty() ? *std::max_element(errors_.begin(), errors_.end()) : heap_.top_key();
      seq.level_error.push_back(err);
      seq.level_faces.push_back(static_cast<std::uint32_t>(dt_.triangle_count()));
      if (heap_.empty()) {
        reason = err == 0.0 ? TerrainStopReason::exact : TerrainStopReason::max_error;
        break;
      }
      const Index top = heap_.top();
      const Index sample = candidate_[top];
      const auto x = static_cast<std::uint32_t>(sample % w), y = static_cast<std::uint32_t>(sample / w);
      const bool on_border = x == 0 || y == 0 || x == xmax || y == ymax;
      if (settings_.max_faces != 0 && dt_.triangle_count() + (on_border ? 1 : 2) > settings_.max_faces) {
        reason = TerrainStopReason::max_faces;
        break;
      }
      add_vertex(x, y, top);
      ++level;
      for (Index t : dt_.changed_triangles()) refresh(t, static_cast<std::uint32_t>(level));
      ++result_.insertions;
    }
    result_.level = level;
    result_.stop_reason = reason;

    // The mesh: the live triangles (grid counter-clockwise), optionally thinned, then in world coordinates.
    // Triangles holding a no-data sample are left out: the mesh has holes where the raster has no data.
    std::vector<std::array<Index, 3>> triangles;
    std::vector<double> errors;
    detail::reserve_populated(triangles, dt_.triangle_count());
    detail::reserve_populated(errors, dt_.triangle_count());
    for (Index t = 0; t < dt_.triangle_count(); ++t) {
      if (has_nodata_[t]) continue;
      triangles.push_back(dt_.triangle(t));
      errors.push_back(errors_[t]);
    }
    result_.max_error = errors.empty() ? 0.0 : *std::max_element(errors.begin(), errors.end());
    if (settings_.remove_redundant_vertices && reason != TerrainStopReason::max_faces) {
      std::vector<terrain_detail::GridVertex> grid;
      detail::reserve_populated(grid, seq.vertices.size());
      for (const auto& v : seq.vertices) grid.push_back({v.column, v.row, v.height});
      std::vector<Index> order;
      detail::reserve_populated(order, seq.vertices.size() - seq.base);
      for (auto v = static_cast<Index>(seq.vertices.size()); v-- > seq.base;) order.push_back(v);
      result_.removed_vertices =
          terrain_detail::remove_redundant_vertices(field_, grid, triangles, errors, settings_.max_error, order);
      result_.max_error = errors.empty() ? 0.0 : *std::max_element(errors.begin(), errors.end());
    }
    IndexedMesh& mesh = result_.mesh;
    // Vertices keep their insertion order (mesh vertex i is sequence vertex i when nothing was removed).
    std::vector<Index> remap;
    detail::reserve_populated(remap, seq.vertices.size());
    remap.assign(seq.vertices.size(), kInvalidIndex);
    for (const auto& tri : triangles) {
      for (Index v : tri) remap[v] = 0;
    }
    detail::reserve_populated(mesh.positions, seq.vertices.size());
    for (Index v = 0; v < seq.vertices.size(); ++v) {
      if (remap[v] == kInvalidIndex) continue;
      remap[v] = static_cast<Index>(mesh.positions.size());
      const auto& p = seq.vertices[v];
      mesh.positions.emplace_back(field_.geo.x(p.column), field_.geo.y(p.row), p.height);
    }
    detail::reserve_populated(mesh.indices, triangles.size() * 3);
    for (auto tri : triangles) {
      if (flip) std::swap(tri[1], tri[2]);
      mesh.add_triangle(remap[tri[0]], remap[tri[1]], remap[tri[2]]);
    }
    if (!settings_.keep_sequence) result_.sequence = TerrainSequence{};
    result_.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return std::move(result_);
  }

 private:
  void add_vertex(std::uint32_t x, std::uint32_t y, Index hint = kInvalidIndex) {
    detail::grow_populated(result_.sequence.vertices, result_.sequence.vertices.size() + 1);
    const Index v = dt_.insert(Vec2(x, y), hint);
    if (v != static_cast<Index>(result_.sequence.vertices.size())) {
      throw InvalidInput("greedy_insertion: internal error (sample inserted twice)");
    }
    result_.sequence.vertices.push_back({x, y, field_.at(x, y)});
  }

  // Rescans triangle t (created or rewritten at `level`) and re-records its lifetime.
  void refresh(Index t, std::uint32_t level) {
    if (t >= errors_.size()) {
      // Populated growth: these tables grow one triangle at a time (see populated_reserve.hpp).
      const std::size_t n = static_cast<std::size_t>(t) + 1;
      detail::grow_populated(errors_, n);
      detail::grow_populated(candidate_, n);
      detail::grow_populated(record_, n);
      detail::grow_populated(has_nodata_, n);
      errors_.resize(static_cast<std::size_t>(t) + 1, 0.0);
      candidate_.resize(static_cast<std::size_t>(t) + 1, kInvalidIndex);
      record_.resize(static_cast<std::size_t>(t) + 1, kInvalidIndex);
      has_nodata_.resize(static_cast<std::size_t>(t) + 1, 0);
    }
    const auto tri = dt_.triangle(t);
    const auto& vs = result_.sequence.vertices;
    const auto& a = vs[tri[0]];
    const auto& b = vs[tri[1]];
    const auto& c = vs[tri[2]];
    const terrain_detail::ScanFrame* frame = frame_vertices_ ? &scan_frame_ : nullptr;
    terrain_detail::TriangleScan scan =
        field_.is_complete()
            ? terrain_detail::scan_triangle_pruned(field_.heights().data(), blocks_, scratch_, a.column, a.row,
                                                   a.height, b.column, b.row, b.height, c.column, c.row, c.height,
                                                   frame)
            : terrain_detail::scan_triangle(field_.heights().data(), field_.valid_mask().data(),
                                            static_cast<std::int64_t>(field_.width()), a.column, a.row, a.height,
                                            b.column, b.row, b.height, c.column, c.row, c.height,
                                            std::numeric_limits<double>::infinity(), frame);
    // The frame is not scanned, so a no-data frame vertex (all of them are vertices) is checked here.
    if (frame_vertices_ != nullptr && !field_.is_complete()) {
      for (const auto* p : {&a, &b, &c}) {
        if (!field_.is_valid(p->column, p->row)) scan.has_invalid = true;
      }
    }
    const auto sample_index = [&](std::int64_t x, std::int64_t y) {
      return x < 0 ? kInvalidIndex : static_cast<Index>(y * static_cast<std::int64_t>(field_.width()) + x);
    };
    has_nodata_[t] = scan.has_invalid ? 1 : 0;
    if (scan.has_invalid) {
      // Split first, whatever the tolerance, while it holds a valid sample that is not a corner: the triangles
      // left with no-data samples then hold nothing but no-data and corners, and are dropped from the mesh.
      candidate_[t] = sample_index(scan.split_x, scan.split_y);
      errors_[t] = candidate_[t] == kInvalidIndex ? 0.0 : std::numeric_limits<double>::infinity();
    } else {
      errors_[t] = scan.error;
      candidate_[t] = sample_index(scan.x, scan.y);
    }
    // Only triangles that can still be split are queued: the heap stays small, and the loop ends when it is empty.
    if (errors_[t] > settings_.max_error && candidate_[t] != kInvalidIndex) {
      heap_.update(t, errors_[t]);
    } else {
      heap_.erase(t);
    }

    if (!settings_.keep_sequence) return;
    auto& records = result_.sequence.triangles;
    if (record_[t] != kInvalidIndex) records[record_[t]].died = level;
    record_[t] = kInvalidIndex;
    if (!scan.has_invalid) {
      TerrainSequence::Triangle rec;
      rec.v = tri;
      if (field_.geo.cell_x * field_.geo.cell_y < 0) std::swap(rec.v[1], rec.v[2]);
      rec.born = level;
      rec.died = TerrainSequence::kNever;
      record_[t] = static_cast<Index>(records.size());
      records.push_back(rec);
    }
  }

  const HeightField& field_;
  GreedySettings settings_;
  const std::vector<std::array<std::uint32_t, 2>>* frame_vertices_;
  terrain_detail::ScanFrame scan_frame_;
  terrain_detail::HeightBlocks blocks_;  // complete grids only: they take the pruned scan
  terrain_detail::PrunedScanScratch scratch_;
  Delaunay2D dt_;
  std::vector<double> errors_;
  std::vector<Index> candidate_;
  std::vector<Index> record_;
  std::vector<std::uint8_t> has_nodata_;  // per triangle: it holds a no-data sample
  terrain_detail::TriangleHeap heap_;
  GreedyResult result_;
};

}  // namespace

namespace {

void check_greedy_input(const HeightField& field, const GreedySettings& settings) {
  if (field.width() < 2 || field.height() < 2) throw InvalidInput("greedy_insertion: the grid needs at least 2 x 2 samples");
  if (!(settings.max_error >= 0.0)) throw InvalidInput("greedy_insertion: max_error must be >= 0");
  if (field.size() >= kInvalidIndex) throw InvalidInput("greedy_insertion: more than 2^32 samples (tile the grid)");
}

}  // namespace

GreedyResult greedy_insertion(const HeightField& field, const GreedySettings& settings) {
  check_greedy_input(field, settings);
  GreedyBuilder builder(field, settings, nullptr);
  return builder.run();
}

namespace terrain_detail {

GreedyResult greedy_insertion_with_fixed_frame(const HeightField& tile, const GreedySettings& settings,
                                               const std::vector<std::array<std::uint32_t, 2>>& frame_vertices) {
  check_greedy_input(tile, settings);
  GreedyBuilder builder(tile, settings, &frame_vertices);
  return builder.run();
}

}  // namespace terrain_detail

}  // namespace meshlod
