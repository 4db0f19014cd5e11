// Binned SAH build, collapse to a 4-wide tree, and branch-and-bound closest-point query. See the header for the
// algorithm and the layout.
#include "meshlod/metrics/triangle_bvh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/point_triangle_distance.hpp"

namespace meshlod {
namespace {

constexpr int kMaxSahDepth = 48;  // below this depth, median splits: bounds the tree depth to 48 + 32 levels
constexpr int kStackSize = 256;  // >= 3 pushes per level of a tree at most 80 levels deep
constexpr float kFloatMax = std::numeric_limits<float>::max();

double half_area(const BoundingBox& b) {
  if (b.is_empty()) return 0.0;
  const Vec3 e = b.max - b.min;
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

void merge(BoundingBox& into, const BoundingBox& b) {
  into.min = into.min.cwiseMin(b.min);
  into.max = into.max.cwiseMax(b.max);
}

/// Float that is <= d (round down) or >= d (round up), so a float box contains its double box.
float round_down(double d) {
  float f = static_cast<float>(d);
  if (static_cast<double>(f) > d) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}
float round_up(double d) {
  float f = static_cast<float>(d);
  if (static_cast<double>(f) < d) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

/// A built subtree as seen from its parent: box, and either an inner node index (count 0) or a leaf range.
struct ChildRef {
  BoundingBox box;
  std::uint32_t ref = 0;
  std::uint32_t count = 0;
};

class Builder {
 public:
  Builder(const std::vector<BoundingBox>& boxes, const std::vector<Vec3>& centroids, const TriangleBvhSettings& s,
          std::vector<std::uint32_t>& order)
      : boxes_(boxes), centroids_(centroids), settings_(s), order_(order) {}

  /// Builds the subtree over order_[begin, end) and returns it; inner nodes go to `nodes` (as ChildRef pairs).
  ChildRef build(std::uint32_t begin, std::uint32_t end, int depth,
                 std::vector<std::array<ChildRef, 2>>& nodes) {
    ChildRef out;
    for (std::uint32_t i = begin; i < end; ++i) merge(out.box, boxes_[order_[i]]);
    const std::uint32_t n = end - begin;
    if (n <= static_cast<std::uint32_t>(settings_.max_leaf_size)) {
      out.ref = begin;
      out.count = n;
      return out;
    }
    const std::uint32_t mid = split(begin, end, depth);
    const auto index = static_cast<std::uint32_t>(nodes.size());
    nodes.emplace_back();
    ChildRef left = build(begin, mid, depth + 1, nodes);
    ChildRef right = build(mid, end, depth + 1, nodes);
    nodes[index] = {left, right};
    out.ref = index;
    out.count = 0;
    return out;
  }

 private:
  /// Partitions order_[begin, end) and returns the split position, strictly inside the range.
  std::uint32_t split(std::uint32_t begin, std::uint32_t end, int depth) {
    BoundingBox cb;
    for (std::uint32_t i = begin; i < end; ++i) cb.add(centroids_[order_[i]]);
    const Vec3 extent = cb.max - cb.min;
    int axis = 0;
    if (extent.y() > extent[axis]) axis = 1;
    if (extent.z() > extent[axis]) axis = 2;

    if (depth < kMaxSahDepth && extent[axis] > 0) {
      const int bins = settings_.bins;
      double best_cost = std::numeric_limits<double>::infinity();
      int best_axis = -1;
      int best_bin = -1;
      std::vector<BoundingBox> bin_box(static_cast<std::size_t>(bins));
      std::vector<std::uint32_t> bin_count(static_cast<std::size_t>(bins));
      std::vector<double> right_cost(static_cast<std::size_t>(bins));
      for (int k = 0; k < 3; ++k) {
        if (!(extent[k] > 0)) continue;
        std::fill(bin_box.begin(), bin_box.end(), BoundingBox{});
        std::fill(bin_count.begin(), bin_count.end(), 0u);
        const double scale = bins / extent[k];
        for (std::uint32_t i = begin; i < end; ++i) {
          const std::uint32_t t = order_[i];
          const int b = bin_of(centroids_[t][k], cb.min[k], scale);
          merge(bin_box[b], boxes_[t]);
          ++bin_count[b];
        }
        // right_cost[b] = area·count of bins b..bins-1
        BoundingBox acc;
        std::uint32_t cnt = 0;
        for (int b = bins - 1; b > 0; --b) {
          merge(acc, bin_box[b]);
          cnt += bin_count[b];
          right_cost[b] = cnt ? half_area(acc) * cnt : std::numeric_limits<double>::infinity();
        }
        acc = BoundingBox{};
        cnt = 0;
        for (int b = 0; b + 1 < bins; ++b) {
          merge(acc, bin_box[b]);
          cnt += bin_count[b];
          if (cnt == 0) continue;
          const double cost = half_area(acc) * cnt + right_cost[b + 1];
          if (cost < best_cost) {
            best_cost = cost;
            best_axis = k;
            best_bin = b;
          }
        }
      }
      if (best_axis >= 0 && std::isfinite(best_cost)) {
        const double lo = cb.min[best_axis];
        const double scale = bins / extent[best_axis];
        auto* first = order_.data() + begin;
        auto* mid = std::partition(first, order_.data() + end, [&](std::uint32_t t) {
          return bin_of(centroids_[t][best_axis], lo, scale) <= best_bin;
        });
        const auto m = static_cast<std::uint32_t>(mid - order_.data());
        if (m > begin && m < end) return m;
      }
    }
    // Median split on the widest axis (coincident centroids, or too deep for SAH).
    const std::uint32_t m = begin + (end - begin) / 2;
    std::nth_element(order_.begin() + begin, order_.begin() + m, order_.begin() + end,
                     [&](std::uint32_t x, std::uint32_t y) { return centroids_[x][axis] < centroids_[y][axis]; });
    return m;
  }

  int bin_of(double c, double lo, double scale) const {
    const int b = static_cast<int>((c - lo) * scale);
    return std::clamp(b, 0, settings_.bins - 1);
  }

  const std::vector<BoundingBox>& boxes_;
  const std::vector<Vec3>& centroids_;
  const TriangleBvhSettings& settings_;
  std::vector<std::uint32_t>& order_;
};


/// Below this squared sine of the angle at corner a, a triangle's unit normal comes from nearly parallel edges; such
/// slivers (rare in real meshes) take closest_point_on_triangle's own path instead of the plane distance, as they
/// would in a brute-force search.
constexpr double kMinSine2 = 1e-6;

/// Squared distance from p to triangle t: closest_point_on_triangle's Voronoi-region walk (same regions, same
/// order), with the corner dot products derived from the two with ab and ac and the precomputed edge products
/// (d3 = d1 - ab², ...), and the face case as the distance to the plane, without a division. Thin triangles
/// (zero normal) go to closest_point_on_triangle. A template over the triangle type, which is private to TriangleBvh.
template <class Tri>
double leaf_distance2(const Vec3& p, const Tri& t) {
  const Vec3 ab = t.b - t.a;
  const Vec3 ac = t.c - t.a;
  const Vec3 ap = p - t.a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const double d3 = d1 - t.ab2;
  const double d4 = d2 - t.abac;
  if (d3 >= 0 && d4 <= d3) return (p - t.b).squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (ap - detail::safe_ratio(d1, d1 - d3) * ab).squaredNorm();
  const double d5 = d1 - t.abac;
  const double d6 = d2 - t.ac2;
  if (d6 >= 0 && d5 <= d6) return (p - t.c).squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (ap - detail::safe_ratio(d2, d2 - d6) * ac).squaredNorm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - t.b - detail::safe_ratio(d4 - d3, (d4 - d3) + (d5 - d6)) * (t.c - t.b)).squaredNorm();
  if (t.unit_normal.x() == 0 && t.unit_normal.y() == 0 && t.unit_normal.z() == 0)
    return closest_point_on_triangle(p, t.a, t.b, t.c).squared_distance;
  const double h = t.unit_normal.dot(ap);
  return h * h;
}

/// Writes child c of a 4-wide node: its box (rounded outwards, relative to `origin`) and reference. A template over
/// the node type, which is private to TriangleBvh.
template <class Node4>
void set_child(Node4& node, std::uint32_t c, const ChildRef& child, std::uint32_t ref, const Vec3& origin) {
  for (int k = 0; k < 3; ++k) {
    node.lo[k][c] = round_down(child.box.min[k] - origin[k]);
    node.hi[k][c] = round_up(child.box.max[k] - origin[k]);
  }
  node.ref[c] = ref;
  node.count[c] = static_cast<std::uint16_t>(child.count);
}

/// Collapses binary node `b` of `binary` and its subtree into 4-wide nodes appended to `out` (parents before their
/// children); returns its index.
template <class Node4>
std::uint32_t collapse(const std::vector<std::array<ChildRef, 2>>& binary, std::uint32_t b, const Vec3& origin,
                       std::vector<Node4>& out) {
  std::array<ChildRef, 4> kids{binary[b][0], binary[b][1]};
  std::uint32_t n = 2;
  while (n < 4) {
    int pick = -1;
    double area = -1;
    for (std::uint32_t i = 0; i < n; ++i) {
      if (kids[i].count == 0 && half_area(kids[i].box) > area) {
        area = half_area(kids[i].box);
        pick = static_cast<int>(i);
      }
    }
    if (pick < 0) break;
    const std::array<ChildRef, 2>& opened = binary[kids[pick].ref];
    kids[pick] = opened[0];
    kids[n++] = opened[1];
  }
  const auto index = static_cast<std::uint32_t>(out.size());
  out.emplace_back();
  Node4 node{};
  node.size = n;
  for (std::uint32_t c = 0; c < n; ++c)
    set_child(node, c, kids[c], kids[c].count > 0 ? kids[c].ref : collapse(binary, kids[c].ref, origin, out), origin);
  out[index] = node;
  return index;
}

/// Four floats in one vector register (GCC/Clang vector extension: SSE on x86-64, NEON on ARM, without intrinsics).
using Float4 = float __attribute__((vector_size(16)));

Float4 load4(const float (&v)[4]) {
  Float4 r;
  std::memcpy(&r, v, sizeof r);
  return r;
}

Float4 max4(Float4 a, Float4 b) { return a > b ? a : b; }

/// Squared distances from (qx, qy, qz) to four boxes given as lo[axis][box], hi[axis][box], saturated at kFloatMax.
Float4 box_distance2(const float (&lo)[3][4], const float (&hi)[3][4], float qx, float qy, float qz) {
  const Float4 zero{};
  const float q[3] = {qx, qy, qz};
  Float4 sum{};
  for (int k = 0; k < 3; ++k) {
    const Float4 d = max4(max4(load4(lo[k]) - q[k], q[k] - load4(hi[k])), zero);
    sum += d * d;
  }
  const Float4 cap = zero + kFloatMax;
  return sum < cap ? sum : cap;
}

/// The largest float box distance² a child may have and still hold a triangle within sqrt(best2) of the query.
/// A box distance computed in float differs from the exact one (of the double query to the double box) by at most
/// `slack` (rounding of the query to float; of the box and query offsets from the origin in double) plus a relative
/// 2^-22 of the float arithmetic; the bound adds both, and the factor 1 + 2e-6 also covers its own rounding to float
/// (2^-24), so pruning never loses a closer triangle. Infinite best2: everything is entered (kFloatMax also admits
/// distances that overflowed float).
float entry_bound(double best2, double slack) {
  if (!(best2 < std::numeric_limits<double>::infinity())) return kFloatMax;
  const double r = std::sqrt(best2) + slack;
  const double t = r * r * (1 + 2e-6);
  return t >= kFloatMax ? kFloatMax : static_cast<float>(t);
}

}  // namespace

TriangleBvh::TriangleBvh(const IndexedMesh& mesh, const TriangleBvhSettings& settings) {
  if (!mesh.is_triangle_mesh()) throw InvalidInput("TriangleBvh: the mesh has polygon faces; triangulate it first");
  if (settings.max_leaf_size < 1 || settings.max_leaf_size > 64)
    throw InvalidInput(fmt::format("TriangleBvh: max_leaf_size {} is outside [1, 64]", settings.max_leaf_size));
  if (settings.bins < 2 || settings.bins > 256)
    throw InvalidInput(fmt::format("TriangleBvh: bins {} is outside [2, 256]", settings.bins));
  const std::size_t tri_count = mesh.face_count();
  if (tri_count >= std::numeric_limits<std::uint32_t>::max())
    throw InvalidInput("TriangleBvh: too many triangles for 32-bit ids");

  std::vector<BoundingBox> boxes(tri_count);
  std::vector<Vec3> centroids(tri_count);
  for (std::size_t t = 0; t < tri_count; ++t) {
    for (Index v : mesh.triangle(t)) {
      if (v >= mesh.vertex_count())
        throw InvalidInput(fmt::format("TriangleBvh: triangle {} uses vertex {} of {}", t, v, mesh.vertex_count()));
      if (!mesh.positions[v].allFinite())
        throw InvalidInput(fmt::format("TriangleBvh: vertex {} has a non-finite position", v));
      boxes[t].add(mesh.positions[v]);
    }
    centroids[t] = (boxes[t].min + boxes[t].max) / 2;
    merge(bounds_, boxes[t]);
  }
  if (tri_count == 0) return;
  origin_ = (bounds_.min + bounds_.max) / 2;

  std::vector<std::uint32_t> order(tri_count);
  std::iota(order.begin(), order.end(), 0u);
  std::vector<std::array<ChildRef, 2>> binary;
  binary.reserve(2 * tri_count / static_cast<std::size_t>(settings.max_leaf_size) + 1);
  Builder builder(boxes, centroids, settings, order);
  const ChildRef root = builder.build(0, static_cast<std::uint32_t>(tri_count), 0, binary);
  if (root.count > 0) {  // a single leaf: the root holds it alone
    Node node{};
    node.size = 1;
    set_child(node, 0, root, root.ref, origin_);
    nodes_.push_back(node);
  } else {
    nodes_.reserve(binary.size());
    collapse(binary, root.ref, origin_, nodes_);
  }
  slack_scale_ = 0x1p-40 * (bounds_.min.cwiseAbs().sum() + bounds_.max.cwiseAbs().sum());

  triangles_.resize(tri_count);
  face_id_.resize(tri_count);
  slot_of_face_.resize(tri_count);
  for (std::size_t slot = 0; slot < tri_count; ++slot) {
    const auto [a, b, c] = mesh.triangle(order[slot]);
    const Vec3& pa = mesh.positions[a];
    const Vec3 ab = mesh.positions[b] - pa;
    const Vec3 ac = mesh.positions[c] - pa;
    const Vec3 n = ab.cross(ac);
    const bool wide = n.squaredNorm() > kMinSine2 * ab.squaredNorm() * ac.squaredNorm();
    triangles_[slot] = {pa,     mesh.positions[b], mesh.positions[c], wide ? Vec3(n.normalized()) : Vec3::Zero(),
                        ab.squaredNorm(), ab.dot(ac), ac.squaredNorm()};
    face_id_[slot] = order[slot];
    slot_of_face_[order[slot]] = static_cast<std::uint32_t>(slot);
  }
}

void TriangleBvh::test_leaf(const Vec3& p, std::uint32_t first, std::uint32_t count, double& best2,
                            std::uint32_t& best_slot) const {
  for (std::uint32_t s = first; s < first + count; ++s) {
    const double d2 = leaf_distance2(p, triangles_[s]);
    if (d2 < best2) {
      best2 = d2;
      best_slot = s;
    }
  }
}

ClosestPoint TriangleBvh::closest_point(const Vec3& p, double max_distance, Index hint_face) const {
  ClosestPoint out;
  if (nodes_.empty() || !(max_distance >= 0) || !p.allFinite()) return out;
  double best2 = max_distance * max_distance;
  std::uint32_t best_slot = std::numeric_limits<std::uint32_t>::max();
  if (hint_face < slot_of_face_.size()) test_leaf(p, slot_of_face_[hint_face], 1, best2, best_slot);

  const Vec3 q = p - origin_;
  const float qx = static_cast<float>(q.x());
  const float qy = static_cast<float>(q.y());
  const float qz = static_cast<float>(q.z());
  // Worst error of the float box distances (see entry_bound): 2^-23 of the query's float offset, and 2^-40 of the
  // coordinates' magnitude for the double offsets and the rounding of closest_point_on_triangle itself.
  const double slack = 0x1p-23 * (std::abs(static_cast<double>(qx)) + std::abs(static_cast<double>(qy)) +
                                   std::abs(static_cast<double>(qz))) +
                       0x1p-40 * p.cwiseAbs().sum() + slack_scale_;
  float bound = entry_bound(best2, slack);

  struct Entry {
    std::uint32_t node;
    float d2;
  };
  std::array<Entry, kStackSize> stack;
  int sp = 0;
  stack[sp++] = {0, 0.0f};
  while (sp > 0) {
    const Entry e = stack[--sp];
    if (!(e.d2 <= bound)) continue;
    const Node& n = nodes_[e.node];
    // Squared distance from the query to each child box, saturated at kFloatMax (a distance that overflowed float is
    // entered, not lost), four lanes at once.
    const Float4 d2 = box_distance2(n.lo, n.hi, qx, qy, qz);
    // Children within the bound, nearest first (insertion sort of at most four).
    std::uint32_t hit[4];
    std::uint32_t hits = 0;
    for (std::uint32_t c = 0; c < n.size; ++c) {
      if (!(d2[c] <= bound)) continue;
      std::uint32_t i = hits++;
      for (; i > 0 && d2[hit[i - 1]] > d2[c]; --i) hit[i] = hit[i - 1];
      hit[i] = c;
    }
    // Leaves first: they tighten the bound before any descent.
    for (std::uint32_t i = 0; i < hits; ++i) {
      const std::uint32_t c = hit[i];
      if (n.count[c] == 0 || !(d2[c] <= bound)) continue;
      const double before = best2;
      test_leaf(p, n.ref[c], n.count[c], best2, best_slot);
      if (best2 < before) bound = entry_bound(best2, slack);
    }
    // Inner children, farthest pushed first so the nearest is visited next.
    for (std::uint32_t i = hits; i-- > 0;) {
      const std::uint32_t c = hit[i];
      if (n.count[c] == 0 && d2[c] <= bound) stack[sp++] = {n.ref[c], d2[c]};
    }
  }

  if (best_slot == std::numeric_limits<std::uint32_t>::max()) return out;
  const Triangle& t = triangles_[best_slot];
  const TrianglePoint tp = closest_point_on_triangle(p, t.a, t.b, t.c);
  out.distance = std::sqrt(tp.squared_distance);
  out.face = face_id_[best_slot];
  out.point = tp.point;
  out.barycentric = tp.barycentric;
  return out;
}

}  // namespace meshlod
