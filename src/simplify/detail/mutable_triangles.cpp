#include "simplify/detail/mutable_triangles.hpp"

#include <algorithm>
#include <cmath>

namespace meshlod::detail {
namespace {

// The collapse engine's margin: a new face must keep dot(n, reference) > kNormalMargin · |n| · |reference|.
constexpr double kNormalMargin = 1e-3;

int corner_of(const Index* t, Index v) { return t[0] == v ? 0 : (t[1] == v ? 1 : 2); }

}  // namespace

MutableTriangles::MutableTriangles(IndexedMesh& mesh, const std::vector<bool>& locked, bool lock_boundary)
    : positions_(mesh.positions), indices_(mesh.indices) {
  const std::size_t nv = positions_.size(), nf = indices_.size() / 3;
  faces_of_.resize(nv);
  reference_normal_.assign(nv, Vec3::Zero());
  for (std::size_t f = 0; f < nf; ++f) {
    Index* t = &indices_[3 * f];
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
      t[0] = t[1] = t[2] = kInvalidIndex;  // no surface: dropped up front, as the collapse engine does
      continue;
    }
    ++alive_faces_;
    const Vec3 n = face_normal(static_cast<Index>(f));
    for (int k = 0; k < 3; ++k) {
      faces_of_[t[k]].push_back(static_cast<Index>(f));
      reference_normal_[t[k]] += n;
    }
  }
  kind_.assign(nv, 0);
  Ring r;
  for (Index v = 0; v < nv; ++v) {
    const double len = reference_normal_[v].norm();
    reference_normal_[v] = len > 0 ? Vec3(reference_normal_[v] / len) : Vec3::Zero();
    if (faces_of_[v].empty()) continue;
    if (!ring(v, r)) {
      kind_[v] |= kComplex;
    } else if (r.is_open) {
      kind_[v] |= kBoundary;
      if (lock_boundary) kind_[v] |= kLocked;
    }
    if (!locked.empty() && locked[v]) kind_[v] |= kLocked;
  }
}

Vec3 MutableTriangles::face_normal(Index f) const {
  const Index* t = corners(f);
  return (positions_[t[1]] - positions_[t[0]]).cross(positions_[t[2]] - positions_[t[0]]);
}

bool MutableTriangles::is_boundary_halfedge(Index from, Index to) const {
  for (const Index f : faces_of_[to]) {
    const Index* t = corners(f);
    for (int k = 0; k < 3; ++k) {
      if (t[k] == to && t[(k + 1) % 3] == from) return false;
    }
  }
  return true;
}

bool MutableTriangles::has_edge(Index a, Index b) const {
  const auto& fa = faces_of_[a];
  return std::any_of(fa.begin(), fa.end(), [&](Index f) {
    const Index* t = corners(f);
    return t[0] == b || t[1] == b || t[2] == b;
  });
}

bool MutableTriangles::has_face(Index a, Index b, Index c, std::span<const Index> ignore) const {
  for (const Index f : faces_of_[a]) {
    if (std::find(ignore.begin(), ignore.end(), f) != ignore.end()) continue;
    const Index* t = corners(f);
    const auto holds = [t](Index w) { return t[0] == w || t[1] == w || t[2] == w; };
    if (holds(b) && holds(c)) return true;
  }
  return false;
}

// Face (v, x, y) in counter-clockwise order: the next face around v is the one whose x is this y. A manifold fan
// has every x and every y once; an open fan starts at the one face whose x is no face's y.
bool MutableTriangles::ring(Index v, Ring& out) const {
  const auto& fs = faces_of_[v];
  const std::size_t k = fs.size();
  out.vertices.clear();
  out.faces.clear();
  out.is_open = false;
  if (k == 0) return false;
  const auto x_of = [&](std::size_t i) { const Index* t = corners(fs[i]); return t[(corner_of(t, v) + 1) % 3]; };
  const auto y_of = [&](std::size_t i) { const Index* t = corners(fs[i]); return t[(corner_of(t, v) + 2) % 3]; };
  std::size_t start = k;
  for (std::size_t i = 0; i < k; ++i) {
    const Index x = x_of(i), y = y_of(i);
    bool x_is_some_y = false;
    for (std::size_t j = 0; j < k; ++j) {
      if (j == i) continue;
      if (x_of(j) == x || y_of(j) == y) return false;  // an edge used twice in one direction
      if (y_of(j) == x) x_is_some_y = true;
    }
    if (!x_is_some_y) {
      if (start != k) return false;  // two open fans
      start = i;
    }
  }
  out.is_open = start != k;
  if (!out.is_open) start = 0;
  std::size_t i = start;
  for (std::size_t visited = 0; visited < k; ++visited) {
    out.faces.push_back(fs[i]);
    out.vertices.push_back(x_of(i));
    const Index y = y_of(i);
    std::size_t next = k;
    for (std::size_t j = 0; j < k; ++j) {
      if (x_of(j) == y) next = j;
    }
    if (next == k) {
      if (!out.is_open || visited + 1 != k) return false;  // the walk left faces unvisited
      out.vertices.push_back(y);
      return true;
    }
    if (next == start) return !out.is_open && visited + 1 == k;
    i = next;
  }
  return false;
}

