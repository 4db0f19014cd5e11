#include "meshlod/solid/solid_octree.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include "detail/union_find.hpp"
#include "meshlod/core/error.hpp"
#include "solid/detail/triangle_box_overlap.hpp"
#include "solid/detail/shell_orientation.hpp"
#include "solid/detail/winding_number.hpp"

namespace meshlod::solid {
namespace {

constexpr int kMaxDepth = 16;
constexpr double kPadding = 1.0 / 64.0;  // of the cube's side, on every side: no face touches the root's boundary

/// The edges not used as often in one direction as in the other. With none, the surface is a closed 2-cycle and its
/// winding number is an integer off the surface (non-manifold but closed solids are accepted).
std::size_t unbalanced_edges(const IndexedMesh& mesh) {
  std::vector<std::pair<std::uint64_t, int>> uses;
  uses.reserve(mesh.indices.size());
  for (std::size_t t = 0; t < mesh.face_count(); ++t) {
    const auto corners = mesh.triangle(t);
    for (int k = 0; k < 3; ++k) {
      const Index a = corners[k], b = corners[(k + 1) % 3];
      if (a == b) continue;
      uses.emplace_back((std::uint64_t{std::min(a, b)} << 32) | std::max(a, b), a < b ? 1 : -1);
    }
  }
  std::sort(uses.begin(), uses.end());
  std::size_t unmatched = 0;
  for (std::size_t i = 0; i < uses.size();) {
    std::size_t j = i;
    int balance = 0;
    for (; j < uses.size() && uses[j].first == uses[i].first; ++j) balance += uses[j].second;
    if (balance != 0) ++unmatched;
    i = j;
  }
  return unmatched;
}

bool contains(const std::vector<std::uint64_t>& sorted, std::uint64_t key) {
  return std::binary_search(sorted.begin(), sorted.end(), key);
}

}  // namespace

SolidOctree::SolidOctree(const IndexedMesh& mesh, const SolidOctreeSettings& settings) {
  if (settings.depth < 1 || settings.depth > kMaxDepth) {
    throw InvalidInput(fmt::format("solid: octree depth {} outside [1, {}]", settings.depth, kMaxDepth));
  }
  check_consistent(mesh);
  if (mesh.face_count() == 0) throw InvalidInput("solid: the mesh has no face");
  IndexedMesh storage;
  surface_ = as_triangle_mesh(mesh, storage);
  surface_.normals.clear();
  surface_.colors.clear();
  surface_.uvs.clear();
  surface_.channels.clear();
  surface_.corner_normals = {};
  surface_.corner_uvs = {};
  surface_.face_materials.clear();
  surface_.material_names.clear();
  // Faces listed with random windings: orient the shells (outward, cavities inward) before giving up on the mesh.
  if (unbalanced_edges(surface_) > 0) reoriented_faces_ = detail::orient_shells(surface_);
  if (const std::size_t unmatched = unbalanced_edges(surface_); unmatched > 0) {
    throw InvalidInput(fmt::format("solid: the mesh is not a closed solid: {} edges are not used equally often in "
                                   "both directions, whatever the orientation (a boundary, or a non-orientable part)",
                                   unmatched));
  }

  BoundingBox box;
  for (std::size_t t = 0; t < surface_.face_count(); ++t) {
    for (Index v : surface_.triangle(t)) box.add(surface_.positions[v]);
  }
  const double extent = (box.max - box.min).maxCoeff();
  if (!(extent > 0)) throw InvalidInput("solid: the mesh has no extent (all its vertices coincide)");
  const double side = extent * (1.0 + 2.0 * kPadding);
  const Vec3 centre = 0.5 * (box.min + box.max);
  root_.min = centre - Vec3::Constant(0.5 * side);
  root_.max = centre + Vec3::Constant(0.5 * side);
  depth_ = settings.depth;
  cell_size_ = side / static_cast<double>(std::uint64_t{1} << depth_);

  IndexedMesh grid_mesh;
  grid_mesh.indices = surface_.indices;
  grid_mesh.positions.reserve(surface_.positions.size());
  for (const Vec3& p : surface_.positions) grid_mesh.positions.push_back(to_grid_units(p));
  subdivide(grid_mesh, settings.max_cells);
  classify_uniform_leaves(grid_mesh);
}

double SolidOctree::error_bound(int level) const {
  return finest_diagonal() * std::ldexp(1.0, depth_ - level);
}

void SolidOctree::subdivide(const IndexedMesh& grid_mesh, std::size_t max_cells) {
  grey_.assign(depth_ + 1, {});
  uniform_.assign(depth_ + 1, {});
  std::vector<std::vector<Index>> lists(depth_ + 1);  // lists[d]: triangles touching the node being visited
  lists[0].resize(grid_mesh.face_count());
  for (Index t = 0; t < lists[0].size(); ++t) lists[0][t] = t;
  // Above the rounding error of the separating-axis products for coordinates up to 2^m (see the detail header).
  const double margin = 1e-9 * std::ldexp(1.0, depth_);
  std::size_t cells = 0;

  const auto visit = [&](auto&& self, int d, std::uint64_t i, std::uint64_t j, std::uint64_t l) -> void {
    grey_[d].push_back(key(i, j, l));
    if (++cells > max_cells) {
      throw InvalidInput(fmt::format("solid: an octree of depth {} needs more than {} cells; use a lower depth",
                                     depth_, max_cells));
    }
    if (d == depth_) return;
    const double child_side = std::ldexp(1.0, depth_ - d - 1);
    for (int child = 0; child < 8; ++child) {
      const std::uint64_t ci = 2 * i + (child & 1), cj = 2 * j + ((child >> 1) & 1), cl = 2 * l + (child >> 2);
      const Vec3 centre = (Vec3(static_cast<double>(ci), static_cast<double>(cj), static_cast<double>(cl)) +
                           Vec3::Constant(0.5)) * child_side;
      std::vector<Index>& touching = lists[d + 1];
      touching.clear();
      for (Index t : lists[d]) {
        const auto [a, b, c] = grid_mesh.triangle(t);
        if (detail::triangle_overlaps_box(centre, 0.5 * child_side + margin, grid_mesh.positions[a],
                                          grid_mesh.positions[b], grid_mesh.positions[c])) {
          touching.push_back(t);
        }
      }
      if (touching.empty()) {
        uniform_[d + 1].push_back(key(ci, cj, cl));
        ++cells;
      } else {
        self(self, d + 1, ci, cj, cl);
      }
    }
  };
  visit(visit, 0, 0, 0, 0);
  for (auto& level : grey_) std::sort(level.begin(), level.end());
  for (auto& level : uniform_) std::sort(level.begin(), level.end());
}

void SolidOctree::classify_uniform_leaves(const IndexedMesh& grid_mesh) {
  std::vector<std::size_t> offset(depth_ + 2, 0);
  for (int d = 0; d <= depth_; ++d) offset[d + 1] = offset[d] + uniform_[d].size();
  const std::size_t leaves = offset[depth_ + 1];
  const Index outside = static_cast<Index>(leaves);  // a virtual leaf standing for everything beyond the root
  meshlod::detail::UnionFind regions(leaves + 1);

  // Two uniform leaves sharing a face lie on the same side: the segment between their centres crosses only their
  // closed boxes, which no face touches. The neighbour of a leaf across a face is found by climbing from the cell
  // of the same depth until a uniform leaf is met (a grey cell there is subdivided: its children find this leaf).
  for (int d = 1; d <= depth_; ++d) {
    const std::int64_t cells_across = std::int64_t{1} << d;
    for (std::size_t n = 0; n < uniform_[d].size(); ++n) {
      const Index self = static_cast<Index>(offset[d] + n);
      const auto c = coords(uniform_[d][n]);
      for (int axis = 0; axis < 3; ++axis) {
        for (int step : {-1, 1}) {
          auto neighbour = c;
          neighbour[axis] += step;
          if (neighbour[axis] < 0 || neighbour[axis] >= cells_across) {
            regions.unite(self, outside);
            continue;
          }
          for (int dd = d; dd >= 1; --dd) {
            const int shift = d - dd;
            const std::uint64_t k = key(static_cast<std::uint64_t>(neighbour[0] >> shift),
                                        static_cast<std::uint64_t>(neighbour[1] >> shift),
                                        static_cast<std::uint64_t>(neighbour[2] >> shift));
            const auto& level = uniform_[dd];
            const auto it = std::lower_bound(level.begin(), level.end(), k);
            if (it != level.end() && *it == k) {
              regions.unite(self, static_cast<Index>(offset[dd] + (it - level.begin())));
              break;
            }
            if (contains(grey_[dd], k)) break;
          }
        }
      }
    }
  }

  // One representative per region: its first leaf, whose centre is at least half its side from the surface.
  std::vector<Index> representative;
  std::vector<Index> region_of(leaves + 1, kInvalidIndex);
  const Index outside_root = regions.find(outside);
  for (Index leaf = 0; leaf < leaves; ++leaf) {
    const Index root = regions.find(leaf);
    if (root == outside_root || region_of[root] != kInvalidIndex) continue;
    region_of[root] = static_cast<Index>(representative.size());
    representative.push_back(leaf);
  }
  regions_ = representative.size() + 1;
  std::vector<NodeColor> region_color(representative.size());
  tbb::parallel_for(std::size_t{0}, representative.size(), [&](std::size_t r) {
    const Index leaf = representative[r];
    int d = 0;
    while (offset[d + 1] <= leaf) ++d;
    const auto c = coords(uniform_[d][leaf - offset[d]]);
    const double side = std::ldexp(1.0, depth_ - d);
    const Vec3 centre = (Vec3(static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])) +
                         Vec3::Constant(0.5)) * side;
    // Non-zero rule: nested shells and inside-out input are classified by the same test.
    region_color[r] = std::abs(detail::winding_number(grid_mesh, centre)) > 0.5 ? NodeColor::black : NodeColor::white;
  });
  uniform_color_.assign(depth_ + 1, {});
  for (int d = 0; d <= depth_; ++d) {
    uniform_color_[d].resize(uniform_[d].size());
    for (std::size_t n = 0; n < uniform_[d].size(); ++n) {
      const Index root = regions.find(static_cast<Index>(offset[d] + n));
      uniform_color_[d][n] = root == outside_root ? NodeColor::white : region_color[region_of[root]];
    }
  }
}

