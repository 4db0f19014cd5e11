#include "meshlod/maps/remesh.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

#include "detail/base_charts.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/maps/surface_locator.hpp"
#include "meshlod/metrics/point_triangle_distance.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"

namespace meshlod::maps {

namespace {

// Domain vertices have integer barycentrics in their base triangle, summing to kScale: exact midpoints down to
// level kMaxDepth.
constexpr int kMaxDepth = 16;
constexpr std::uint32_t kScale = 1u << kMaxDepth;

using Weights = std::array<std::uint32_t, 3>;
using Key = std::array<std::uint32_t, 4>;
using EdgeKey = std::array<std::uint32_t, 8>;

template <std::size_t N>
struct ArrayHash {
  std::size_t operator()(const std::array<std::uint32_t, N>& a) const {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (const std::uint32_t x : a) h = (h ^ x) * 0x100000001b3ull + (h >> 29);
    return static_cast<std::size_t>(h);
  }
};

Weights midpoint(const Weights& a, const Weights& b) {
  return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
}

Vec3 to_barycentric(const Weights& w) { return Vec3(w[0], w[1], w[2]) / static_cast<double>(kScale); }

// The domain point in the plane of its base triangle's (b1, b2) barycentrics.
Vec2 to_plane(const Vec3& b) { return b.tail<2>(); }

// The output vertices: one per domain point, shared between base triangles through canonical keys.
class DomainVertices {
 public:
  DomainVertices(const Hierarchy& h, const SurfaceLocator& locator, RemeshResult& result)
      : hierarchy_(h), locator_(locator), result_(result) {}

  [[nodiscard]] Key key(Index face, const Weights& w) const {
    const auto t = hierarchy_.base.triangle(face);
    for (int k = 0; k < 3; ++k) {
      if (w[k] == kScale) return {0, t[k], 0, 0};
    }
    for (int k = 0; k < 3; ++k) {
      if (w[k] != 0) continue;
      const Index a = t[(k + 1) % 3], b = t[(k + 2) % 3];
      const std::uint32_t wa = w[(k + 1) % 3], wb = w[(k + 2) % 3];
      return a < b ? Key{1, a, b, wa} : Key{1, b, a, wb};
    }
    return {2, face, w[0], w[1]};
  }

  Index vertex(Index face, const Weights& w) {
    const Key k = key(face, w);
    const auto [it, inserted] = ids_.try_emplace(k, static_cast<Index>(result_.mesh.positions.size()));
    if (inserted) {
      if (k[0] == 0) {
        result_.mesh.positions.push_back(hierarchy_.base.positions[k[1]]);  // base vertices are original vertices
      } else {
        const SurfacePoint p = locator_.locate({face, to_barycentric(w)});
        result_.approximate_points += !p.is_exact;
        result_.mesh.positions.push_back(p.position);
      }
    }
    return it->second;
  }

  [[nodiscard]] EdgeKey edge_key(Index face, const Weights& a, const Weights& b) const {
    Key ka = key(face, a), kb = key(face, b);
    if (kb < ka) std::swap(ka, kb);
    return {ka[0], ka[1], ka[2], ka[3], kb[0], kb[1], kb[2], kb[3]};
  }

 private:
  const Hierarchy& hierarchy_;
  const SurfaceLocator& locator_;
  RemeshResult& result_;
  std::unordered_map<Key, Index, ArrayHash<4>> ids_;
};

// A triangle of the adaptive domain subdivision.
struct Node {
  Index face = kInvalidIndex;  ///< base triangle
  std::array<Weights, 3> corners{};
  int level = 0;
  Index first_child = kInvalidIndex;
  std::vector<Index> points;  ///< original vertices mapped into this triangle
  double error = -1;          ///< E(t), -1 until computed
};

class AdaptiveRemesher {
 public:
  AdaptiveRemesher(const IndexedMesh& original, const Hierarchy& h, const SurfaceLocator& locator,
                   const AdaptiveRemeshSettings& settings, RemeshResult& result)
      : original_(original), hierarchy_(h), locator_(locator), settings_(settings), result_(result),
        vertices_(h, locator, result), surface_(original) {}

