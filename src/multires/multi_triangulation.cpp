#include "meshlod/multires/multi_triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/point_triangle_distance.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"

namespace meshlod {
namespace {

constexpr double kDegenerateDistance = 1e-300;  // keeps the view tolerance positive for an eye on a sphere

// Barycentric grid of n subdivisions, vertices included: (n + 1)(n + 2) / 2 points.
template <typename Emit>
void for_each_grid_point(const Vec3& a, const Vec3& b, const Vec3& c, int n, Emit emit) {
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; i + j <= n; ++j) {
      const double u = static_cast<double>(i) / n, v = static_cast<double>(j) / n;
      emit((1.0 - u - v) * a + u * b + v * c);
    }
  }
}

// A certified upper bound on max over q in triangle abc of d(q, input), by branch and bound on a 4-way subdivision.
// For a sub-triangle with corners p_i whose closest input points are c_i at distances d_i, every q in it has
//     d(q) <= max_i d_i + L / sqrt(3)       (d is 1-Lipschitz; every point lies within L / sqrt(3) of a corner,
//                                             L the longest edge)
//     d(q) <= min_i max_j |p_j - c_i|       (c_i lies on the input; a convex function peaks at a corner)
// A sub-triangle is split until its bound is within kSlack of the larger of `known` (an error already reached)
// and the largest distance seen, or kMaxDepth is reached; the bound returned is the largest of the leaves'.
class FloorBound {
 public:
  explicit FloorBound(const TriangleBvh& bvh) : bvh_(bvh) {}

  double operator()(const Vec3& a, const Vec3& b, const Vec3& c, double known) {
    stack_.clear();
    stack_.push_back({{a, b, c}, {}, {}, 0});
    for (int k = 0; k < 3; ++k) query(stack_.back(), k);
    double seen = 0.0, bound = 0.0;
    while (!stack_.empty()) {
      const Sub s = stack_.back();
      stack_.pop_back();
      seen = std::max({seen, s.d[0], s.d[1], s.d[2]});
      const double upper = upper_bound(s);
      if (s.depth == kMaxDepth || upper <= std::max(known, seen) * (1.0 + kSlack)) {
        bound = std::max(bound, upper);
        continue;
      }
      const Vec3 m01 = 0.5 * (s.p[0] + s.p[1]), m12 = 0.5 * (s.p[1] + s.p[2]), m20 = 0.5 * (s.p[2] + s.p[0]);
      Sub mid{{m01, m12, m20}, {}, {}, s.depth + 1};
      for (int k = 0; k < 3; ++k) query(mid, k);
      stack_.push_back({{s.p[0], m01, m20}, {s.c[0], mid.c[0], mid.c[2]}, {s.d[0], mid.d[0], mid.d[2]}, s.depth + 1});
      stack_.push_back({{m01, s.p[1], m12}, {mid.c[0], s.c[1], mid.c[1]}, {mid.d[0], s.d[1], mid.d[1]}, s.depth + 1});
      stack_.push_back({{m20, m12, s.p[2]}, {mid.c[2], mid.c[1], s.c[2]}, {mid.d[2], mid.d[1], s.d[2]}, s.depth + 1});
      stack_.push_back(mid);
    }
    return bound;
  }

 private:
  static constexpr double kSlack = 0.05;
  static constexpr int kMaxDepth = 6;
  struct Sub {
    std::array<Vec3, 3> p, c;
    std::array<double, 3> d;
    int depth;
  };

  void query(Sub& s, int k) {
    const ClosestPoint cp = bvh_.closest_point(s.p[k], std::numeric_limits<double>::infinity(), hint_);
    hint_ = cp.face;
    s.c[k] = cp.point;
    s.d[k] = cp.distance;
  }

  static double upper_bound(const Sub& s) {
    double longest = 0.0;
    for (int k = 0; k < 3; ++k) longest = std::max(longest, (s.p[k] - s.p[(k + 1) % 3]).norm());
    double through_corner = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      double far = 0.0;
      for (int j = 0; j < 3; ++j) far = std::max(far, (s.p[j] - s.c[i]).norm());
      through_corner = std::min(through_corner, far);
    }
    return std::min(std::max({s.d[0], s.d[1], s.d[2]}) + longest / std::numbers::sqrt3, through_corner);
  }

  const TriangleBvh& bvh_;
  Index hint_ = kInvalidIndex;
  std::vector<Sub> stack_;
};

