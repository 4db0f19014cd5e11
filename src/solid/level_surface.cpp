#include "solid/detail/level_surface.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <tbb/parallel_for.h>
#include <unordered_map>
#include <utility>
#include <vector>

#include "solid/detail/surface_field.hpp"

namespace meshlod::solid::detail {
namespace {

using Coords = std::array<std::int64_t, 3>;

constexpr int kRefinementSteps = 12;
/// Grey cells that would lose the input are refined this many depths below the level at most.
constexpr int kRefinementLevels = 3;
/// Deepest grid the points are named on: coordinates up to 2^19 fit the 20 bits of SolidOctree::key().
constexpr int kMaxFinest = 19;
/// A cell without a sign change beside one with loops is refined when the input passes this close (a fraction of
/// its side) to its centre.
constexpr double kDeep = 0.25;

std::uint64_t corner_key(const Coords& c) {
  return SolidOctree::key(static_cast<std::uint64_t>(c[0]), static_cast<std::uint64_t>(c[1]),
                          static_cast<std::uint64_t>(c[2]));
}

Index find_sorted(const std::vector<std::uint64_t>& sorted, std::uint64_t key) {
  return static_cast<Index>(std::lower_bound(sorted.begin(), sorted.end(), key) - sorted.begin());
}

/// Cube edge (axis·4 + bit of axis+1 + 2·bit of axis+2) between two cube corners (bit a = coordinate a) that
/// differ in one bit.
int cube_edge(int p, int q) {
  const int lower = p & q, axis = std::countr_zero(static_cast<unsigned>(p ^ q));
  return axis * 4 + ((lower >> ((axis + 1) % 3)) & 1) + 2 * ((lower >> ((axis + 2) % 3)) & 1);
}

int cube_edge_lower_corner(int edge) {
  const int axis = edge / 4;
  return ((edge & 1) << ((axis + 1) % 3)) | (((edge >> 1) & 1) << ((axis + 2) % 3));
}

/// The loops of a cell whose corners are inside where bit c of `inside` is set: for each face, walking its corners
/// counter-clockwise seen from outside the cell, each edge leaving an inside corner is joined to the edge entering
/// the run of inside corners it closes, so two diagonal inside corners are cut off one by one; on the faces of
/// `joined` (bit axis·2 + side) they are joined instead: each edge leaving an inside corner goes to the edge
/// entering the next one, which cuts off the two outside corners. Returns the successor of each crossing edge in its
/// loop (-1 for edges without a crossing).
std::array<int, 12> loop_successors(unsigned inside, unsigned joined) {
  std::array<int, 12> next;
  next.fill(-1);
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      static constexpr int kUv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      std::array<int, 4> ring;
      for (int i = 0; i < 4; ++i) {
        const int* uv = kUv[side == 1 ? i : (4 - i) % 4];
        ring[i] = (side << axis) | (uv[0] << u) | (uv[1] << v);
      }
      const auto in = [&](int i) { return ((inside >> ring[(i + 4) % 4]) & 1) != 0; };
      const bool join = ((joined >> (axis * 2 + side)) & 1) != 0;
      for (int i = 0; i < 4; ++i) {
        if (!in(i) || in(i + 1)) continue;
        if (join) {
          next[cube_edge(ring[i], ring[(i + 1) % 4])] = cube_edge(ring[(i + 1) % 4], ring[(i + 2) % 4]);
          continue;
        }
        int j = i;
        while (in(j)) --j;
        next[cube_edge(ring[i], ring[(i + 1) % 4])] = cube_edge(ring[(j + 4) % 4], ring[(j + 5) % 4]);
      }
    }
  }
  return next;
}

/// The faces (bit axis·2 + side) of a cell with two diagonal inside corners, bit c of `inside` set for inside
/// corners.
unsigned ambiguous_faces(unsigned inside) {
  unsigned faces = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const auto in = [&](int bu, int bv) { return (inside >> ((side << axis) | (bu << u) | (bv << v))) & 1; };
      if (in(0, 0) == in(1, 1) && in(0, 1) == in(1, 0) && in(0, 0) != in(0, 1)) faces |= 1u << (axis * 2 + side);
    }
  }
  return faces;
}

