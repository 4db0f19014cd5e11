#include "simplify/detail/vertex_removal.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <vector>

#include "simplify/detail/loop_splitting.hpp"
#include "simplify/detail/mutable_triangles.hpp"
#include "simplify/detail/progress_meter.hpp"

namespace meshlod::detail {
namespace {

enum class VertexClass { simple, boundary, interior_edge, corner, complex };

struct Entry {
  double error;
  Index vertex;
  std::uint32_t version;
  bool operator>(const Entry& o) const { return error > o.error || (error == o.error && vertex > o.vertex); }
};

// What evaluate() found out about a vertex.
struct Evaluation {
  VertexClass kind = VertexClass::complex;
  double distance = 0;         // the criterion, mesh units
  std::size_t feature[2] = {};  // ring positions of the two feature neighbours (interior edge)
  Vec3 normal;                 // unit normal of the ring's average plane
};

double distance_to_line(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.squaredNorm();
  if (l2 == 0) return (p - a).norm();
  return (p - a).cross(d).norm() / std::sqrt(l2);
}

class VertexRemoval {
 public:
  VertexRemoval(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop, SimplifyObserver* observer,
                SimplifyResult& result)
      : mesh_(mesh, settings.locked_vertices, settings.preserve_boundary),
        settings_(settings),
        stop_(stop),
        observer_(observer),
        result_(result),
        cos_feature_(std::cos(settings.feature_angle * std::numbers::pi / 180.0)) {}

  void run();

 private:
  [[nodiscard]] bool evaluate(Index v, Evaluation& e);
  [[nodiscard]] bool retriangulate(const Evaluation& e, RejectReason& why);
  void push(Index v);
  void refuse(RejectReason why) { ++result_.rejected[static_cast<std::size_t>(why)]; }