// The smallest sphere of the two that encloses both, or the sphere through their far ends.
void enclose(Vec3& center, double& radius, const Vec3& other_center, double other_radius) {
  const double d = (other_center - center).norm();
  if (d + other_radius <= radius) return;
  if (d + radius <= other_radius) {
    center = other_center;
    radius = other_radius;
    return;
  }
  const double r = 0.5 * (d + radius + other_radius);
  center += (other_center - center) * ((r - radius) / d);
  radius = r * (1.0 + 1e-12);  // rounding must not let a child's sphere poke out
}

}  // namespace

void MultiTriangulation::derive_dag() {
  const ProgressiveMesh::Data& d = data_.splits;
  const std::size_t n = d.split_vertex.size();
  positions_ = d.base_positions;
  positions_.insert(positions_.end(), d.split_position.begin(), d.split_position.end());
  const std::size_t base_f = d.face_offset.front();
  std::vector<Index> current(d.face_offset.back(), kInvalidIndex);  // PM face slot → its current triangle
  triangle_.clear();
  triangle_.reserve(d.corners.size() / 3 + d.repoint_corner.size());
  for (std::size_t f = 0; f < base_f; ++f) {
    triangle_.push_back({d.corners[3 * f], d.corners[3 * f + 1], d.corners[3 * f + 2]});
    current[f] = static_cast<Index>(f);
  }
  remover_.assign(base_f, kInvalidIndex);
  top_offset_.assign(1, static_cast<Index>(base_f));
  for (std::size_t i = 0; i < n; ++i) {
    const Index v = static_cast<Index>(d.base_vertices + i);
    const Index top_begin = static_cast<Index>(triangle_.size());
    for (Index r = d.repoint_offset[i]; r < d.repoint_offset[i + 1]; ++r) {
      const Index corner = d.repoint_corner[r];
      const Index face = corner / 3;
      Index t = current[face];
      if (t < top_begin) {  // first corner of this face re-pointed by split i: the face leaves for the top
        remover_[t] = static_cast<Index>(i);
        triangle_.push_back(triangle_[t]);
        remover_.push_back(kInvalidIndex);
        t = static_cast<Index>(triangle_.size() - 1);
        current[face] = t;
      }
      triangle_[t][corner % 3] = v;
    }
    for (std::size_t f = d.face_offset[i]; f < d.face_offset[i + 1]; ++f) {
      triangle_.push_back({d.corners[3 * f], d.corners[3 * f + 1], d.corners[3 * f + 2]});
      remover_.push_back(kInvalidIndex);
      current[f] = static_cast<Index>(triangle_.size() - 1);
    }
    top_offset_.push_back(static_cast<Index>(triangle_.size()));
  }
  // Arcs: node u → w when w removes a triangle of u's top. Each list is sorted and without repeats.
  child_offset_.assign(n + 1, 0);
  child_.clear();
  std::vector<std::uint8_t> has_parent(n, 0);
  for (std::size_t u = 0; u < n; ++u) {
    const std::size_t first = child_.size();
    for (Index t = top_offset_[u]; t < top_offset_[u + 1]; ++t) {
      if (remover_[t] != kInvalidIndex) child_.push_back(remover_[t]);
    }
    std::sort(child_.begin() + static_cast<std::ptrdiff_t>(first), child_.end());
    child_.erase(std::unique(child_.begin() + static_cast<std::ptrdiff_t>(first), child_.end()), child_.end());
    for (std::size_t k = first; k < child_.size(); ++k) has_parent[child_[k]] = 1;
    child_offset_[u + 1] = static_cast<Index>(child_.size());
  }
  parent_offset_.assign(n + 1, 0);
  for (const Index w : child_) ++parent_offset_[w + 1];
  for (std::size_t w = 0; w < n; ++w) parent_offset_[w + 1] += parent_offset_[w];
  parent_.assign(child_.size(), kInvalidIndex);
  std::vector<Index> fill(parent_offset_.begin(), parent_offset_.end() - 1);
  for (std::size_t u = 0; u < n; ++u) {
    for (Index k = child_offset_[u]; k < child_offset_[u + 1]; ++k) parent_[fill[child_[k]]++] = static_cast<Index>(u);
  }
  roots_.clear();
  for (std::size_t w = 0; w < n; ++w) {
    if (!has_parent[w]) roots_.push_back(static_cast<Index>(w));
  }
  // Bounding spheres, finest first so that each encloses its children's. The top's corners include the floor's.
  center_.assign(n, Vec3::Zero());
  radius_.assign(n, 0.0);
  for (std::size_t w = n; w-- > 0;) {
    BoundingBox box;
    box.add(positions_[d.split_vertex[w]]);
    for (Index t = top_offset_[w]; t < top_offset_[w + 1]; ++t) {
      for (const Index c : triangle_[t]) box.add(positions_[c]);
    }
    Vec3 c = 0.5 * (box.min + box.max);
    double r = 0.0;
    for (Index t = top_offset_[w]; t < top_offset_[w + 1]; ++t) {
      for (const Index k : triangle_[t]) r = std::max(r, (positions_[k] - c).norm());
    }
    r = std::max(r, (positions_[d.split_vertex[w]] - c).norm());
    for (Index k = child_offset_[w]; k < child_offset_[w + 1]; ++k) enclose(c, r, center_[child_[k]], radius_[child_[k]]);
    center_[w] = c;
    radius_[w] = r;
  }
  stamp_.assign(n, 0);
  vertex_stamp_.assign(positions_.size(), 0);
  vertex_map_.assign(positions_.size(), kInvalidIndex);
  epoch_ = 0;
}