/// Whether an ambiguous face (lower corner `lower`, normal `axis`, the corner at its origin inside when
/// `corner_00_inside`) joins its inside corners: when they are connected through the input's inside on the face, as
/// seen on a grid of samples over it (4-connected). Cutting off the corners of a part that crosses the face between
/// them would drill a spurious handle through it. Both cells of the face sample the same points, so they agree and
/// the loops still close up.
bool joins_inside_corners(const SurfaceField& field, const SolidOctree& octree, const Coords& lower, int axis,
                          double cell_side, bool corner_00_inside) {
  constexpr int kSteps = 16, kSide = kSteps + 1;
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const Vec3 origin(static_cast<double>(lower[0]), static_cast<double>(lower[1]), static_cast<double>(lower[2]));
  std::array<std::uint8_t, kSide * kSide> inside{};  // at (i, j): u = i / kSteps, v = j / kSteps
  for (int j = 0; j < kSide; ++j) {
    for (int i = 0; i < kSide; ++i) {
      const bool corner = (i == 0 || i == kSteps) && (j == 0 || j == kSteps);
      if (corner) {  // the corners' own signs, which the octree may have forced
        inside[j * kSide + i] = ((i == 0) == (j == 0)) == corner_00_inside;
        continue;
      }
      Vec3 p = origin;
      p[u] += static_cast<double>(i) / kSteps;
      p[v] += static_cast<double>(j) / kSteps;
      inside[j * kSide + i] = field.sample(octree.to_mesh_units(p * cell_side)).inside;
    }
  }
  const int start = corner_00_inside ? 0 : kSteps, goal = corner_00_inside ? kSide * kSide - 1 : kSteps * kSide;
  std::vector<int> stack{start};
  inside[start] = 2;  // reached
  while (!stack.empty()) {
    const int at = stack.back();
    stack.pop_back();
    if (at == goal) return true;
    const int i = at % kSide, j = at / kSide;
    for (const auto& [di, dj] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      const int ni = i + di, nj = j + dj;
      if (ni < 0 || nj < 0 || ni >= kSide || nj >= kSide || inside[nj * kSide + ni] != 1) continue;
      inside[nj * kSide + ni] = 2;
      stack.push_back(nj * kSide + ni);
    }
  }
  return false;
}

}  // namespace

