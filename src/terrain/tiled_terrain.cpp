// Tiled triangulation (tiled_terrain.hpp): tiles are cut from the field one at a time per worker, triangulated in
// their own grid coordinates (geo = the tile's offset in the field, unit cells), and welded in tile order.
#include "meshlod/terrain/tiled_terrain.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include "meshlod/core/error.hpp"
#include "meshlod/terrain/rtin.hpp"
#include "terrain/detail/border_polyline.hpp"
#include "terrain/detail/greedy_fixed_frame.hpp"

namespace meshlod {
namespace {

struct TileBox {
  std::size_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // first and last column and row, shared with the neighbours
};

// A tile's triangulation until it is welded: the field sample of each vertex, triangles counter-clockwise in grid
// coordinates, and the tile's guaranteed error.
struct TileMesh {
  std::vector<std::uint64_t> samples;
  std::vector<Index> indices;
  double bound = 0.0;
};

struct Tiling {
  Tiling(const HeightField& field, std::size_t tile_size)
      : size(tile_size),
        width(field.width()),
        height(field.height()),
        count_x((field.width() - 2) / tile_size + 1),
        count_y((field.height() - 2) / tile_size + 1) {}

  [[nodiscard]] std::size_t count() const { return count_x * count_y; }
  [[nodiscard]] TileBox box(std::size_t tile) const {
    const std::size_t tx = tile % count_x, ty = tile / count_x;
    return {tx * size, ty * size, std::min((tx + 1) * size, width - 1), std::min((ty + 1) * size, height - 1)};
  }

  std::size_t size, width, height, count_x, count_y;
};

HeightField cut_tile(const HeightField& field, const TileBox& b) {
  HeightField tile(b.x1 - b.x0 + 1, b.y1 - b.y0 + 1);
  const auto src = field.heights();
  auto dst = tile.heights();
  for (std::size_t y = b.y0; y <= b.y1; ++y) {
    std::copy_n(src.begin() + static_cast<std::ptrdiff_t>(y * field.width() + b.x0), tile.width(),
                dst.begin() + static_cast<std::ptrdiff_t>((y - b.y0) * tile.width()));
    if (field.is_complete()) continue;
    for (std::size_t x = b.x0; x <= b.x1; ++x) {
      if (!field.is_valid(x, y)) tile.set_valid(x - b.x0, y - b.y0, false);
    }
  }
  tile.geo.origin_x = static_cast<double>(b.x0);
  tile.geo.origin_y = static_cast<double>(b.y0);
  return tile;
}

// The tile's mesh, whose positions are field grid coordinates (integers), as field samples.
TileMesh compact(IndexedMesh&& mesh, std::size_t field_width, double bound) {
  TileMesh t;
  t.samples.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions) {
    t.samples.push_back(static_cast<std::uint64_t>(std::llround(p.y())) * field_width +
                        static_cast<std::uint64_t>(std::llround(p.x())));
  }
  t.indices = std::move(mesh.indices);
  t.bound = bound;
  return t;
}

// The polyline of the n samples from (x, y) in steps of (dx, dy).
terrain_detail::BorderPolyline border_polyline(const HeightField& field, std::size_t x, std::size_t y,
                                               std::size_t dx, std::size_t dy, std::size_t n, double tolerance) {
  std::vector<double> heights(n);
  std::vector<std::uint8_t> valid(field.is_complete() ? 0 : n);
  for (std::size_t i = 0; i < n; ++i) {
    heights[i] = field.at(x + i * dx, y + i * dy);
    if (!valid.empty()) valid[i] = field.is_valid(x + i * dx, y + i * dy) ? 1 : 0;
  }
  return terrain_detail::simplify_border(heights, valid, tolerance);
}

TileMesh greedy_tile(const HeightField& field, const TileBox& b, double tolerance) {
  const std::size_t w = b.x1 - b.x0, h = b.y1 - b.y0;
  std::vector<std::array<std::uint32_t, 2>> frame;
  double bound = 0.0;
  // Each line from its first sample (x, y) in the field, (lx, ly) in the tile.
  auto add_line = [&](std::size_t x, std::size_t y, std::size_t dx, std::size_t dy, std::size_t n, std::size_t lx,
                      std::size_t ly) {
    const terrain_detail::BorderPolyline line = border_polyline(field, x, y, dx, dy, n, tolerance);
    bound = std::max(bound, line.max_error);
    for (std::size_t k : line.kept) {
      if (k == 0 || k == n - 1) continue;  // the tile's corners, which the builder starts from
      frame.push_back({static_cast<std::uint32_t>(lx + k * dx), static_cast<std::uint32_t>(ly + k * dy)});
    }
  };
  add_line(b.x0, b.y0, 1, 0, w + 1, 0, 0);
  add_line(b.x0, b.y1, 1, 0, w + 1, 0, h);
  add_line(b.x0, b.y0, 0, 1, h + 1, 0, 0);
  add_line(b.x1, b.y0, 0, 1, h + 1, w, 0);
  GreedySettings settings;
  settings.max_error = tolerance;
  settings.keep_sequence = false;
  GreedyResult r = terrain_detail::greedy_insertion_with_fixed_frame(cut_tile(field, b), settings, frame);
  return compact(std::move(r.mesh), field.width(), std::max(bound, r.max_error));
}

TileMesh rtin_tile(const HeightField& field, const TileBox& b, double tolerance, const RtinBorderErrors& floors,
                   RtinBorderErrors& border) {
  const HeightField tile = cut_tile(field, b);
  const RtinModel model(tile, floors, tolerance);
  border = model.border_errors();
  double bound = 0.0;
  IndexedMesh mesh = model.extract(tolerance, &bound);
  return compact(std::move(mesh), field.width(), bound);
}

// Welds tile meshes into one: a vertex on a tile's frame is the same vertex as that sample in any other tile.
class Welder {
 public:
  explicit Welder(const HeightField& field) : field_(field), flip_(field.geo.cell_x * field.geo.cell_y < 0) {}