MultiTriangulation MultiTriangulation::build(const IndexedMesh& input, const MultiTriangulationSettings& settings) {
  if (settings.simplify.method != SimplifyMethod::halfedge) {
    throw InvalidInput("multi-triangulation: the recorded simplification must use half-edge collapses");
  }
  if (settings.samples_per_edge < 1 || settings.samples_per_edge > 16) {
    throw InvalidInput("multi-triangulation: samples_per_edge must be in [1, 16]");
  }
  IndexedMesh triangles = input;
  triangulate(triangles);
  ProgressiveMeshSettings pm_settings;
  pm_settings.simplify = settings.simplify;
  const ProgressiveMesh pm = ProgressiveMesh::build(triangles, pm_settings);

  MultiTriangulation mt;
  mt.data_.splits = pm.data();
  mt.data_.diagonal = triangles.bounding_box().diagonal();
  mt.vertex_origin_ = pm.vertex_origin();
  mt.derive_dag();
  const std::size_t n = pm.split_count();
  const std::vector<Vec3>& pos = mt.positions_;
  const auto corner = [&](Index t, int k) -> const Vec3& { return pos[mt.triangle_[t][static_cast<std::size_t>(k)]]; };

  // Floors as lists: the triangles each node removes.
  std::vector<Index> floor_offset(n + 1, 0), floor;
  for (const Index w : mt.remover_) {
    if (w != kInvalidIndex) ++floor_offset[w + 1];
  }
  for (std::size_t w = 0; w < n; ++w) floor_offset[w + 1] += floor_offset[w];
  floor.resize(floor_offset[n]);
  {
    std::vector<Index> fill(floor_offset.begin(), floor_offset.end() - 1);
    for (std::size_t t = 0; t < mt.remover_.size(); ++t) {
      if (mt.remover_[t] != kInvalidIndex) floor[fill[mt.remover_[t]]++] = static_cast<Index>(t);
    }
  }

  // Input samples, each owned by the full-resolution triangle it lies on. Every point of that triangle lies within
  // `reach` of one of its samples (longest edge / (grid · sqrt 3)), which the bound adds (d is 1-Lipschitz).
  const int grid = settings.samples_per_edge;
  std::vector<Vec3> samples;
  std::vector<double> reach;
  std::vector<std::vector<Index>> owned(mt.triangle_.size());
  for (std::size_t t = 0; t < mt.triangle_.size(); ++t) {
    if (mt.remover_[t] != kInvalidIndex) continue;
    const auto tt = static_cast<Index>(t);
    double longest = 0.0;
    for (int k = 0; k < 3; ++k) longest = std::max(longest, (corner(tt, k) - corner(tt, (k + 1) % 3)).norm());
    for_each_grid_point(corner(tt, 0), corner(tt, 1), corner(tt, 2), grid, [&](const Vec3& p) {
      owned[t].push_back(static_cast<Index>(samples.size()));
      samples.push_back(p);
      reach.push_back(longest / (grid * std::numbers::sqrt3));
    });
  }
  const TriangleBvh bvh(triangles);
  FloorBound floor_bound(bvh);
  std::vector<double>& error = mt.data_.node_error;
  error.assign(n, 0.0);
  std::vector<Index> moving;
  for (std::size_t w = n; w-- > 0;) {
    // Monotone towards the root: never below a child's (children have larger indices, done already).
    double e = 0.0;
    for (Index k = mt.child_offset_[w]; k < mt.child_offset_[w + 1]; ++k) e = std::max(e, error[mt.child_[k]]);
    // Input → floor: the top's samples pass to their nearest floor triangle (the two fragments cover one area).
    moving.clear();
    for (Index t = mt.top_offset_[w]; t < mt.top_offset_[w + 1]; ++t) {
      moving.insert(moving.end(), owned[t].begin(), owned[t].end());
      std::vector<Index>().swap(owned[t]);
    }
    if (floor_offset[w] < floor_offset[w + 1]) {
      for (const Index s : moving) {
        double best = std::numeric_limits<double>::infinity();
        Index best_t = floor[floor_offset[w]];
        for (Index k = floor_offset[w]; k < floor_offset[w + 1]; ++k) {
          const Index t = floor[k];
          const double dist = point_triangle_distance(samples[s], corner(t, 0), corner(t, 1), corner(t, 2));
          if (dist < best) {
            best = dist;
            best_t = t;
          }
        }
        owned[best_t].push_back(s);
        e = std::max(e, best + reach[s]);
      }
    }
    // Floor → input.
    for (Index k = floor_offset[w]; k < floor_offset[w + 1]; ++k) {
      const Index t = floor[k];
      e = std::max(e, floor_bound(corner(t, 0), corner(t, 1), corner(t, 2), e));
    }
    error[w] = e;
  }
  ProgressiveMesh::Data& splits = mt.data_.splits;
  splits.level_error.assign(n + 1, 0.0);
  for (std::size_t k = n; k-- > 0;) splits.level_error[k] = std::max(splits.level_error[k + 1], error[k]);
  return mt;
}