  void run() {
    for (Index f = 0; f < hierarchy_.base.face_count(); ++f) {
      Node root;
      root.face = f;
      root.corners = {Weights{kScale, 0, 0}, Weights{0, kScale, 0}, Weights{0, 0, kScale}};
      nodes_.push_back(std::move(root));
    }
    for (Index v = 0; v < original_.vertex_count(); ++v) {
      const DomainPoint& p = hierarchy_.parameter[v];
      if (p.face != kInvalidIndex) nodes_[p.face].points.push_back(v);
    }
    // A worklist instead of sweeps over all nodes until none changes (quadratic: joint.off took minutes). Whether
    // a leaf must split only grows with the set of split edges, so any order reaches the same subdivision (until the
    // budget below cuts in: then the worklist's order decides which leaves were refined, deterministically); a leaf
    // is looked at again only when an edge it holds, or half of one, is split.
    // Refinement for the error stops at a budget of triangles (closure still completes, so the remesh stays
    // crack-free): where Π⁻¹ falls back to a nearest triangle, E(t) need not shrink with t, and splitting on
    // would fill a region down to max_level (4^12 triangles per base triangle; joint.off at 45° ran for minutes).
    const std::size_t budget = std::max<std::size_t>(16 * original_.face_count(), std::size_t{1} << 16);
    for (std::size_t i = 0; i < nodes_.size(); ++i) enqueue(i);
    while (!work_.empty()) {
      const std::size_t i = work_.back();
      work_.pop_back();
      is_queued_[i] = 0;
      if (nodes_[i].first_child != kInvalidIndex || nodes_[i].level >= settings_.max_level) continue;
      const bool may_refine = nodes_.size() < budget;
      if ((may_refine && error(i) > result_.bound) || needs_red(i) || (may_refine && green_fails(i))) split(i);
    }
    emit();
  }

 private:
  double triangle_error(Index face, const std::array<Weights, 3>& c, const std::vector<Index>& points) {
    const Vec3 a = position(face, c[0]), b = position(face, c[1]), d = position(face, c[2]);
    const Vec3 centroid = (to_barycentric(c[0]) + to_barycentric(c[1]) + to_barycentric(c[2])) / 3;
    const SurfacePoint mid = locator_.locate({face, centroid});
    double e = point_triangle_distance(mid.position, a, b, d);
    for (const Index v : points) e = std::max(e, point_triangle_distance(original_.positions[v], a, b, d));
    // The other side: the flat triangle over the surface. Near a boundary or a hole the region Π⁻¹ maps into t
    // can be a thin crescent along the flat triangle's edge, close to it everywhere while the triangle's middle
    // spans empty space (elephant-with-holes, b9_mesh: 3 % of B with every original vertex within 1 %).
    for (const Vec3& q : std::array<Vec3, 4>{(a + b + d) / 3, (a + b) / 2, (b + d) / 2, (d + a) / 2}) {
      e = std::max(e, surface_.closest_point(q, std::numeric_limits<double>::infinity(), mid.face).distance);
    }
    return e;
  }

  Vec3 position(Index face, const Weights& w) { return result_.mesh.positions[vertices_.vertex(face, w)]; }

  double error(std::size_t i) {
    if (nodes_[i].error < 0) nodes_[i].error = triangle_error(nodes_[i].face, nodes_[i].corners, nodes_[i].points);
    return nodes_[i].error;
  }

  bool is_split(Index face, const Weights& a, const Weights& b) const {
    return split_edges_.count(vertices_.edge_key(face, a, b)) != 0;
  }

  // The leaf's split edges, as corner index k of edge (k, k+1).
  std::vector<int> split_sides(std::size_t i) const {
    std::vector<int> sides;
    const Node& n = nodes_[i];
    for (int k = 0; k < 3; ++k) {
      if (is_split(n.face, n.corners[k], n.corners[(k + 1) % 3])) sides.push_back(k);
    }
    return sides;
  }

  // Restricted closure: two or more split edges, or a neighbour two levels finer along an edge.
  bool needs_red(std::size_t i) const {
    const Node& n = nodes_[i];
    const std::vector<int> sides = split_sides(i);
    if (sides.size() >= 2) return true;
    for (const int k : sides) {
      const Weights& a = n.corners[k];
      const Weights& b = n.corners[(k + 1) % 3];
      const Weights m = midpoint(a, b);
      if (is_split(n.face, a, m) || is_split(n.face, m, b)) return true;
    }
    return false;
  }

  // The two halves of a leaf with one split edge k: (c_k, m, c_{k+2}) and (m, c_{k+1}, c_{k+2}).
  std::array<std::array<Weights, 3>, 2> green_halves(const Node& n, int k) const {
    const Weights m = midpoint(n.corners[k], n.corners[(k + 1) % 3]);
    return {{{n.corners[k], m, n.corners[(k + 2) % 3]}, {m, n.corners[(k + 1) % 3], n.corners[(k + 2) % 3]}}};
  }

