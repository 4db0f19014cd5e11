#include "simplify/detail/pair_contraction.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <queue>
#include <tuple>
#include <utility>
#include <vector>

#include "meshlod/simplify/quadric.hpp"
#include "simplify/detail/mutable_triangles.hpp"
#include "simplify/detail/progress_meter.hpp"

namespace meshlod::detail {
namespace {

// QSlim's fold test: a changed face must keep dot(n_new, n_old) > kTurnMargin · |n_new| · |n_old| (just under
// 90°), the margin the other methods keep against the input normals.
constexpr double kTurnMargin = 1e-3;

using VertexPair = std::pair<Index, Index>;

struct Entry {
  double cost;
  Index a, b;  // a < b
  std::uint32_t version_a, version_b;
  bool operator>(const Entry& o) const { return std::tie(cost, a, b) > std::tie(o.cost, o.a, o.b); }
};

// A contraction that passed every check.
struct Plan {
  Index kept = kInvalidIndex, removed = kInvalidIndex;
  Vec3 position;
  double cost = 0;               // mean squared quadric distance, length²
  std::vector<Index> dead;       // faces holding both vertices, and faces that become duplicates
  std::vector<Index> moved;      // faces of `removed` that take `kept`
};

// Pairs (u < v) of vertices with faces closer than `t`: the vertices sorted by their cell in a grid of cell size t,
// each compared with the vertices of the 27 cells around its own. Deterministic (no hashing).
std::vector<VertexPair> close_pairs(const MutableTriangles& mesh, double t) {
  struct Cell {
    std::array<std::int64_t, 3> key;
    Index v;
  };
  std::vector<Cell> cells;
  Vec3 low = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (Index v = 0; v < mesh.vertex_count(); ++v) {
    if (!mesh.faces_of(v).empty()) low = low.cwiseMin(mesh.position(v));
  }
  constexpr double kMaxCell = 0x1p40;  // far beyond any grid that fits in memory; keeps the cast defined
  for (Index v = 0; v < mesh.vertex_count(); ++v) {
    if (mesh.faces_of(v).empty()) continue;
    const Vec3 c = (mesh.position(v) - low) / t;
    cells.push_back({{static_cast<std::int64_t>(std::min(c.x(), kMaxCell)),
                      static_cast<std::int64_t>(std::min(c.y(), kMaxCell)),
                      static_cast<std::int64_t>(std::min(c.z(), kMaxCell))},
                     v});
  }
  const auto by_cell = [](const Cell& x, const Cell& y) { return std::tie(x.key, x.v) < std::tie(y.key, y.v); };
  std::sort(cells.begin(), cells.end(), by_cell);
  std::vector<VertexPair> pairs;
  const double t2 = t * t;
  for (const Cell& c : cells) {
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const Cell probe{{c.key[0] + dx, c.key[1] + dy, c.key[2] + dz}, 0};
          for (auto it = std::lower_bound(cells.begin(), cells.end(), probe, by_cell);
               it != cells.end() && it->key == probe.key; ++it) {
            if (it->v > c.v && (mesh.position(it->v) - mesh.position(c.v)).squaredNorm() < t2) {
              pairs.emplace_back(c.v, it->v);
            }
          }
        }
      }
    }
  }
  return pairs;
}

bool holds(const Index* t, Index v) { return t[0] == v || t[1] == v || t[2] == v; }

// True if the faces (a, x, y) and t (which holds a, x and y) run the same way round.
bool same_orientation(const Index* t, Index a, Index x) {
  const int k = t[0] == a ? 0 : (t[1] == a ? 1 : 2);
  return t[(k + 1) % 3] == x;
}

class PairContraction {
 public:
  PairContraction(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                  SimplifyObserver* observer, SimplifyResult& result)
      : mesh_(mesh, settings.locked_vertices, settings.preserve_boundary),
        settings_(settings),
        stop_(stop),
        observer_(observer),
        result_(result),
        free_distance_(settings.error_is_absolute ? settings.pair_distance : settings.pair_distance * stop.diagonal) {}

  void run();

 private:
  void remove_duplicate_faces();
  void build_pairs();
  void push(Index a, Index b);
  /// The contraction point: a locked vertex's position, else the minimiser of q (on the segment a–b if singular).
  [[nodiscard]] Vec3 place(Index a, Index b, const Quadric& q) const;
  [[nodiscard]] bool is_locked(Index v) const { return (mesh_.kind(v) & MutableTriangles::kLocked) != 0; }
  [[nodiscard]] bool plan_faces(Plan& plan, RejectReason& why);
  [[nodiscard]] bool check_link(const Plan& plan, std::size_t edge_faces);
  void apply(const Plan& plan);
  void refuse(RejectReason why) { ++result_.rejected[static_cast<std::size_t>(why)]; }