bool SolidOctree::is_grey(int d, std::int64_t i, std::int64_t j, std::int64_t l) const {
  const std::int64_t across = std::int64_t{1} << d;
  if (i < 0 || j < 0 || l < 0 || i >= across || j >= across || l >= across) return false;
  return contains(grey_[d], key(static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(j),
                                static_cast<std::uint64_t>(l)));
}

NodeColor SolidOctree::color(int d, std::int64_t i, std::int64_t j, std::int64_t l) const {
  const std::int64_t across = std::int64_t{1} << d;
  if (i < 0 || j < 0 || l < 0 || i >= across || j >= across || l >= across) return NodeColor::white;
  for (int dd = d; dd >= 0; --dd) {
    const int shift = d - dd;
    const std::uint64_t k = key(static_cast<std::uint64_t>(i >> shift), static_cast<std::uint64_t>(j >> shift),
                                static_cast<std::uint64_t>(l >> shift));
    const auto& level = uniform_[dd];
    const auto it = std::lower_bound(level.begin(), level.end(), k);
    if (it != level.end() && *it == k) return uniform_color_[dd][static_cast<std::size_t>(it - level.begin())];
    if (dd == d && contains(grey_[dd], k)) return NodeColor::grey;
  }
  return NodeColor::grey;  // unreachable for a built octree: the root is grey and every cell has a leaf ancestor
}

OctreeLevelCounts SolidOctree::counts(int level) const {
  OctreeLevelCounts counts;
  counts.nodes = 1;
  for (int d = 1; d <= level; ++d) {
    counts.nodes += 8 * grey_[d - 1].size();
    for (std::size_t n = 0; n < uniform_[d].size(); ++n) {
      (uniform_color_[d][n] == NodeColor::black ? counts.black_leaves : counts.white_leaves) += 1;
    }
  }
  counts.grey_leaves = grey_[level].size();
  return counts;
}

}  // namespace meshlod::solid