  std::array<double, 2> green_errors(std::size_t i, int k) {
    const Node& n = nodes_[i];
    const auto halves = green_halves(n, k);
    std::array<std::vector<Index>, 2> points;
    const Vec2 apex = to_plane(to_barycentric(halves[0][2])), m = to_plane(to_barycentric(halves[0][1]));
    for (const Index v : n.points) {
      // The line apex -> m separates the halves: the first holds corner k.
      const Vec2 p = to_plane(hierarchy_.parameter[v].barycentric);
      const Vec2 ck = to_plane(to_barycentric(n.corners[k]));
      const double side = (m - apex).x() * (p - apex).y() - (m - apex).y() * (p - apex).x();
      const double side_k = (m - apex).x() * (ck - apex).y() - (m - apex).y() * (ck - apex).x();
      points[(side > 0) == (side_k > 0) ? 0 : 1].push_back(v);
    }
    return {triangle_error(n.face, halves[0], points[0]), triangle_error(n.face, halves[1], points[1])};
  }

  bool green_fails(std::size_t i) {
    const std::vector<int> sides = split_sides(i);
    if (sides.size() != 1) return false;
    const auto e = green_errors(i, sides[0]);
    return std::max(e[0], e[1]) > result_.bound;
  }

  // Queues node i (once) and, the first time, files it under its edges and their halves (see run()).
  void enqueue(std::size_t i) {
    if (is_queued_.size() < nodes_.size()) {
      const std::size_t from = is_queued_.size();
      is_queued_.resize(nodes_.size(), 0);
      for (std::size_t n = from; n < nodes_.size(); ++n) {
        const Node& node = nodes_[n];
        for (int k = 0; k < 3; ++k) {
          const Weights& a = node.corners[k];
          const Weights& b = node.corners[(k + 1) % 3];
          const Weights m = midpoint(a, b);
          for (const auto& [p, q] : {std::pair{a, b}, std::pair{a, m}, std::pair{m, b}}) {
            holders_[vertices_.edge_key(node.face, p, q)].push_back(static_cast<Index>(n));
          }
        }
      }
    }
    if (is_queued_[i]) return;
    is_queued_[i] = 1;
    work_.push_back(i);
  }

  void split(std::size_t i) {
    const Index face = nodes_[i].face;
    const std::array<Weights, 3> c = nodes_[i].corners;
    for (int k = 0; k < 3; ++k) split_edges_.insert(vertices_.edge_key(face, c[k], c[(k + 1) % 3]));
    const Weights m01 = midpoint(c[0], c[1]), m12 = midpoint(c[1], c[2]), m20 = midpoint(c[2], c[0]);
    const std::array<std::array<Weights, 3>, 4> children{
        {{c[0], m01, m20}, {m01, c[1], m12}, {m20, m12, c[2]}, {m12, m20, m01}}};
    const Index first = static_cast<Index>(nodes_.size());
    const int level = nodes_[i].level + 1;
    for (const auto& corners : children) {
      Node child;
      child.face = face;
      child.corners = corners;
      child.level = level;
      nodes_.push_back(std::move(child));
    }
    // The leaves that may have to split now: those holding one of the three edges just split (one more split
    // side) or an edge of which it is a half (a neighbour two levels finer); then the children.
    for (int k = 0; k < 3; ++k) {
      const auto holders = holders_.find(vertices_.edge_key(face, c[k], c[(k + 1) % 3]));
      if (holders == holders_.end()) continue;
      for (const Index n : holders->second) enqueue(n);
    }
    for (Index c4 = 0; c4 < 4; ++c4) enqueue(first + c4);
    result_.max_level = std::max(result_.max_level, level);
    // Each point goes to the child that holds it best (largest smallest barycentric).
    std::vector<Index> points = std::move(nodes_[i].points);
    nodes_[i].points.clear();
    nodes_[i].first_child = first;
    for (const Index v : points) {
      const Vec2 p = to_plane(hierarchy_.parameter[v].barycentric);
      Index best = first;
      double best_score = -1e300;
      for (Index c4 = 0; c4 < 4; ++c4) {
        const auto& q = children[c4];
        const Vec3 w = detail::barycentric_2d(p, to_plane(to_barycentric(q[0])), to_plane(to_barycentric(q[1])),
                                              to_plane(to_barycentric(q[2])));
        if (w.minCoeff() > best_score) {
          best_score = w.minCoeff();
          best = first + c4;
        }
      }
      nodes_[best].points.push_back(v);
    }
  }