  MutableTriangles mesh_;
  const SimplifySettings& settings_;
  const StopRule& stop_;
  SimplifyObserver* observer_;
  SimplifyResult& result_;
  double free_distance_ = 0;  // pairs closer than this may change the topology
  std::vector<Quadric> quadric_;
  std::vector<std::vector<Index>> partners_;  // each vertex's pairs, unordered, no repeats
  std::vector<std::uint32_t> version_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue_;
  std::vector<Index> local_, neighbours_, opposite_, third_, fresh_;
  std::vector<std::uint32_t> mark_;  // mark_[v] == stamp_: v is in fresh_
  std::uint32_t stamp_ = 0;
  Ring ring_;
};

// Of faces on the same three vertices (either orientation) the first in input order stays, so the invariant "no
// two live faces share their vertex set" holds from the start and each contraction only has to keep it.
void PairContraction::remove_duplicate_faces() {
  std::vector<std::pair<std::array<Index, 3>, Index>> keys;
  for (Index f = 0; f < mesh_.face_slots(); ++f) {
    if (!mesh_.is_alive(f)) continue;
    std::array<Index, 3> k{mesh_.corners(f)[0], mesh_.corners(f)[1], mesh_.corners(f)[2]};
    std::sort(k.begin(), k.end());
    keys.emplace_back(k, f);
  }
  std::sort(keys.begin(), keys.end());
  for (std::size_t i = 1; i < keys.size(); ++i) {
    if (keys[i].first == keys[i - 1].first) mesh_.kill_face(keys[i].second);
  }
}

void PairContraction::build_pairs() {
  std::vector<VertexPair> pairs = free_distance_ > 0 ? close_pairs(mesh_, free_distance_) : std::vector<VertexPair>{};
  for (Index f = 0; f < mesh_.face_slots(); ++f) {
    if (!mesh_.is_alive(f)) continue;
    const Index* t = mesh_.corners(f);
    for (int k = 0; k < 3; ++k) pairs.emplace_back(std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3]));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  partners_.assign(mesh_.vertex_count(), {});
  for (const auto& [a, b] : pairs) {
    partners_[a].push_back(b);
    partners_[b].push_back(a);
  }
  for (const auto& [a, b] : pairs) push(a, b);
}

void PairContraction::push(Index a, Index b) {
  if (a > b) std::swap(a, b);
  if (mesh_.faces_of(a).empty() || mesh_.faces_of(b).empty()) return;  // nothing left to simplify there
  if (is_locked(a) && is_locked(b)) {
    refuse(RejectReason::locked);
    return;
  }
  const Quadric q = quadric_[a] + quadric_[b];
  queue_.push({q.mean_squared_distance(place(a, b, q)), a, b, version_[a], version_[b]});
}

Vec3 PairContraction::place(Index a, Index b, const Quadric& q) const {
  if (is_locked(a) || is_locked(b)) return mesh_.position(is_locked(a) ? a : b);
  Vec3 p;
  if (!q.minimizer(p)) p = q.segment_minimizer(mesh_.position(a), mesh_.position(b));  // flat, or parallel sheets
  return p;
}