  MutableTriangles mesh_;
  const SimplifySettings& settings_;
  const StopRule& stop_;
  SimplifyObserver* observer_;
  SimplifyResult& result_;
  const double cos_feature_;
  std::vector<double> accumulated_;  // error already passed to each vertex by removed neighbours
  std::vector<std::uint32_t> version_;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue_;
  Ring ring_;
  LoopTriangles triangles_;
};

// Classification and criterion from v's ring (§4.1–4.2 of the paper). A ring face with no area has no normal:
// its edges count as features, which makes the vertex a corner (kept) rather than guessing a plane.
bool VertexRemoval::evaluate(Index v, Evaluation& e) {
  if (!mesh_.ring(v, ring_)) {
    e.kind = VertexClass::complex;
    return false;
  }
  const std::size_t k = ring_.faces.size();
  Vec3 normal = Vec3::Zero(), centroid = Vec3::Zero();
  double area = 0;
  std::vector<Vec3> unit(k);
  for (std::size_t j = 0; j < k; ++j) {
    const Vec3 n = mesh_.face_normal(ring_.faces[j]);
    const double len = n.norm();
    unit[j] = len > 0 ? Vec3(n / len) : Vec3::Zero();
    normal += n;
    const Index* t = mesh_.corners(ring_.faces[j]);
    centroid += (0.5 * len / 3.0) * (mesh_.position(t[0]) + mesh_.position(t[1]) + mesh_.position(t[2]));
    area += 0.5 * len;
  }
  const double normal_length = normal.norm();
  if (normal_length == 0 || area == 0) {
    e.kind = VertexClass::corner;
    return false;
  }
  e.normal = normal / normal_length;
  centroid /= area;

  // Interior edges of the ring: v–w_j between faces j−1 and j (cyclically when closed).
  std::size_t features = 0;
  const std::size_t first = ring_.is_open ? 1 : 0;
  for (std::size_t j = first; j < k; ++j) {
    const Vec3& n0 = unit[(j + k - 1) % k];
    const Vec3& n1 = unit[j];
    if (n0.isZero() || n1.isZero() || n0.dot(n1) < cos_feature_) {
      if (features < 2) e.feature[features] = j;
      ++features;
    }
  }
  const Vec3& p = mesh_.position(v);
  if (ring_.is_open) {
    e.kind = features == 0 && k >= 2 ? VertexClass::boundary : VertexClass::corner;
    e.distance = distance_to_line(p, mesh_.position(ring_.vertices.front()), mesh_.position(ring_.vertices.back()));
  } else if (features == 0) {
    e.kind = VertexClass::simple;
    e.distance = std::abs(e.normal.dot(p - centroid));
  } else if (features == 2) {
    e.kind = VertexClass::interior_edge;
    e.distance = distance_to_line(p, mesh_.position(ring_.vertices[e.feature[0]]),
                                  mesh_.position(ring_.vertices[e.feature[1]]));
  } else {
    e.kind = VertexClass::corner;
  }
  return e.kind != VertexClass::corner;
}

void VertexRemoval::push(Index v) {
  if (mesh_.kind(v) & (MutableTriangles::kComplex | MutableTriangles::kLocked)) return;
  Evaluation e;
  if (!evaluate(v, e)) return;
  queue_.push({e.distance + accumulated_[v], v, ++version_[v]});
}

// Splits the hole of the vertex whose ring is ring_ (evaluated into e) and checks every new triangle; on success triangles_ holds them.
bool VertexRemoval::retriangulate(const Evaluation& e, RejectReason& why) {
  triangles_.clear();
  const std::vector<Index>& w = ring_.vertices;
  const std::span<const Index> replaced(ring_.faces);
  double old_quality = 1.0;
  for (const Index f : ring_.faces) {
    const Index* t = mesh_.corners(f);
    old_quality = std::min(old_quality, triangle_quality(mesh_.position(t[0]), mesh_.position(t[1]),
                                                         mesh_.position(t[2])));
  }
  // Each piece is split with the average plane of the faces it replaces.
  const auto piece_normal = [&](std::size_t from, std::size_t to) {
    Vec3 n = Vec3::Zero();
    for (std::size_t j = from; j != to; j = (j + 1) % ring_.faces.size()) n += mesh_.face_normal(ring_.faces[j]);
    return n.norm() > 0 ? Vec3(n.normalized()) : e.normal;
  };
  why = RejectReason::link_condition;
  std::vector<std::pair<std::size_t, Vec3>> piece_of_triangle;  // (first triangle of the piece, its normal)
  if (e.kind == VertexClass::interior_edge) {
    // The feature line w_a–w_b becomes an edge: it splits the loop into the two sides of the feature.
    const std::size_t a = e.feature[0], b = e.feature[1], n = w.size();
    if (b - a < 2 || a + n - b < 2 || mesh_.has_edge(w[a], w[b])) return false;
    std::vector<Index> side(w.begin() + static_cast<std::ptrdiff_t>(a), w.begin() + static_cast<std::ptrdiff_t>(b) + 1);
    const Vec3 n1 = piece_normal(a, b);
    piece_of_triangle.emplace_back(0, n1);
    if (!split_loop(mesh_, side, n1, replaced, triangles_)) return false;
    side.assign(w.begin() + static_cast<std::ptrdiff_t>(b), w.end());
    side.insert(side.end(), w.begin(), w.begin() + static_cast<std::ptrdiff_t>(a) + 1);
    const Vec3 n2 = piece_normal(b, a);
    piece_of_triangle.emplace_back(triangles_.size(), n2);
    if (!split_loop(mesh_, side, n2, replaced, triangles_)) return false;
  } else {
    // A boundary vertex's loop is closed by the new boundary edge w_last–w_0, which must not exist yet.
    if (ring_.is_open && mesh_.has_edge(w.front(), w.back())) return false;
    piece_of_triangle.emplace_back(0, e.normal);
    if (!split_loop(mesh_, w, e.normal, replaced, triangles_)) return false;
  }
  for (std::size_t i = 0, piece = 0; i < triangles_.size(); ++i) {
    if (piece + 1 < piece_of_triangle.size() && i >= piece_of_triangle[piece + 1].first) ++piece;
    const auto& [a, b, c] = triangles_[i];
    const Vec3 &pa = mesh_.position(a), &pb = mesh_.position(b), &pc = mesh_.position(c);
    if ((pb - pa).cross(pc - pa).dot(piece_of_triangle[piece].second) <= 0) {
      why = RejectReason::flip;  // folded against the plane it was split in
      return false;
    }
    if (!acceptable_triangle(mesh_, a, b, c, pa, pb, pc, old_quality, settings_.min_triangle_quality, why)) {
      return false;
    }
  }
  return true;
}

void VertexRemoval::run() {
  const std::size_t nv = mesh_.vertex_count();
  accumulated_.assign(nv, 0.0);
  version_.assign(nv, 0);
  // Refusals by vertex kind are permanent: counted once, as the collapse engine does.
  for (Index v = 0; v < nv; ++v) {
    if (mesh_.faces_of(v).empty()) continue;
    const std::uint8_t kind = mesh_.kind(v);
    if (kind & MutableTriangles::kComplex) {
      refuse(RejectReason::locked);
    } else if (kind & MutableTriangles::kLocked) {
      refuse(settings_.preserve_boundary && (kind & MutableTriangles::kBoundary) ? RejectReason::boundary
                                                                                 : RejectReason::locked);
    }
    push(v);
  }

  const std::size_t target = stop_.target_faces;
  ProgressMeter progress(settings_.progress, mesh_.face_count(), target);
  double max_applied = 0;
  StopReason reason = StopReason::no_legal_collapse;
  Evaluation e;
  std::vector<Index> removed_faces;
  while (!queue_.empty()) {
    if (mesh_.face_count() <= target) {
      reason = stop_.target_reason;
      break;
    }
    const Entry top = queue_.top();
    queue_.pop();
    if (top.version != version_[top.vertex] || mesh_.faces_of(top.vertex).empty()) continue;
    if (top.error > stop_.max_error_absolute) {
      reason = StopReason::max_error;
      break;
    }
    const Index v = top.vertex;
    if (!evaluate(v, e)) continue;
    const std::size_t removes = ring_.is_open ? 1 : 2;
    if (mesh_.face_count() - removes < target) {
      reason = stop_.target_reason;  // would overshoot a target one face away
      break;
    }
    RejectReason why;
    if (!retriangulate(e, why)) {
      refuse(why);
      continue;
    }
    const Vec3 p = mesh_.position(v);
    if (observer_ && !observer_->allow_collapse(kInvalidIndex, v, p)) {
      refuse(RejectReason::observer);
      continue;
    }
    // The new triangles take the ids of the ring's first faces; the ring's last one or two faces die.
    removed_faces.assign(ring_.faces.begin() + static_cast<std::ptrdiff_t>(triangles_.size()), ring_.faces.end());
    for (std::size_t i = 0; i < triangles_.size(); ++i) {
      mesh_.set_face(ring_.faces[i], triangles_[i][0], triangles_[i][1], triangles_[i][2]);
    }
    for (const Index f : removed_faces) mesh_.kill_face(f);
    ++result_.collapses;
    max_applied = std::max(max_applied, top.error);
    if (observer_) {
      CollapseRecord record;
      record.removed = v;
      record.kept_position_before = p;
      record.removed_position = p;
      record.new_position = p;
      record.error = top.error / stop_.diagonal;
      record.removed_faces = removed_faces;
      observer_->on_collapse(record);
    }
    ++version_[v];
    for (const Index w : ring_.vertices) {
      accumulated_[w] = std::max(accumulated_[w], top.error);
    }
    const std::vector<Index> neighbours = ring_.vertices;  // push() reuses ring_
    for (const Index w : neighbours) push(w);

    if (!progress.update(mesh_.face_count())) {
      reason = StopReason::cancelled;
      break;
    }
  }
  report_stop(stop_, mesh_.face_count(), reason, max_applied, result_);
}

}  // namespace

void remove_vertices(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop,
                     SimplifyObserver* observer, SimplifyResult& result) {
  VertexRemoval removal(mesh, settings, stop, observer, result);
  removal.run();
}

}  // namespace meshlod::detail