MultiTriangulation MultiTriangulation::from_data(MultiTriangulationData data) {
  const auto fail = [](const std::string& what) { throw InvalidInput("multi-triangulation data: " + what); };
  const std::size_t n = data.splits.split_vertex.size();
  if (!data.splits.kept_fine.empty() || !data.splits.kept_coarse.empty()) fail("kept vertices must not move");
  if (data.node_error.size() != n) fail("one error per node expected");
  if (!std::isfinite(data.diagonal) || data.diagonal < 0.0) fail("the diagonal must be finite and non-negative");
  for (const double e : data.node_error) {
    if (!std::isfinite(e) || e < 0.0) fail("node errors must be finite and non-negative");
  }
  data.splits.level_error.assign(n + 1, 0.0);
  for (std::size_t k = n; k-- > 0;) {
    data.splits.level_error[k] = std::max(data.splits.level_error[k + 1], data.node_error[k]);
  }
  (void)ProgressiveMesh::from_data(data.splits);  // validates every index and offset, throws InvalidInput
  MultiTriangulation mt;
  mt.data_ = std::move(data);
  mt.derive_dag();
  for (std::size_t u = 0; u < n; ++u) {
    for (Index k = mt.child_offset_[u]; k < mt.child_offset_[u + 1]; ++k) {
      if (mt.data_.node_error[mt.child_[k]] > mt.data_.node_error[u]) fail("an error grows along an arc");
    }
  }
  return mt;
}