// Fills plan.dead and plan.moved and checks every face that changes. The invariant that no two live faces share
// their vertex set means a new duplicate can only be a moved face of r against a face of k.
bool PairContraction::plan_faces(Plan& plan, RejectReason& why) {
  const Index k = plan.kept, r = plan.removed;
  plan.dead.clear();
  plan.moved.clear();
  for (const Index f : mesh_.faces_of(r)) {
    if (holds(mesh_.corners(f), k)) plan.dead.push_back(f);
  }
  const std::size_t edge_faces = plan.dead.size();
  for (const Index f : mesh_.faces_of(r)) {
    const Index* t = mesh_.corners(f);
    if (holds(t, k)) continue;
    const int c = t[0] == r ? 0 : (t[1] == r ? 1 : 2);
    const Index x = t[(c + 1) % 3], y = t[(c + 2) % 3];
    Index twin = kInvalidIndex;
    for (const Index g : mesh_.faces_of(k)) {
      if (holds(mesh_.corners(g), x) && holds(mesh_.corners(g), y)) twin = g;
    }
    if (twin == kInvalidIndex) {
      plan.moved.push_back(f);
      continue;
    }
    plan.dead.push_back(f);
    // (k, x, y) against its reverse: the two sheets fuse and both go; a same-way copy goes once.
    if (!same_orientation(mesh_.corners(twin), k, x)) plan.dead.push_back(twin);
  }
  // A locked vertex must stay in the output: refuse if every face it has would die.
  for (const Index f : plan.dead) {
    for (int j = 0; j < 3; ++j) {
      const Index v = mesh_.corners(f)[j];
      if (v == r || !is_locked(v)) continue;
      const auto fs = mesh_.faces_of(v);
      const bool survives = (v == k && !plan.moved.empty()) || std::any_of(fs.begin(), fs.end(), [&](Index g) {
        return std::find(plan.dead.begin(), plan.dead.end(), g) == plan.dead.end();
      });
      if (!survives) {
        why = RejectReason::locked;
        return false;
      }
    }
  }
  const bool topology_free = (mesh_.position(k) - mesh_.position(r)).norm() < free_distance_;
  if (!topology_free && !check_link(plan, edge_faces)) {
    why = RejectReason::link_condition;
    return false;
  }
  const auto check = [&](Index f, Index from) {
    const Index* t = mesh_.corners(f);
    std::array<Index, 3> c{t[0], t[1], t[2]};
    std::array<Vec3, 3> p{mesh_.position(t[0]), mesh_.position(t[1]), mesh_.position(t[2])};
    const Vec3 n_old = (p[1] - p[0]).cross(p[2] - p[0]);
    const double q_old = triangle_quality(p[0], p[1], p[2]);
    const int j = t[0] == from ? 0 : (t[1] == from ? 1 : 2);
    c[j] = k;
    p[j] = plan.position;
    const Vec3 n = (p[1] - p[0]).cross(p[2] - p[0]);
    const double len = n.norm(), len_old = n_old.norm();
    if (len == 0 && len_old == 0) return true;  // already without area in the input: not made worse
    if (len > 0 && len_old > 0 && n.dot(n_old) <= kTurnMargin * len * len_old) {
      why = RejectReason::flip;
      return false;
    }
    // Then as the other methods: not degenerate, no new sliver, not turned over against the input's normals —
    // except where the topology may change: there a vertex may stand for two opposite sheets, whose summed input
    // normals no longer say which way a face should face.
    if (!topology_free) {
      return acceptable_triangle(mesh_, c[0], c[1], c[2], p[0], p[1], p[2], q_old, settings_.min_triangle_quality,
                                 why);
    }
    const double q = triangle_quality(p[0], p[1], p[2]);
    if (len == 0 || (q < settings_.min_triangle_quality && q < q_old)) {
      why = RejectReason::degenerate;
      return false;
    }
    return true;
  };
  for (const Index f : plan.moved) {
    if (!check(f, r)) return false;
  }
  for (const Index f : mesh_.faces_of(k)) {
    if (std::find(plan.dead.begin(), plan.dead.end(), f) == plan.dead.end() && !check(f, k)) return false;
  }
  return true;
}

// Dey et al.'s link condition for the edge k–r, as a test on vertex sets: both vertices have one fan (open or
// closed), the edge is interior or on the boundary (one or two faces), the vertices adjacent to both are exactly
// the faces' third corners, two boundary vertices are joined only by a boundary edge, and no face would repeat
// another (a tetrahedron's last edge). Then the contraction keeps the Euler characteristic, boundary loops and
// manifoldness.
bool PairContraction::check_link(const Plan& plan, std::size_t edge_faces) {
  const Index k = plan.kept, r = plan.removed;
  if (edge_faces == 0 || edge_faces > 2 || plan.dead.size() != edge_faces) return false;
  if (!mesh_.ring(r, ring_)) return false;
  const bool r_open = ring_.is_open;
  neighbours_ = ring_.vertices;
  if (!mesh_.ring(k, ring_)) return false;
  if (r_open && ring_.is_open && edge_faces != 1) return false;
  std::sort(neighbours_.begin(), neighbours_.end());
  local_ = ring_.vertices;
  std::sort(local_.begin(), local_.end());
  opposite_.clear();
  std::set_intersection(neighbours_.begin(), neighbours_.end(), local_.begin(), local_.end(),
                        std::back_inserter(opposite_));
  third_.clear();
  for (const Index f : plan.dead) {
    const Index* t = mesh_.corners(f);
    for (int j = 0; j < 3; ++j) {
      if (t[j] != k && t[j] != r) third_.push_back(t[j]);
    }
  }
  std::sort(third_.begin(), third_.end());
  if (third_ != opposite_) return false;
  // On the boundary the open side counts as a vertex joined to every boundary edge: a triangle whose three edges
  // are all boundary (an isolated face) would vanish.
  const Index z = third_.front();
  const auto on_boundary = [&](Index u) {
    return mesh_.is_boundary_halfedge(u, z) || mesh_.is_boundary_halfedge(z, u);  // u–z has one face
  };
  return edge_faces == 2 || !(on_boundary(k) && on_boundary(r));
}