void MutableTriangles::detach(Index v, Index f) {
  auto& fs = faces_of_[v];
  const auto it = std::find(fs.begin(), fs.end(), f);
  if (it != fs.end()) fs.erase(it);
}

void MutableTriangles::set_face(Index f, Index a, Index b, Index c) {
  Index* t = &indices_[3 * f];
  for (int k = 0; k < 3; ++k) detach(t[k], f);
  t[0] = a, t[1] = b, t[2] = c;
  for (int k = 0; k < 3; ++k) faces_of_[t[k]].push_back(f);
}

void MutableTriangles::kill_face(Index f) {
  Index* t = &indices_[3 * f];
  for (int k = 0; k < 3; ++k) detach(t[k], f);
  t[0] = t[1] = t[2] = kInvalidIndex;
  --alive_faces_;
}

std::vector<Quadric> vertex_quadrics(const MutableTriangles& mesh, double boundary_weight) {
  const std::size_t nv = mesh.vertex_count();
  std::vector<Quadric> quadric(nv);
  for (Index v = 0; v < nv; ++v) {
    for (const Index f : mesh.faces_of(v)) {
      const Vec3 n = mesh.face_normal(f);
      const double len = n.norm();
      if (len == 0) continue;
      const Vec3 u = n / len;
      quadric[v] += Quadric::plane(u, -u.dot(mesh.position(v)), 0.5 * len, 0.5 * len);
      const Index* t = mesh.corners(f);
      const int c = corner_of(t, v);
      // v's two edges in f; each boundary edge adds its perpendicular plane to both of its ends.
      for (const Index w : {t[(c + 1) % 3], t[(c + 2) % 3]}) {
        const bool outgoing = w == t[(c + 1) % 3];
        if (!(outgoing ? mesh.is_boundary_halfedge(v, w) : mesh.is_boundary_halfedge(w, v))) continue;
        const Vec3 e = mesh.position(w) - mesh.position(v);
        const Vec3 nb = e.cross(u);
        const double l = nb.norm();
        if (l == 0) continue;
        const Vec3 b = nb / l;
        quadric[v] += Quadric::plane(b, -b.dot(mesh.position(v)), boundary_weight * e.squaredNorm(), 0.0);
      }
    }
  }
  return quadric;
}

double triangle_quality(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double l2 = (b - a).squaredNorm() + (c - b).squaredNorm() + (a - c).squaredNorm();
  return l2 > 0 ? 2.0 * std::sqrt(3.0) * (b - a).cross(c - a).norm() / l2 : 0.0;
}

bool acceptable_triangle(const MutableTriangles& mesh, Index a, Index b, Index c, const Vec3& pa, const Vec3& pb,
                         const Vec3& pc, double old_quality, double min_quality, RejectReason& why) {
  const Vec3 n = (pb - pa).cross(pc - pa);
  const double len = n.norm();
  if (len == 0) {
    why = RejectReason::degenerate;
    return false;
  }
  const Vec3 ref = mesh.reference_normal(a) + mesh.reference_normal(b) + mesh.reference_normal(c);
  if (n.dot(ref) <= kNormalMargin * len * ref.norm()) {
    why = RejectReason::flip;
    return false;
  }
  const double q = triangle_quality(pa, pb, pc);
  if (q < min_quality && q < old_quality) {
    why = RejectReason::degenerate;
    return false;
  }
  return true;
}

}  // namespace meshlod::detail