  void add(const TileMesh& tile, const TileBox& b) {
    const std::size_t w = field_.width();
    local_.resize(tile.samples.size());
    for (std::size_t v = 0; v < tile.samples.size(); ++v) {
      const std::uint64_t s = tile.samples[v];
      const std::size_t x = s % w, y = s / w;
      if (x == b.x0 || x == b.x1 || y == b.y0 || y == b.y1) {
        const auto [it, fresh] = frame_.try_emplace(s, static_cast<Index>(mesh_.positions.size()));
        local_[v] = it->second;
        if (!fresh) continue;
      } else {
        local_[v] = static_cast<Index>(mesh_.positions.size());
      }
      mesh_.positions.emplace_back(field_.geo.x(static_cast<double>(x)), field_.geo.y(static_cast<double>(y)),
                                   field_.at(x, y));
    }
    for (std::size_t c = 0; c < tile.indices.size(); c += 3) {
      const Index a = local_[tile.indices[c]], p = local_[tile.indices[c + 1]], q = local_[tile.indices[c + 2]];
      if (flip_) {
        mesh_.add_triangle(a, q, p);
      } else {
        mesh_.add_triangle(a, p, q);
      }
    }
    bound_ = std::max(bound_, tile.bound);
  }

  [[nodiscard]] IndexedMesh take_mesh() { return std::move(mesh_); }
  [[nodiscard]] double bound() const { return bound_; }

 private:
  const HeightField& field_;
  bool flip_;
  IndexedMesh mesh_;
  std::unordered_map<std::uint64_t, Index> frame_;
  std::vector<Index> local_;
  double bound_ = 0.0;
};

bool is_power_of_two(std::size_t n) { return n != 0 && (n & (n - 1)) == 0; }

// The neighbours' border errors facing each tile, from the last round.
RtinBorderErrors facing_floors(const Tiling& tiling, const std::vector<RtinBorderErrors>& last, std::size_t tile) {
  RtinBorderErrors floors;
  if (last.empty()) return floors;
  const std::size_t tx = tile % tiling.count_x, ty = tile / tiling.count_x;
  if (ty > 0) floors.lines[RtinBorderErrors::north] = last[tile - tiling.count_x].lines[RtinBorderErrors::south];
  if (ty + 1 < tiling.count_y) floors.lines[RtinBorderErrors::south] = last[tile + tiling.count_x].lines[RtinBorderErrors::north];
  if (tx > 0) floors.lines[RtinBorderErrors::west] = last[tile - 1].lines[RtinBorderErrors::east];
  if (tx + 1 < tiling.count_x) floors.lines[RtinBorderErrors::east] = last[tile + 1].lines[RtinBorderErrors::west];
  return floors;
}

// Both sides of every shared border split the same midpoints.
bool borders_agree(const Tiling& tiling, const std::vector<RtinBorderErrors>& borders, double tolerance) {
  const auto same_splits = [&](const std::vector<double>& a, const std::vector<double>& b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                      [&](double x, double y) { return (x > tolerance) == (y > tolerance); });
  };
  for (std::size_t tile = 0; tile < tiling.count(); ++tile) {
    const std::size_t tx = tile % tiling.count_x, ty = tile / tiling.count_x;
    const auto& lines = borders[tile].lines;
    if (tx + 1 < tiling.count_x &&
        !same_splits(lines[RtinBorderErrors::east], borders[tile + 1].lines[RtinBorderErrors::west])) {
      return false;
    }
    if (ty + 1 < tiling.count_y &&
        !same_splits(lines[RtinBorderErrors::south], borders[tile + tiling.count_x].lines[RtinBorderErrors::north])) {
      return false;
    }
  }
  return true;
}

}  // namespace