void PairContraction::apply(const Plan& plan) {
  const Index k = plan.kept, r = plan.removed;
  if (observer_) {
    CollapseRecord record;
    record.kept = k;
    record.removed = r;
    record.kept_position_before = mesh_.position(k);
    record.removed_position = mesh_.position(r);
    record.new_position = plan.position;
    record.error = std::sqrt(plan.cost) / stop_.diagonal;
    record.removed_faces = plan.dead;
    observer_->on_collapse(record);
  }
  for (const Index f : plan.dead) mesh_.kill_face(f);
  for (const Index f : plan.moved) {
    std::array<Index, 3> c{mesh_.corners(f)[0], mesh_.corners(f)[1], mesh_.corners(f)[2]};
    for (Index& v : c) {
      if (v == r) v = k;
    }
    mesh_.set_face(f, c[0], c[1], c[2]);
  }
  mesh_.set_position(k, plan.position);
  quadric_[k] += quadric_[r];
  ++version_[k];
  ++version_[r];
  // k's pairs are now its neighbours plus those of k's and r's pairs still closer than t. A farther non-edge pair
  // cannot pass unless a later contraction brings it back within t (it would need the link condition, i.e. an
  // edge), and without this pruning a vertex standing for a large region keeps every pair its region ever had
  // (bunny00 at 10 %, t = 1 %: 3.2× the time of t = 0 without it, 0.7–2.1× with it).
  ++stamp_;
  fresh_.clear();
  const auto add = [&](Index x) {
    if (x != k && x != r && mark_[x] != stamp_) mark_[x] = stamp_, fresh_.push_back(x);
  };
  for (const Index f : mesh_.faces_of(k)) {
    for (int j = 0; j < 3; ++j) add(mesh_.corners(f)[j]);
  }
  const double t2 = free_distance_ * free_distance_;
  for (const Index v : {k, r}) {
    for (const Index x : partners_[v]) {
      auto& theirs = partners_[x];
      theirs.erase(std::remove_if(theirs.begin(), theirs.end(), [&](Index y) { return y == k || y == r; }),
                   theirs.end());
      if ((mesh_.position(x) - plan.position).squaredNorm() < t2) add(x);
    }
  }
  for (const Index x : fresh_) partners_[x].push_back(k);
  partners_[k] = fresh_;
  partners_[r] = {};
  for (const Index x : partners_[k]) push(k, x);
}

void PairContraction::run() {
  remove_duplicate_faces();
  quadric_ = vertex_quadrics(mesh_, settings_.boundary_weight);
  version_.assign(mesh_.vertex_count(), 0);
  mark_.assign(mesh_.vertex_count(), 0);
  build_pairs();

  const std::size_t target = stop_.target_faces;
  ProgressMeter progress(settings_.progress, mesh_.face_count(), target);
  const double max_cost = stop_.max_error_absolute * stop_.max_error_absolute;
  double max_applied = 0;
  StopReason reason = StopReason::no_legal_collapse;
  Plan plan;
  while (!queue_.empty()) {
    if (mesh_.face_count() <= target) {
      reason = stop_.target_reason;
      break;
    }
    const Entry top = queue_.top();
    queue_.pop();
    if (top.version_a != version_[top.a] || top.version_b != version_[top.b]) continue;  // a vertex changed
    if (mesh_.faces_of(top.a).empty() || mesh_.faces_of(top.b).empty()) continue;
    if (top.cost > max_cost) {
      reason = StopReason::max_error;  // the queue is in cost order: every other pair costs at least as much
      break;
    }
    plan.cost = top.cost;
    plan.position = place(top.a, top.b, quadric_[top.a] + quadric_[top.b]);
    if (is_locked(top.a) || is_locked(top.b)) {
      plan.kept = is_locked(top.a) ? top.a : top.b;
    } else {
      const double da = (mesh_.position(top.a) - plan.position).squaredNorm();
      const double db = (mesh_.position(top.b) - plan.position).squaredNorm();
      plan.kept = db < da ? top.b : top.a;
    }
    plan.removed = plan.kept == top.a ? top.b : top.a;
    RejectReason why;
    if (!plan_faces(plan, why)) {
      refuse(why);
      continue;
    }
    if (mesh_.face_count() - plan.dead.size() < target) {
      reason = stop_.target_reason;  // would overshoot a target fewer faces away
      break;
    }
    if (observer_ && !observer_->allow_collapse(plan.kept, plan.removed, plan.position)) {
      refuse(RejectReason::observer);
      continue;
    }
    apply(plan);
    ++result_.collapses;
    max_applied = std::max(max_applied, plan.cost);
    if (!progress.update(mesh_.face_count())) {
      reason = StopReason::cancelled;
      break;
    }
  }
  report_stop(stop_, mesh_.face_count(), reason, std::sqrt(max_applied), result_);
}

}  // namespace

void contract_pairs(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                    SimplifyObserver* observer, SimplifyResult& result) {
  PairContraction contraction(mesh, settings, stop, observer, result);
  contraction.run();
}

}  // namespace meshlod::detail