LevelSurface build_level_surface(const SolidOctree& octree, int level, bool with_hermite_data) {
  LevelSurface out;
  out.level = level;
  out.cell_side = std::ldexp(1.0, octree.depth() - level);
  const std::vector<std::uint64_t>& cells = octree.grey_cells(level);
  const SurfaceField field(octree.surface());
  out.coverage = cell_coverage(octree, level);
  // Points are named by their coordinates on the grid of the finest refinement, `finest`.
  const int finest = std::min(level + kRefinementLevels, kMaxFinest);
  const int shift = finest - level;
  const double point_unit = std::ldexp(1.0, octree.depth() - finest);  // grid units per finest step
  const auto grid_point = [&](const Coords& c) -> Vec3 {
    return Vec3(static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])) * point_unit;
  };

  std::vector<std::uint64_t> corners;  // of the depth-k cells, sorted
  corners.reserve(8 * cells.size());
  for (std::uint64_t cell : cells) {
    const Coords c = SolidOctree::coords(cell);
    for (int b = 0; b < 8; ++b) {
      corners.push_back(corner_key({(c[0] + (b & 1)) << shift, (c[1] + ((b >> 1) & 1)) << shift,
                                    (c[2] + (b >> 2)) << shift}));
    }
  }
  std::sort(corners.begin(), corners.end());
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());

  // Distance at each point, grid units, and its side (a point on the surface gets 0 and counts inside); the depth-k
  // corners first, then the points of refined cells, found through `refined_point`.
  std::vector<double> value(corners.size());
  std::vector<std::uint8_t> is_inside(corners.size());
  tbb::parallel_for(std::size_t{0}, corners.size(), [&](std::size_t n) {
    Coords c = SolidOctree::coords(corners[n]);
    for (std::int64_t& x : c) x >>= shift;
    int forced = -1;
    for (int b = 0; b < 8 && forced < 0; ++b) {
      const NodeColor color = octree.color(level, c[0] - (b & 1), c[1] - ((b >> 1) & 1), c[2] - (b >> 2));
      if (color != NodeColor::grey) forced = color == NodeColor::black ? 1 : 0;
    }
    const FieldSample s = field.sample(octree.to_mesh_units(grid_point(SolidOctree::coords(corners[n]))));
    is_inside[n] = forced >= 0 ? static_cast<std::uint8_t>(forced) : static_cast<std::uint8_t>(s.inside);
    value[n] = s.distance / octree.cell_size();
  });
  std::unordered_map<std::uint64_t, Index> refined_point;
  const auto point_index = [&](const Coords& c) {
    const std::uint64_t key = corner_key(c);
    const auto it = std::lower_bound(corners.begin(), corners.end(), key);
    if (it != corners.end() && *it == key) return static_cast<Index>(it - corners.begin());
    return refined_point.at(key);
  };
  // The cell of depth d at (i, j, l): its corners (finest coordinates) and the inside bits of their signs.
  const auto cell_corners = [&](int d, const Coords& c) {
    std::array<Coords, 8> out_corners;
    const int s_d = finest - d;
    for (int b = 0; b < 8; ++b) {
      out_corners[b] = {(c[0] + (b & 1)) << s_d, (c[1] + ((b >> 1) & 1)) << s_d, (c[2] + (b >> 2)) << s_d};
    }
    return out_corners;
  };
  const auto inside_bits = [&](int d, const Coords& c) {
    unsigned inside = 0;
    const auto at = cell_corners(d, c);
    for (int b = 0; b < 8; ++b) inside |= static_cast<unsigned>(is_inside[point_index(at[b])]) << b;
    return inside;
  };

  // Where the field vanishes on the sign-changing edge from point a (finest coordinates) along `axis`, `side` grid
  // units long: the parameter along it and the field sample there.
  const auto locate_crossing = [&](const Coords& a, int axis, double side) {
    Coords b = a;
    b[axis] += static_cast<std::int64_t>(std::llround(side / point_unit));
    const Index ia = point_index(a), ib = point_index(b);
    const Vec3 pa = grid_point(a);
    const auto point_at = [&](double t) {
      Vec3 p = pa;
      p[axis] += t * side;
      return p;
    };
    // Signed distances, negative inside; the corner with the inside flag is the negative end.
    double ta = 0, tb = 1;
    double fa = is_inside[ia] ? -value[ia] : value[ia], fb = is_inside[ib] ? -value[ib] : value[ib];
    double t = fa == fb ? 0.5 : fa / (fa - fb);
    FieldSample s = field.sample(octree.to_mesh_units(point_at(t)));
    // Regula falsi (Illinois) on the field along the edge: exact after one step where one face is nearest to both
    // ends, a few steps near edges and corners of the input. Stopped where the field's sign disagrees with the
    // corners' (a corner the octree forced, on a defective input): the interpolated point is kept then.
    const bool consistent = (fa <= 0) != (fb <= 0);
    const double tolerance = 1e-10 * side * octree.cell_size();  // mesh units
    for (int iteration = 0; consistent && iteration < kRefinementSteps && s.distance > tolerance;
         ++iteration) {
      const double f = s.inside ? -s.distance / octree.cell_size() : s.distance / octree.cell_size();
      if ((f <= 0) == (fa <= 0)) {
        ta = t;
        fa = f;
        fb *= 0.5;
      } else {
        tb = t;
        fb = f;
        fa *= 0.5;
      }
      t = fa == fb ? 0.5 * (ta + tb) : std::clamp(ta + (tb - ta) * fa / (fa - fb), ta, tb);
      s = field.sample(octree.to_mesh_units(point_at(t)));
    }
    return std::pair{t, s};
  };

  // Cells that hold loops, (depth, key): the depth-k grey cells with a sign change, and the cells of refinements.
  // A grey cell without one would lose the input inside it (a part thinner than the cell between corners of one
  // sign) and with it the bound dist(P -> P_k); it is refined: its points of the next depth that lie only in such
  // cells sample the input, the others (on the boundary of the refined region) keep the cells' one sign, so the
  // surface found inside meets no face of a cell that is not refined and closes up on its own. Refined cells
  // without a sign change that may still hold the input (its distance from the centre within half a diagonal) are
  // refined again, down to depth `finest`. All of it lies in the grey cells of depth k: P_k stays feasible.
  std::vector<std::pair<int, std::uint64_t>> active;
  std::vector<std::uint64_t> refine;
  // Of the cells of depth d without a sign change, keeps in `refine` those that the input crosses deeply (within
  // kDeep of a side from the centre) or that have no face neighbour among `with_loops` (sorted, depth d). Next to a
  // cell the surface crosses, input that only grazes a cell is near P_k already, and a separate closed piece there
  // would only add a component (the tip of a box's corner poking into a cell).
  const auto keep_lost = [&](int d, std::vector<std::uint64_t>& candidates,
                             const std::vector<std::uint64_t>& with_loops) {
    const double deep = kDeep * std::ldexp(1.0, octree.depth() - d) * octree.cell_size();
    std::erase_if(candidates, [&](std::uint64_t cell) {
      const Coords c = SolidOctree::coords(cell);
      bool beside_loops = false;
      for (int face = 0; face < 6 && !beside_loops; ++face) {
        Coords n = c;
        n[face / 2] += face % 2 ? 1 : -1;
        beside_loops = std::min({n[0], n[1], n[2]}) >= 0 &&
                       std::binary_search(with_loops.begin(), with_loops.end(), corner_key(n));
      }
      if (!beside_loops) return false;
      const int s_centre = finest - d - 1;
      const Vec3 centre = grid_point({(2 * c[0] + 1) << s_centre, (2 * c[1] + 1) << s_centre,
                                      (2 * c[2] + 1) << s_centre});
      return field.sample(octree.to_mesh_units(centre)).distance > deep;
    });
  };
  {
    std::vector<bool> has_loops(cells.size());
    for (std::size_t n = 0; n < cells.size(); ++n) {
      const unsigned inside = inside_bits(level, SolidOctree::coords(cells[n]));
      has_loops[n] = inside != 0 && inside != 255;
      if (has_loops[n]) active.emplace_back(level, cells[n]);
    }
    // A cell without a sign change is left alone only when the surface of a neighbour with loops is within the
    // bound of all input in the cell: every crossing of that neighbour (where marching cubes puts its vertices;
    // its patches lie in their convex hull) within a cell diagonal of the corners of that input. Otherwise it is
    // refined. The crossings of the neighbour's edges do not depend on the refinement: refined cells have no
    // sign change, so those edges are none of theirs.
    const auto near_input = [&](std::size_t cell, const Vec3& q) {  // q in cells of depth k
      const CellCoverage& input = out.coverage;
      for (Index k = input.input_offsets[cell]; k < input.input_offsets[cell + 1]; ++k) {
        if (!within_diagonal((input.input_corners[k] - q).squaredNorm())) return false;
      }
      return true;
    };
    const auto crossings_near_input = [&](std::size_t cell, const Coords& at) {
      const unsigned inside = inside_bits(level, at);
      for (int e = 0; e < 12; ++e) {
        const int axis = e / 4, lower = cube_edge_lower_corner(e);
        if (((inside >> lower) & 1) == ((inside >> (lower | (1 << axis))) & 1)) continue;
        const Coords a{at[0] + (lower & 1), at[1] + ((lower >> 1) & 1), at[2] + (lower >> 2)};
        const double t =
            std::clamp(locate_crossing({a[0] << shift, a[1] << shift, a[2] << shift}, axis, out.cell_side).first,
                       kCrossingCornerGap, 1 - kCrossingCornerGap);
        Vec3 q(static_cast<double>(a[0]), static_cast<double>(a[1]), static_cast<double>(a[2]));
        q[axis] += t;
        if (!near_input(cell, q)) return false;
      }
      return true;
    };
    for (std::size_t n = 0; n < cells.size(); ++n) {
      if (has_loops[n]) continue;
      const Coords c = SolidOctree::coords(cells[n]);
      bool covered = out.coverage.input_offsets[n] == out.coverage.input_offsets[n + 1];
      for (int bit = 0; bit < 27 && !covered; ++bit) {
        const Coords at{c[0] + bit % 3 - 1, c[1] + (bit / 3) % 3 - 1, c[2] + bit / 9 - 1};
        if (bit == 13 || std::min({at[0], at[1], at[2]}) < 0) continue;  // 13: the cell itself
        const std::uint64_t key = corner_key(at);
        const Index m = find_sorted(cells, key);
        covered = m < cells.size() && cells[m] == key && has_loops[m] && crossings_near_input(n, at);
      }
      if (!covered && level < finest) refine.push_back(cells[n]);
    }
  }
  for (int d = level; d < finest && !refine.empty(); ++d) {
    const int s_next = finest - d - 1;
    // New points of depth d + 1: cell centres, face centres and edge midpoints of the refined cells.
    std::vector<std::uint64_t> fresh;
    for (std::uint64_t cell : refine) {
      const Coords c = SolidOctree::coords(cell);
      for (int n = 0; n < 27; ++n) {
        const Coords p{(2 * c[0] + n % 3) << s_next, (2 * c[1] + (n / 3) % 3) << s_next, (2 * c[2] + n / 9) << s_next};
        const std::uint64_t key = corner_key(p);
        if (!std::binary_search(corners.begin(), corners.end(), key) && !refined_point.contains(key)) {
          fresh.push_back(key);
        }
      }
    }
    std::sort(fresh.begin(), fresh.end());
    fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
    const std::size_t first = value.size();
    value.resize(first + fresh.size());
    is_inside.resize(first + fresh.size());
    for (std::size_t n = 0; n < fresh.size(); ++n) refined_point.emplace(fresh[n], static_cast<Index>(first + n));
    tbb::parallel_for(std::size_t{0}, fresh.size(), [&](std::size_t n) {
      const Coords p = SolidOctree::coords(fresh[n]);
      // The depth-d cells holding p (1, 2 or 4 of them: p is no corner of depth d); free when all are refined.
      const std::int64_t step = std::int64_t{1} << (finest - d);
      std::uint64_t holder = 0;
      bool free = true;
      for (int b = 0; b < 8; ++b) {
        Coords cell;
        bool exists = true;
        for (int a = 0; a < 3; ++a) {
          const bool on_plane = p[a] % step == 0;
          if (!on_plane && ((b >> a) & 1)) exists = false;
          cell[a] = p[a] / step - (on_plane && ((b >> a) & 1) ? 1 : 0);
        }
        if (!exists) continue;
        const std::uint64_t key = SolidOctree::key(static_cast<std::uint64_t>(std::max<std::int64_t>(cell[0], 0)),
                                                   static_cast<std::uint64_t>(std::max<std::int64_t>(cell[1], 0)),
                                                   static_cast<std::uint64_t>(std::max<std::int64_t>(cell[2], 0)));
        const bool refined = std::min({cell[0], cell[1], cell[2]}) >= 0 &&
                             std::binary_search(refine.begin(), refine.end(), key);
        if (refined) holder = key;
        free = free && refined;
      }
      const FieldSample s = field.sample(octree.to_mesh_units(grid_point(p)));
      value[first + n] = s.distance / octree.cell_size();
      is_inside[first + n] = free ? static_cast<std::uint8_t>(s.inside)
                                  : static_cast<std::uint8_t>(inside_bits(d, SolidOctree::coords(holder)) & 1);
    });
    std::vector<std::uint64_t> next_refine, with_loops;
    const double half_diagonal = 0.5 * std::sqrt(3.0) * std::ldexp(1.0, octree.depth() - d - 1) * octree.cell_size();
    for (std::uint64_t cell : refine) {
      const Coords c = SolidOctree::coords(cell);
      for (int b = 0; b < 8; ++b) {
        const Coords child{2 * c[0] + (b & 1), 2 * c[1] + ((b >> 1) & 1), 2 * c[2] + (b >> 2)};
        const std::uint64_t key = corner_key(child);
        const unsigned inside = inside_bits(d + 1, child);
        if (inside != 0 && inside != 255) {
          active.emplace_back(d + 1, key);
          with_loops.push_back(key);
          continue;
        }
        if (d + 1 == finest) continue;
        const Vec3 centre = grid_point({(2 * child[0] + 1) << (s_next - 1), (2 * child[1] + 1) << (s_next - 1),
                                        (2 * child[2] + 1) << (s_next - 1)});
        if (field.sample(octree.to_mesh_units(centre)).distance <= half_diagonal) next_refine.push_back(key);
      }
    }
    std::sort(next_refine.begin(), next_refine.end());
    std::sort(with_loops.begin(), with_loops.end());
    if (d + 1 < finest) keep_lost(d + 1, next_refine, with_loops);
    refine = std::move(next_refine);
  }

  // Loops per cell, first with their crossings named by edge key (finest lower corner · 4 + axis; a sign-changing
  // edge is an edge of no refined cell, so edges of different depths never share a key).
  std::vector<std::uint64_t> loop_edge_keys;
  std::vector<int> loop_edge_depth;
  // The ambiguous faces of the cells with loops, each decided once (two cells share it, and decide alike) and in
  // parallel: (lower corner key, depth · 3 + axis) -> whether it joins its inside corners.
  struct AmbiguousFace {
    std::pair<std::uint64_t, int> key;
    bool corner_00_inside = false;
  };
  std::vector<AmbiguousFace> ambiguous_list;
  const auto for_each_ambiguous_face = [&](int d, const Coords& c, unsigned inside, auto&& visit) {
    const unsigned ambiguous = ambiguous_faces(inside);
    for (int face = 0; face < 6; ++face) {
      if (((ambiguous >> face) & 1) == 0) continue;
      const int axis = face / 2;
      Coords lower = c;
      lower[axis] += face % 2;
      visit(face, std::pair{corner_key(lower), d * 3 + axis}, ((inside >> ((face % 2) << axis)) & 1) != 0);
    }
  };
  for (const auto& [d, cell] : active) {
    const Coords c = SolidOctree::coords(cell);
    for_each_ambiguous_face(d, c, inside_bits(d, c), [&](int, std::pair<std::uint64_t, int> key, bool corner_00) {
      ambiguous_list.push_back({key, corner_00});
    });
  }
  std::sort(ambiguous_list.begin(), ambiguous_list.end(),
            [](const AmbiguousFace& x, const AmbiguousFace& y) { return x.key < y.key; });
  ambiguous_list.erase(std::unique(ambiguous_list.begin(), ambiguous_list.end(),
                                   [](const AmbiguousFace& x, const AmbiguousFace& y) { return x.key == y.key; }),
                       ambiguous_list.end());
  std::vector<std::uint8_t> joins(ambiguous_list.size());
  tbb::parallel_for(std::size_t{0}, ambiguous_list.size(), [&](std::size_t n) {
    const auto& [key, code] = ambiguous_list[n].key;
    const int d = code / 3;
    joins[n] = joins_inside_corners(field, octree, SolidOctree::coords(key), code % 3,
                                    std::ldexp(1.0, octree.depth() - d), ambiguous_list[n].corner_00_inside);
  });
  for (const auto& [d, cell] : active) {
    const Coords c = SolidOctree::coords(cell);
    const double side = std::ldexp(1.0, octree.depth() - d);
    const unsigned inside = inside_bits(d, c);
    unsigned joined = 0;
    for_each_ambiguous_face(d, c, inside, [&](int face, std::pair<std::uint64_t, int> key, bool) {
      const auto it = std::lower_bound(ambiguous_list.begin(), ambiguous_list.end(), key,
                                       [](const AmbiguousFace& x, const std::pair<std::uint64_t, int>& k) {
                                         return x.key < k;
                                       });
      if (joins[static_cast<std::size_t>(it - ambiguous_list.begin())] != 0) joined |= 1u << face;
    });
    const std::array<int, 12> next = loop_successors(inside, joined);
    std::array<bool, 12> used{};
    for (int start = 0; start < 12; ++start) {
      if (next[start] < 0 || used[start]) continue;
      // Walked backwards: the successor rule leaves the inside on the left seen from outside the cell, which
      // orients the patch towards the inside; reversed, its normal points outward.
      std::vector<int> loop;
      for (int e = start; !used[e]; e = next[e]) {
        used[e] = true;
        loop.push_back(e);
      }
      std::reverse(loop.begin(), loop.end());
      for (int e : loop) {
        const int lower = cube_edge_lower_corner(e);
        const Coords at{(c[0] + (lower & 1)) << (finest - d), (c[1] + ((lower >> 1) & 1)) << (finest - d),
                        (c[2] + (lower >> 2)) << (finest - d)};
        loop_edge_keys.push_back(corner_key(at) * 4 + static_cast<std::uint64_t>(e / 4));
        loop_edge_depth.push_back(d);
        out.loop_cube_edges.push_back(static_cast<std::uint8_t>(e));
      }
      out.loop_offsets.push_back(static_cast<Index>(loop_edge_keys.size()));
      out.loop_cell_lo.push_back(Vec3(static_cast<double>(c[0]), static_cast<double>(c[1]),
                                      static_cast<double>(c[2])) * side);
      out.loop_cell_side.push_back(side);
    }
  }
  out.crossing_edges = loop_edge_keys;
  std::sort(out.crossing_edges.begin(), out.crossing_edges.end());
  out.crossing_edges.erase(std::unique(out.crossing_edges.begin(), out.crossing_edges.end()), out.crossing_edges.end());
  out.loop_vertices.resize(loop_edge_keys.size());
  out.edge_sides.resize(out.crossing_edges.size());
  for (std::size_t n = 0; n < loop_edge_keys.size(); ++n) {
    out.loop_vertices[n] = find_sorted(out.crossing_edges, loop_edge_keys[n]);
    out.edge_sides[out.loop_vertices[n]] = std::ldexp(1.0, octree.depth() - loop_edge_depth[n]);
  }

  out.crossings.resize(out.crossing_edges.size());
  if (with_hermite_data) {
    out.surface_points.resize(out.crossing_edges.size());
    out.surface_normals.resize(out.crossing_edges.size());
  }
  tbb::parallel_for(std::size_t{0}, out.crossing_edges.size(), [&](std::size_t n) {
    const std::uint64_t edge = out.crossing_edges[n];
    const int axis = static_cast<int>(edge & 3);
    const double side = out.edge_sides[n];
    const Coords a = SolidOctree::coords(edge >> 2);
    const auto [t, s] = locate_crossing(a, axis, side);
    out.crossings[n] = grid_point(a);
    out.crossings[n][axis] += t * side;
    if (with_hermite_data) {
      out.surface_points[n] = octree.to_grid_units(s.point);
      out.surface_normals[n] = s.normal;
    }
  });
  return out;
}

}  // namespace meshlod::solid::detail