template <typename Needs>
MtCut MultiTriangulation::extract_where(const Needs& needs) const {
  if (++epoch_ == 0) {  // wrapped: old stamps could alias the new epoch
    std::fill(stamp_.begin(), stamp_.end(), 0);
    std::fill(vertex_stamp_.begin(), vertex_stamp_.end(), 0);
    epoch_ = 1;
  }
  const std::uint32_t epoch = epoch_;
  std::vector<Index> applied, candidates, chain;
  const auto is_applied = [&](Index w) { return stamp_[w] == epoch; };
  // Applies w after every parent not yet applied, so that the applied set stays closed under parents whatever
  // the predicate (rounding could make a monotone one not quite monotone).
  const auto apply = [&](Index w) {
    chain.assign(1, w);
    while (!chain.empty()) {
      const Index x = chain.back();
      if (is_applied(x)) {
        chain.pop_back();
        continue;
      }
      bool ready = true;
      for (Index k = parent_offset_[x]; k < parent_offset_[x + 1] && ready; ++k) {
        if (!is_applied(parent_[k])) {
          chain.push_back(parent_[k]);
          ready = false;
        }
      }
      if (!ready) continue;
      chain.pop_back();
      stamp_[x] = epoch;
      applied.push_back(x);
      for (Index k = child_offset_[x]; k < child_offset_[x + 1]; ++k) {
        if (!is_applied(child_[k]) && needs(child_[k])) candidates.push_back(child_[k]);
      }
    }
  };
  for (const Index r : roots_) {
    if (needs(r)) candidates.push_back(r);
  }
  while (!candidates.empty()) {
    const Index w = candidates.back();
    candidates.pop_back();
    if (!is_applied(w)) apply(w);
  }

  MtCut cut;
  cut.nodes_applied = applied.size();
  double bound = 0.0;
  const auto keep = [&](Index t) {
    const Index remover = remover_[t];
    if (remover != kInvalidIndex && is_applied(remover)) return;
    if (remover != kInvalidIndex) bound = std::max(bound, data_.node_error[remover]);
    for (const Index v : triangle_[t]) {
      if (vertex_stamp_[v] != epoch) {
        vertex_stamp_[v] = epoch;
        vertex_map_[v] = static_cast<Index>(cut.vertex_id.size());
        cut.vertex_id.push_back(v);
        cut.mesh.positions.push_back(positions_[v]);
      }
      cut.mesh.indices.push_back(vertex_map_[v]);
    }
  };
  // Sized up front: the cut has at most the base's triangles and the applied tops, and one vertex per split.
  std::size_t triangles = top_offset_[0];
  for (const Index w : applied) triangles += top_offset_[w + 1] - top_offset_[w];
  cut.mesh.indices.reserve(3 * triangles);
  cut.mesh.positions.reserve(data_.splits.base_vertices + applied.size());
  cut.vertex_id.reserve(data_.splits.base_vertices + applied.size());
  for (Index t = 0; t < top_offset_[0]; ++t) keep(t);
  for (const Index w : applied) {
    for (Index t = top_offset_[w]; t < top_offset_[w + 1]; ++t) keep(t);
  }
  cut.error_bound_absolute = bound;
  cut.error_bound = data_.diagonal > 0.0 ? bound / data_.diagonal : 0.0;
  return cut;
}

MtCut MultiTriangulation::extract(double error) const {
  const double bound = error * data_.diagonal;
  return extract_where([&](Index w) { return error < 0.0 || data_.node_error[w] > bound; });
}

MtCut MultiTriangulation::extract(const MtView& view) const {
  const Vec3 direction = view.target - view.eye;
  if (!(direction.norm() > 0.0) || !direction.allFinite() || !view.eye.allFinite()) {
    throw InvalidInput("view-dependent extraction: the eye and the target must be distinct finite points");
  }
  if (!(view.fov_degrees > 0.0 && view.fov_degrees < 180.0) || view.viewport_width <= 0 || view.viewport_height <= 0 ||
      !(view.pixel_error > 0.0) || !std::isfinite(view.pixel_error)) {
    throw InvalidInput("view-dependent extraction: fov in (0, 180), a positive viewport and pixel error are needed");
  }
  const Vec3 axis = direction.normalized();
  const double tan_half = std::tan(0.5 * view.fov_degrees * std::numbers::pi / 180.0);
  const double aspect = static_cast<double>(view.viewport_width) / view.viewport_height;
  const double cone = std::atan(tan_half * std::sqrt(1.0 + aspect * aspect));  // half-angle enclosing the frustum
  // An error e at distance d spans e · H / (2 d tan(fov / 2)) pixels.
  const double pixels_per_unit_at_1 = view.viewport_height / (2.0 * tan_half);
  return extract_where([&](Index w) {
    const Vec3 to_center = center_[w] - view.eye;
    const double dist = to_center.norm();
    const double r = radius_[w];
    if (dist > r) {
      const double angle = std::acos(std::clamp(to_center.dot(axis) / dist, -1.0, 1.0));
      if (angle - std::asin(std::min(1.0, r / dist)) > cone) return false;  // the sphere's visual cone misses
    }
    const double nearest = std::max(dist - r, kDegenerateDistance);
    return data_.node_error[w] * pixels_per_unit_at_1 / nearest > view.pixel_error;
  });
}

}  // namespace meshlod
