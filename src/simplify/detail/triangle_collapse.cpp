#include "simplify/detail/triangle_collapse.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <vector>

#include "meshlod/simplify/quadric.hpp"
#include "simplify/detail/mutable_triangles.hpp"
#include "simplify/detail/progress_meter.hpp"

/* Collapse of triangle t = (a, b, c) into a at p, interior case:

          z ------- y                 z ------- y
         / \  f_ca / \               / \       / \       t and its three neighbours f_ab, f_bc, f_ca die;
        /   \     /   \             /   \     /   \      every other face of b or c now uses a, moved to p;
       w --- a -- c -- v    ==>    w ----  p  ---- v     V − 2, E − 6, F − 4: the Euler characteristic stays
        \   / \ t/ \  /             \   /     \   /
         \ / f_ab \ / f_bc           \ /       \ /
          u ----- b ---- x            u ------- x
*/
namespace meshlod::detail {
namespace {

constexpr Index kVirtual = kInvalidIndex;  // the vertex joined to every boundary edge in the link test

struct Entry {
  double priority;
  Index face;
  std::uint32_t version;
  bool operator>(const Entry& o) const { return priority > o.priority || (priority == o.priority && face > o.face); }
};

// A collapse that passed every check.
struct Plan {
  Index kept = kInvalidIndex;
  std::array<Index, 2> removed{};
  Vec3 position;
  double cost = 0;                 // mean squared quadric distance, length²
  std::vector<Index> dead;         // faces with two or three corners in the triangle
  std::vector<Index> moved;        // faces with one corner in the triangle
};

class TriangleCollapse {
 public:
  TriangleCollapse(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                   SimplifyObserver* observer, SimplifyResult& result)
      : mesh_(mesh, settings.locked_vertices, settings.preserve_boundary),
        settings_(settings),
        stop_(stop),
        observer_(observer),
        result_(result) {}

  void run();

 private:
  void update_curvature(Index v);
  void push(Index f);
  [[nodiscard]] bool place(const Index* t, Plan& plan, RejectReason& why);
  [[nodiscard]] bool check_link(Index face, const Index* t, Plan& plan);
  [[nodiscard]] bool check_faces(const Index* t, const Plan& plan, RejectReason& why) const;
  void apply(const Plan& plan);
  void refuse(RejectReason why) { ++result_.rejected[static_cast<std::size_t>(why)]; }