TiledTerrainResult tiled_triangulate(const HeightField& field, const TiledTerrainSettings& settings) {
  const auto start = std::chrono::steady_clock::now();
  if (field.width() < 2 || field.height() < 2) throw InvalidInput("tiled_triangulate: the grid needs at least 2 x 2 samples");
  if (!(settings.max_error >= 0.0)) throw InvalidInput("tiled_triangulate: max_error must be >= 0");
  if (settings.tile_size < 2) throw InvalidInput("tiled_triangulate: tile_size must be at least 2 cells");
  const Tiling tiling(field, settings.tile_size);
  if (settings.method == TerrainMethod::quadtree &&
      (!is_power_of_two(settings.tile_size) || (field.width() - 1) % settings.tile_size != 0 ||
       (field.height() - 1) % settings.tile_size != 0)) {
    throw InvalidInput(fmt::format("tiled quadtree: the tile size must be a power of two dividing the grid's cells, "
                                   "this grid has {} x {} cells and the tile size is {}",
                                   field.width() - 1, field.height() - 1, settings.tile_size));
  }
  TiledTerrainResult result;
  result.tiles_x = tiling.count_x;
  result.tiles_y = tiling.count_y;
  tbb::task_arena arena(settings.threads == 0 ? tbb::task_arena::automatic : static_cast<int>(settings.threads));
  Welder welder(field);
  std::vector<TileMesh> meshes;
  // Tiles in parallel, each into its own slot; welding in tile order keeps the output independent of scheduling.
  auto run_tiles = [&](std::size_t first, std::size_t end, auto&& build) {
    meshes.resize(end - first);
    arena.execute([&] {
      tbb::parallel_for(first, end, [&](std::size_t tile) { meshes[tile - first] = build(tile); });
    });
  };
  if (settings.method == TerrainMethod::delaunay) {
    // One row of tiles at a time: memory stays at a row's tile meshes beside the output.
    for (std::size_t row = 0; row < tiling.count_y; ++row) {
      const std::size_t first = row * tiling.count_x, end = first + tiling.count_x;
      run_tiles(first, end, [&](std::size_t tile) { return greedy_tile(field, tiling.box(tile), settings.max_error); });
      for (std::size_t tile = first; tile < end; ++tile) welder.add(meshes[tile - first], tiling.box(tile));
    }
  } else {
    // Rebuild every tile with its neighbours' border errors as floors until both sides of every border split the
    // same midpoints. Whether a midpoint splits only ever turns from no to yes between rounds (a floor above the
    // tolerance forces the split, and forced splits only force more), towards the fixpoint where both sides agree,
    // so this ends (in practice after two or three rounds): each round short of the fixpoint turns at least one
    // midpoint on an inner border from no to yes, and every sample is the midpoint of one diamond. The cap, one more
    // than the inner borders' samples, turns a broken argument into an error instead of a hang.
    const std::size_t max_rounds =
        (tiling.count_x - 1) * tiling.height + (tiling.count_y - 1) * tiling.width + 1;
    std::vector<RtinBorderErrors> last, next(tiling.count());
    for (result.rounds = 1;; ++result.rounds) {
      if (result.rounds > max_rounds) {
        throw std::logic_error(fmt::format("tiled quadtree: tile borders still disagree after {} rounds", max_rounds));
      }
      run_tiles(0, tiling.count(), [&](std::size_t tile) {
        return rtin_tile(field, tiling.box(tile), settings.max_error, facing_floors(tiling, last, tile), next[tile]);
      });
      if (borders_agree(tiling, next, settings.max_error)) break;
      last = next;
    }
    for (std::size_t tile = 0; tile < tiling.count(); ++tile) welder.add(meshes[tile], tiling.box(tile));
  }
  result.bound = welder.bound();
  result.mesh = welder.take_mesh();
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace meshlod
