// Binned SAH build and branch-and-bound closest-point query. See the header for the algorithm and the layout.
#include "meshlod/metrics/triangle_bvh.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/point_triangle_distance.hpp"

namespace meshlod {
namespace {

constexpr int kMaxSahDepth = 48;  // below this depth, median splits: bounds the tree depth to 48 + 32 levels
constexpr int kStackSize = 128;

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
  std::vector<std::array<ChildRef, 2>> tmp;
  tmp.reserve(2 * tri_count / static_cast<std::size_t>(settings.max_leaf_size) + 1);
  Builder builder(boxes, centroids, settings, order);
  const ChildRef root = builder.build(0, static_cast<std::uint32_t>(tri_count), 0, tmp);
  if (root.count > 0) tmp.push_back({root, ChildRef{}});  // a single leaf: the root node holds it and an empty child

  nodes_.resize(tmp.size());
  for (std::size_t i = 0; i < tmp.size(); ++i) {
    Node& node = nodes_[i];
    for (int c = 0; c < 2; ++c) {
      const ChildRef& child = tmp[i][c];
      for (int k = 0; k < 3; ++k) {
        if (child.box.is_empty()) {
          node.lo[c][k] = std::numeric_limits<float>::infinity();
          node.hi[c][k] = -std::numeric_limits<float>::infinity();
        } else {
          node.lo[c][k] = round_down(child.box.min[k] - origin_[k]);
          node.hi[c][k] = round_up(child.box.max[k] - origin_[k]);
        }
      }
      node.ref[c] = child.ref;
      node.count[c] = child.count;
    }
  }

  triangles_.resize(tri_count);
  face_id_.resize(tri_count);
  slot_of_face_.resize(tri_count);
  for (std::size_t slot = 0; slot < tri_count; ++slot) {
    const auto [a, b, c] = mesh.triangle(order[slot]);
    triangles_[slot] = {mesh.positions[a], mesh.positions[b], mesh.positions[c]};
    face_id_[slot] = order[slot];
    slot_of_face_[order[slot]] = static_cast<std::uint32_t>(slot);
  }
}

void TriangleBvh::test_leaf(const Vec3& p, std::uint32_t first, std::uint32_t count, double& best2,
                            std::uint32_t& best_slot) const {
  for (std::uint32_t s = first; s < first + count; ++s) {
    const Triangle& t = triangles_[s];
    const double d2 = closest_point_on_triangle(p, t.a, t.b, t.c).squared_distance;
    if (d2 < best2) {
      best2 = d2;
      best_slot = s;
    }
  }
}

ClosestPoint TriangleBvh::closest_point(const Vec3& p, double max_distance, Index hint_face) const {
  ClosestPoint out;
  if (nodes_.empty() || !(max_distance >= 0)) return out;
  double best2 = max_distance * max_distance;
  std::uint32_t best_slot = std::numeric_limits<std::uint32_t>::max();
  if (hint_face < slot_of_face_.size()) test_leaf(p, slot_of_face_[hint_face], 1, best2, best_slot);

  const double qx = p.x() - origin_.x();
  const double qy = p.y() - origin_.y();
  const double qz = p.z() - origin_.z();
  // Squared distance from q to child c's box; infinite for an absent child's inverted box.
  auto box_d2 = [&](const Node& n, int c) {
    const double dx = std::max({static_cast<double>(n.lo[c][0]) - qx, qx - static_cast<double>(n.hi[c][0]), 0.0});
    const double dy = std::max({static_cast<double>(n.lo[c][1]) - qy, qy - static_cast<double>(n.hi[c][1]), 0.0});
    const double dz = std::max({static_cast<double>(n.lo[c][2]) - qz, qz - static_cast<double>(n.hi[c][2]), 0.0});
    return dx * dx + dy * dy + dz * dz;
  };

  struct Entry {
    std::uint32_t node;
    double d2;
  };
  std::array<Entry, kStackSize> stack;
  int sp = 0;
  std::uint32_t ni = 0;
  for (;;) {
    const Node& n = nodes_[ni];
    double d[2] = {box_d2(n, 0), box_d2(n, 1)};
    const int near = d[1] < d[0] ? 1 : 0;
    const int far = 1 - near;
    // Leaves first, nearest first: they tighten best2 before any descent.
    if (n.count[near] > 0 && d[near] < best2) test_leaf(p, n.ref[near], n.count[near], best2, best_slot);
    if (n.count[far] > 0 && d[far] < best2) test_leaf(p, n.ref[far], n.count[far], best2, best_slot);
    const bool go_near = n.count[near] == 0 && d[near] < best2;
    const bool go_far = n.count[far] == 0 && d[far] < best2;
    if (go_near) {
      if (go_far) stack[sp++] = {n.ref[far], d[far]};
      ni = n.ref[near];
      continue;
    }
    if (go_far) {
      ni = n.ref[far];
      continue;
    }
    bool found = false;
    while (sp > 0) {
      const Entry e = stack[--sp];
      if (e.d2 < best2) {
        ni = e.node;
        found = true;
        break;
      }
    }
    if (!found) break;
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