  MutableTriangles mesh_;
  const SimplifySettings& settings_;
  const StopRule& stop_;
  SimplifyObserver* observer_;
  SimplifyResult& result_;
  std::vector<Quadric> quadric_;
  std::vector<double> curvature_;  // mean curvature estimate, 1 / length
  std::vector<std::uint32_t> version_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue_;
  Ring ring_;
  std::vector<Index> local_;
  std::vector<std::pair<Index, Index>> link_;
};

// κ(v) = (¼ Σ |θ_e| · |e| over v's interior edges) / (⅓ of v's face area): the integrated absolute mean curvature
// spread over v's share of the surface (Hamann weighs triangles by curvature so that flat parts go first).
void TriangleCollapse::update_curvature(Index v) {
  curvature_[v] = 0;
  if (!mesh_.ring(v, ring_)) return;
  const std::size_t k = ring_.faces.size();
  double area = 0, integral = 0;
  Vec3 previous = mesh_.face_normal(ring_.faces[k - 1]).normalized();
  for (std::size_t j = 0; j < k; ++j) {
    const Vec3 n = mesh_.face_normal(ring_.faces[j]);
    area += 0.5 * n.norm();
    const Vec3 u = n.normalized();
    if (j > 0 || !ring_.is_open) {
      const double angle = std::acos(std::clamp(previous.dot(u), -1.0, 1.0));
      integral += 0.25 * angle * (mesh_.position(ring_.vertices[j]) - mesh_.position(v)).norm();
    }
    previous = u;
  }
  if (area > 0 && std::isfinite(integral)) curvature_[v] = integral / (area / 3.0);
}

void TriangleCollapse::push(Index f) {
  const Index* t = mesh_.corners(f);
  const double area = 0.5 * mesh_.face_normal(f).norm();
  const double kappa = (curvature_[t[0]] + curvature_[t[1]] + curvature_[t[2]]) / 3.0;
  // Plus the RMS quadric distance at the unconstrained optimum: the curvature estimate alone does not see how far
  // the point would leave a crease (fandisk at 10 %: Hausdorff 4.1e-2 without this term).
  const Quadric q = quadric_[t[0]] + quadric_[t[1]] + quadric_[t[2]];
  Vec3 p = (mesh_.position(t[0]) + mesh_.position(t[1]) + mesh_.position(t[2])) / 3.0;
  if (!q.minimizer(p)) p = (mesh_.position(t[0]) + mesh_.position(t[1]) + mesh_.position(t[2])) / 3.0;
  queue_.push({area * (kappa + 1.0 / stop_.diagonal) + std::sqrt(q.mean_squared_distance(p)), f, ++version_[f]});
}

// Placement by vertex kind (locked and boundary corners pin the point; see the header).
bool TriangleCollapse::place(const Index* t, Plan& plan, RejectReason& why) {
  Index fixed = kInvalidIndex, boundary[3];
  int fixed_count = 0, boundary_count = 0;
  for (int k = 0; k < 3; ++k) {
    const std::uint8_t kind = mesh_.kind(t[k]);
    if (kind & MutableTriangles::kComplex) {
      why = RejectReason::locked;
      return false;
    }
    if (kind & MutableTriangles::kLocked) fixed = t[k], ++fixed_count;
    if (!mesh_.ring(t[k], ring_)) {
      why = RejectReason::link_condition;
      return false;
    }
    if (ring_.is_open) boundary[boundary_count++] = t[k];
  }
  const Quadric q = quadric_[t[0]] + quadric_[t[1]] + quadric_[t[2]];
  const auto nearest = [&](std::initializer_list<Index> among) {
    Index best = kInvalidIndex;
    double best_d = 0;
    for (const Index v : among) {
      const double d = (mesh_.position(v) - plan.position).squaredNorm();
      if (best == kInvalidIndex || d < best_d || (d == best_d && v < best)) best = v, best_d = d;
    }
    return best;
  };
  if (fixed_count >= 2) {
    why = settings_.preserve_boundary ? RejectReason::boundary : RejectReason::locked;
    return false;
  }
  if (fixed_count == 1) {
    // A locked interior corner cannot take a boundary corner in: the border would move.
    for (int i = 0; i < boundary_count; ++i) {
      if (boundary[i] != fixed) {
        why = RejectReason::boundary;
        return false;
      }
    }
    plan.kept = fixed;
    plan.position = mesh_.position(fixed);
  } else if (boundary_count == 1) {
    plan.kept = boundary[0];
    plan.position = mesh_.position(boundary[0]);
  } else if (boundary_count == 2) {
    // Only along a boundary edge: two boundary corners joined by an interior edge would pinch the border.
    if (!mesh_.is_boundary_halfedge(boundary[0], boundary[1]) &&
        !mesh_.is_boundary_halfedge(boundary[1], boundary[0])) {
      why = RejectReason::link_condition;
      return false;
    }
    plan.position = q.segment_minimizer(mesh_.position(boundary[0]), mesh_.position(boundary[1]));
    plan.kept = nearest({boundary[0], boundary[1]});
  } else if (boundary_count == 3) {
    why = RejectReason::link_condition;
    return false;
  } else {
    if (!q.minimizer(plan.position)) {
      const Vec3 candidates[4] = {mesh_.position(t[0]), mesh_.position(t[1]), mesh_.position(t[2]),
                                  (mesh_.position(t[0]) + mesh_.position(t[1]) + mesh_.position(t[2])) / 3.0};
      plan.position = candidates[0];
      for (const Vec3& c : candidates) {
        if (q.evaluate(c) < q.evaluate(plan.position)) plan.position = c;
      }
    }
    plan.kept = nearest({t[0], t[1], t[2]});
  }
  int r = 0;
  for (int k = 0; k < 3; ++k) {
    if (t[k] != plan.kept) plan.removed[r++] = t[k];
  }
  plan.cost = q.mean_squared_distance(plan.position);
  return true;
}

// The merged vertex's link must be one simple cycle of at least three vertices, with every boundary edge closed
// by a virtual face to kVirtual: then the merge replaces a disk by a disk (or a half-disk by a half-disk), and no
// edge, face or boundary loop is identified with another. This is the link condition of Dey et al. for the
// contraction of a whole triangle.
bool TriangleCollapse::check_link(Index face, const Index* t, Plan& plan) {
  const auto in_triangle = [t](Index v) { return v == t[0] || v == t[1] || v == t[2]; };
  local_.clear();
  for (int k = 0; k < 3; ++k) {
    const auto fs = mesh_.faces_of(t[k]);
    local_.insert(local_.end(), fs.begin(), fs.end());
  }
  std::sort(local_.begin(), local_.end());
  local_.erase(std::unique(local_.begin(), local_.end()), local_.end());
  plan.dead.clear();
  plan.moved.clear();
  link_.clear();
  const auto add = [&](const std::array<Index, 3>& c) {  // a real or virtual face around the triangle
    int inside = 0, corner = 0;
    for (int k = 0; k < 3; ++k) {
      if (c[k] != kVirtual && in_triangle(c[k])) ++inside, corner = k;
    }
    if (inside == 1) link_.emplace_back(c[(corner + 1) % 3], c[(corner + 2) % 3]);
    return inside;
  };
  for (const Index f : local_) {
    const Index* c = mesh_.corners(f);
    const int inside = add({c[0], c[1], c[2]});
    if (inside == 3 && f != face) return false;  // a second face on the same three vertices
    (inside == 1 ? plan.moved : plan.dead).push_back(f);
  }
  for (int k = 0; k < 3; ++k) {
    if (!mesh_.ring(t[k], ring_) || !ring_.is_open) continue;
    add({ring_.vertices.front(), t[k], kVirtual});
    add({t[k], ring_.vertices.back(), kVirtual});
  }
  if (link_.size() < 3) return false;
  std::sort(link_.begin(), link_.end());
  for (std::size_t i = 0; i + 1 < link_.size(); ++i) {
    if (link_[i].first == link_[i + 1].first) return false;  // a link vertex left twice: not a simple cycle
  }
  // Walk the cycle from the first edge; it must use every edge once.
  Index at = link_.front().second;
  std::size_t steps = 1;
  while (at != link_.front().first) {
    const auto it = std::lower_bound(link_.begin(), link_.end(), std::pair<Index, Index>{at, 0});
    if (it == link_.end() || it->first != at || ++steps > link_.size()) return false;
    at = it->second;
  }
  return steps == link_.size();
}

bool TriangleCollapse::check_faces(const Index* t, const Plan& plan, RejectReason& why) const {
  for (const Index f : plan.moved) {
    const Index* c = mesh_.corners(f);
    const int k = (c[0] == t[0] || c[0] == t[1] || c[0] == t[2]) ? 0
                  : (c[1] == t[0] || c[1] == t[1] || c[1] == t[2]) ? 1
                                                                    : 2;
    std::array<Index, 3> corners{c[0], c[1], c[2]};
    std::array<Vec3, 3> p{mesh_.position(c[0]), mesh_.position(c[1]), mesh_.position(c[2])};
    const Vec3 n_old = (p[1] - p[0]).cross(p[2] - p[0]);
    const double q_old = triangle_quality(p[0], p[1], p[2]);
    corners[k] = plan.kept;
    p[k] = plan.position;
    if ((p[1] - p[0]).cross(p[2] - p[0]).dot(n_old) <= 0) {
      why = RejectReason::flip;
      return false;
    }
    if (!acceptable_triangle(mesh_, corners[0], corners[1], corners[2], p[0], p[1], p[2], q_old,
                             settings_.min_triangle_quality, why)) {
      return false;
    }
  }
  return true;
}

void TriangleCollapse::apply(const Plan& plan) {
  const Index a = plan.kept;
  if (observer_) {
    // As two edge collapses, removed[0] → a then removed[1] → a: the first takes the faces on edge a–removed[0].
    std::vector<Index> first, second;
    for (const Index f : plan.dead) {
      const Index* c = mesh_.corners(f);
      const auto holds = [c](Index v) { return c[0] == v || c[1] == v || c[2] == v; };
      (holds(a) && holds(plan.removed[0]) ? first : second).push_back(f);
    }
    CollapseRecord record;
    record.kept = a;
    record.removed = plan.removed[0];
    record.kept_position_before = mesh_.position(a);
    record.removed_position = mesh_.position(plan.removed[0]);
    record.new_position = plan.position;
    record.error = std::sqrt(plan.cost) / stop_.diagonal;
    record.removed_faces = first;
    observer_->on_collapse(record);
    record.removed = plan.removed[1];
    record.kept_position_before = plan.position;
    record.removed_position = mesh_.position(plan.removed[1]);
    record.removed_faces = second;
    observer_->on_collapse(record);
  }
  for (const Index f : plan.dead) mesh_.kill_face(f);
  for (const Index f : plan.moved) {
    std::array<Index, 3> c{mesh_.corners(f)[0], mesh_.corners(f)[1], mesh_.corners(f)[2]};
    for (Index& v : c) {
      if (v == plan.removed[0] || v == plan.removed[1]) v = a;
    }
    mesh_.set_face(f, c[0], c[1], c[2]);
  }
  mesh_.set_position(a, plan.position);
  quadric_[a] += quadric_[plan.removed[0]];
  quadric_[a] += quadric_[plan.removed[1]];
}

void TriangleCollapse::run() {
  // Garland–Heckbert quadrics with the collapse engine's boundary planes, so both methods weigh borders alike.
  quadric_ = vertex_quadrics(mesh_, settings_.boundary_weight);
  const std::size_t nv = mesh_.vertex_count(), nf = mesh_.face_slots();
  curvature_.assign(nv, 0.0);
  for (Index v = 0; v < nv; ++v) update_curvature(v);
  version_.assign(nf, 0);
  for (Index f = 0; f < nf; ++f) {
    if (mesh_.is_alive(f)) push(f);
  }

  const std::size_t target = stop_.target_faces;
  ProgressMeter progress(settings_.progress, mesh_.face_count(), target);
  const double max_cost = stop_.max_error_absolute * stop_.max_error_absolute;
  double max_applied = 0;
  bool over_bound = false;
  StopReason reason = StopReason::no_legal_collapse;
  Plan plan;
  std::vector<Index> touched;
  while (!queue_.empty()) {
    if (mesh_.face_count() <= target) {
      reason = stop_.target_reason;
      break;
    }
    const Entry top = queue_.top();
    queue_.pop();
    if (!mesh_.is_alive(top.face) || top.version != version_[top.face]) continue;
    const Index f = top.face;
    const std::array<Index, 3> t{mesh_.corners(f)[0], mesh_.corners(f)[1], mesh_.corners(f)[2]};
    RejectReason why;
    if (!place(t.data(), plan, why)) {
      refuse(why);
      continue;
    }
    if (plan.cost > max_cost) {
      over_bound = true;  // may become cheaper once its neighbourhood changes
      continue;
    }
    if (!check_link(f, t.data(), plan)) {
      refuse(RejectReason::link_condition);
      continue;
    }
    if (mesh_.face_count() - plan.dead.size() < target) {
      reason = stop_.target_reason;  // would overshoot a target fewer faces away
      break;
    }
    if (!check_faces(t.data(), plan, why)) {
      refuse(why);
      continue;
    }
    if (observer_ && (!observer_->allow_collapse(plan.kept, plan.removed[0], plan.position) ||
                      !observer_->allow_collapse(plan.kept, plan.removed[1], plan.position))) {
      refuse(RejectReason::observer);
      continue;
    }
    apply(plan);
    result_.collapses += 2;
    max_applied = std::max(max_applied, plan.cost);

    // The kept vertex moved and every face around it changed: curvature changes at it and its ring, and the
    // priority of every face touching those.
    touched.clear();
    for (const Index g : mesh_.faces_of(plan.kept)) {
      const Index* c = mesh_.corners(g);
      touched.insert(touched.end(), c, c + 3);
    }
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    for (const Index v : touched) update_curvature(v);
    local_.clear();
    for (const Index v : touched) {
      const auto fs = mesh_.faces_of(v);
      local_.insert(local_.end(), fs.begin(), fs.end());
    }
    std::sort(local_.begin(), local_.end());
    local_.erase(std::unique(local_.begin(), local_.end()), local_.end());
    for (const Index g : local_) push(g);

    if (!progress.update(mesh_.face_count())) {
      reason = StopReason::cancelled;
      break;
    }
  }
  if (queue_.empty() && over_bound) reason = StopReason::max_error;
  report_stop(stop_, mesh_.face_count(), reason, std::sqrt(max_applied), result_);
}

}  // namespace

void collapse_triangles(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                        SimplifyObserver* observer, SimplifyResult& result) {
  TriangleCollapse collapse(mesh, settings, stop, observer, result);
  collapse.run();
}

}  // namespace meshlod::detail