  void emit() {
    IndexedMesh& mesh = result_.mesh;
    double worst = 0;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      const Node& n = nodes_[i];
      if (n.first_child != kInvalidIndex) continue;
      const std::vector<int> sides = split_sides(i);
      if (sides.empty()) {
        worst = std::max(worst, error(i));
        mesh.add_triangle(vertices_.vertex(n.face, n.corners[0]), vertices_.vertex(n.face, n.corners[1]),
                          vertices_.vertex(n.face, n.corners[2]));
        continue;
      }
      const auto e = green_errors(i, sides[0]);
      worst = std::max({worst, e[0], e[1]});
      for (const auto& half : green_halves(n, sides[0])) {
        mesh.add_triangle(vertices_.vertex(n.face, half[0]), vertices_.vertex(n.face, half[1]),
                          vertices_.vertex(n.face, half[2]));
      }
    }
    result_.estimated_error = worst;
    result_.is_bound_met = worst <= result_.bound;
  }

  const IndexedMesh& original_;
  const Hierarchy& hierarchy_;
  const SurfaceLocator& locator_;
  const AdaptiveRemeshSettings& settings_;
  RemeshResult& result_;
  DomainVertices vertices_;
  const TriangleBvh surface_;  ///< the original surface, for the distance of the flat triangles to it
  std::vector<Node> nodes_;
  std::unordered_set<EdgeKey, ArrayHash<8>> split_edges_;
  std::unordered_map<EdgeKey, std::vector<Index>, ArrayHash<8>> holders_;  ///< edge -> nodes holding it or a half
  std::vector<std::size_t> work_;
  std::vector<std::uint8_t> is_queued_;
};

}  // namespace

double largest_box_side(const IndexedMesh& mesh) {
  const BoundingBox box = mesh.bounding_box();
  return box.is_empty() ? 0.0 : (box.max - box.min).maxCoeff();
}

RemeshResult uniform_remesh(const IndexedMesh& original, const Hierarchy& hierarchy, int levels) {
  if (levels < 0 || levels > 10) throw InvalidInput(fmt::format("maps: uniform levels must be in [0, 10], got {}", levels));
  const auto start = std::chrono::steady_clock::now();
  RemeshResult result;
  result.max_level = levels;
  const SurfaceLocator locator(original, hierarchy);
  DomainVertices vertices(hierarchy, locator, result);
  const std::uint32_t n = 1u << levels;
  const std::uint32_t step = kScale / n;
  std::vector<Index> grid;
  for (Index f = 0; f < hierarchy.base.face_count(); ++f) {
    // Row-major triangle of points P(i, j), i + j <= n, with barycentrics ((n-i-j), i, j) / n.
    grid.clear();
    for (std::uint32_t i = 0; i <= n; ++i) {
      for (std::uint32_t j = 0; i + j <= n; ++j) grid.push_back(vertices.vertex(f, {(n - i - j) * step, i * step, j * step}));
    }
    auto at = [&](std::uint32_t i, std::uint32_t j) {
      // Rows before i hold (n+1) + n + ... + (n+2-i) points.
      const std::size_t row = static_cast<std::size_t>(i) * (2 * n + 3 - i) / 2;
      return grid[row + j];
    };
    for (std::uint32_t i = 0; i < n; ++i) {
      for (std::uint32_t j = 0; i + j < n; ++j) {
        result.mesh.add_triangle(at(i, j), at(i + 1, j), at(i, j + 1));
        if (i + j + 1 < n) result.mesh.add_triangle(at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
      }
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

RemeshResult adaptive_remesh(const IndexedMesh& original, const Hierarchy& hierarchy,
                             const AdaptiveRemeshSettings& settings) {
  if (!(settings.tolerance > 0) || !std::isfinite(settings.tolerance)) {
    throw InvalidInput(fmt::format("maps: tolerance must be positive and finite, got {}", settings.tolerance));
  }
  if (settings.max_level < 0 || settings.max_level > kMaxDepth) {
    throw InvalidInput(fmt::format("maps: max_level must be in [0, {}], got {}", kMaxDepth, settings.max_level));
  }
  const auto start = std::chrono::steady_clock::now();
  RemeshResult result;
  result.bound = settings.tolerance * largest_box_side(original);
  const SurfaceLocator locator(original, hierarchy);
  AdaptiveRemesher(original, hierarchy, locator, settings, result).run();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace meshlod::maps
