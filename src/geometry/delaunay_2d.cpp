// Incremental Delaunay triangulation (Lawson 1977; Guibas & Stolfi 1985 for the flip-based insertion), with
// Shewchuk's exact predicates. See the header for the half-edge layout.
#include "meshlod/geometry/delaunay_2d.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/detail/populated_reserve.hpp"
#include "meshlod/core/error.hpp"
#include "meshlod/geometry/predicates.hpp"

namespace meshlod {
namespace {

std::uint64_t spread_bits(std::uint32_t x) {
  std::uint64_t v = x;
  v = (v | (v << 16)) & 0x0000FFFF0000FFFFull;
  v = (v | (v << 8)) & 0x00FF00FF00FF00FFull;
  v = (v | (v << 4)) & 0x0F0F0F0F0F0F0F0Full;
  v = (v | (v << 2)) & 0x3333333333333333ull;
  v = (v | (v << 1)) & 0x5555555555555555ull;
  return v;
}

}  // namespace

Delaunay2D Delaunay2D::from_points(std::span<const Vec2> points) {
  Delaunay2D dt;
  dt.reserve(points.size());
  for (const Vec2& p : points) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) throw InvalidInput("Delaunay2D: non-finite point");
  }
  dt.points_.assign(points.begin(), points.end());
  if (points.empty()) return dt;
  Vec2 lo = points[0], hi = points[0];
  for (const Vec2& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec2 extent = (hi - lo).cwiseMax(Vec2::Constant(1e-300));
  std::vector<std::pair<std::uint64_t, Index>> order(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vec2 q = (points[i] - lo).cwiseQuotient(extent) * 65535.0;
    order[i] = {spread_bits(static_cast<std::uint32_t>(q.x())) | (spread_bits(static_cast<std::uint32_t>(q.y())) << 1),
                static_cast<Index>(i)};
  }
  std::sort(order.begin(), order.end());
  Index hint = kInvalidIndex;
  for (const auto& [key, v] : order) {
    (void)key;
    dt.insert_vertex(v, hint);
    hint = kInvalidIndex;
  }
  return dt;
}

void Delaunay2D::reserve(std::size_t vertices) {
  detail::grow_populated(points_, vertices);
  reserve_triangles(2 * vertices + 2);
}

void Delaunay2D::reserve_triangles(std::size_t triangles) {
  detail::grow_populated(corners_, 3 * triangles);
  detail::grow_populated(twins_, 3 * triangles);
  detail::grow_populated(constrained_, 3 * triangles);
  detail::grow_populated(changed_stamp_, triangles);
}

Index Delaunay2D::add_triangle(Index a, Index b, Index c, Index ab, Index bc, Index ca) {
  const auto t = static_cast<Index>(corners_.size() / 3);
  // Grown in populated buffers: first touches of fresh 4 KiB pages one at a time cost more than the insertions.
  if (corners_.size() + 3 > corners_.capacity()) reserve_triangles(t + 1);
  corners_.insert(corners_.end(), {a, b, c});
  twins_.insert(twins_.end(), {kInvalidIndex, kInvalidIndex, kInvalidIndex});
  constrained_.insert(constrained_.end(), {0, 0, 0});
  link(3 * t, ab);
  link(3 * t + 1, bc);
  link(3 * t + 2, ca);
  changed_stamp_.push_back(0);
  mark_changed(t);
  return t;
}

void Delaunay2D::mark_changed(Index t) {
  if (changed_stamp_[t] != stamp_) {
    changed_stamp_[t] = stamp_;
    changed_.push_back(t);
  }
}

LocateResult Delaunay2D::locate(const Vec2& p, Index hint) const {
  LocateResult result;
  if (corners_.empty()) return result;
  Index t = hint < triangle_count() ? hint : static_cast<Index>(triangle_count() - 1);
  // Visibility walk; a random first edge per step makes it terminate on any triangulation (Devillers et al.).
  for (std::size_t steps = 0; steps <= 4 * triangle_count() + 16; ++steps) {
    rng_ ^= rng_ << 13;
    rng_ ^= rng_ >> 17;
    rng_ ^= rng_ << 5;
    const Index start = rng_ % 3;
    bool moved = false;
    for (Index k = 0; k < 3; ++k) {
      const Index e = 3 * t + (start + k) % 3;
      if (orient2d(points_[corners_[e]], points_[corners_[next(e)]], p) < 0) {
        if (twins_[e] == kInvalidIndex) {
          result.location = PointLocation::outside;
          result.halfedge = e;
          result.triangle = t;
          return result;
        }
        t = twins_[e] / 3;
        moved = true;
        break;
      }
    }
    if (moved) continue;
    result.triangle = t;
    Index zero_edge = kInvalidIndex;
    int zeros = 0;
    for (Index i = 0; i < 3; ++i) {
      const Index e = 3 * t + i;
      if (points_[corners_[e]] == p) {
        result.location = PointLocation::on_vertex;
        result.vertex = corners_[e];
        return result;
      }
      if (orient2d(points_[corners_[e]], points_[corners_[next(e)]], p) == 0) {
        ++zeros;
        zero_edge = e;
      }
    }
    if (zeros == 0) {
      result.location = PointLocation::inside;
    } else {
      result.location = PointLocation::on_edge;
      result.halfedge = zero_edge;
    }
    return result;
  }
  throw InvalidInput("Delaunay2D::locate: walk did not terminate (corrupt triangulation)");
}

Index Delaunay2D::insert(const Vec2& p, Index hint) {
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) throw InvalidInput("Delaunay2D: non-finite point");
  const auto v = static_cast<Index>(points_.size());
  detail::grow_populated(points_, points_.size() + 1);
  points_.push_back(p);
  const Index result = insert_vertex(v, hint);
  if (result != v) points_.pop_back();
  return result;
}

Index Delaunay2D::insert_vertex(Index v, Index hint) {
  ++stamp_;
  changed_.clear();
  const Vec2 p = points_[v];
  if (corners_.empty()) {
    for (Index u : pending_) {
      if (points_[u] == p) return u;
    }
    pending_.push_back(v);
    start_from_pending();
    return v;
  }
  const LocateResult where = locate(p, hint);
  switch (where.location) {
    case PointLocation::none: break;
    case PointLocation::on_vertex: return where.vertex;
    case PointLocation::inside: {
      //        c          t  = (a, b, v)
      //       /|`.        t1 = (b, c, v)
      //      / v  `.      t2 = (c, a, v)
      //     /,' `.  `.
      //    a--------b
      const Index t = where.triangle;
      const Index a = corners_[3 * t], b = corners_[3 * t + 1], c = corners_[3 * t + 2];
      const Index bc_out = twins_[3 * t + 1], ca_out = twins_[3 * t + 2];
      const std::uint8_t bc_con = constrained_[3 * t + 1], ca_con = constrained_[3 * t + 2];
      corners_[3 * t + 2] = v;
      constrained_[3 * t + 1] = constrained_[3 * t + 2] = 0;
      mark_changed(t);
      const Index t1 = add_triangle(b, c, v, bc_out, kInvalidIndex, 3 * t + 1);
      const Index t2 = add_triangle(c, a, v, ca_out, 3 * t + 2, 3 * t1 + 1);
      constrained_[3 * t1] = bc_con;
      constrained_[3 * t2] = ca_con;
      legalize(3 * t);
      legalize(3 * t1);
      legalize(3 * t2);
      break;
    }
    case PointLocation::on_edge: {
      //        c            e = a->b is split at v:
      //      . | .          t = (a, v, c), t1 = (v, b, c)
      //     a--v--b         and across the edge (if any), u = (b, v, d), u1 = (v, a, d)
      //      ' | '
      //        d
      const Index e = where.halfedge;
      const Index t = e / 3;
      const Index e1 = next(e), e2 = prev(e);
      const Index a = corners_[e], b = corners_[e1], c = corners_[e2];
      const Index o = twins_[e];
      const std::uint8_t con = constrained_[e];
      const Index bc_out = twins_[e1];
      const std::uint8_t bc_con = constrained_[e1];
      // t becomes (a, v, c): corner e1 (b) -> v; edge e (a->v) keeps a's side, edge e1 (v->c) is new.
      corners_[e1] = v;
      constrained_[e1] = 0;
      mark_changed(t);
      const Index t1 = add_triangle(v, b, c, kInvalidIndex, bc_out, e1);
      constrained_[3 * t1 + 1] = bc_con;
      if (o != kInvalidIndex) {
        const Index o1 = next(o), o2 = prev(o);
        const Index d = corners_[o2];
        const Index ad_out = twins_[o1];
        const std::uint8_t ad_con = constrained_[o1];
        // u = (b, a, d) becomes (b, v, d): its edge o (b->v) is the twin of t1's v->b. New u1 = (v, a, d).
        corners_[o1] = v;
        constrained_[o1] = 0;
        mark_changed(o / 3);
        const Index u1 = add_triangle(v, a, d, e, ad_out, o1);
        constrained_[3 * u1 + 1] = ad_con;
        link(o, 3 * t1);
        constrained_[o] = con;
        constrained_[3 * t1] = con;
        constrained_[e] = con;
        constrained_[3 * u1] = con;
        legalize(3 * t1 + 1);
        legalize(e2);
        legalize(3 * u1 + 1);
        legalize(o2);
      } else {
        twins_[e] = kInvalidIndex;
        constrained_[3 * t1] = con;
        legalize(3 * t1 + 1);
        legalize(e2);
      }
      break;
    }
    case PointLocation::outside: insert_outside(v, where.halfedge); break;
  }
  return v;
}

void Delaunay2D::insert_outside(Index v, Index hull_edge) {
  const Vec2& p = points_[v];
  auto sees = [&](Index e) { return orient2d(points_[corners_[e]], points_[corners_[next(e)]], p) < 0; };
  auto next_hull = [&](Index e) {  // the hull half-edge starting where e ends
    Index h = next(e);
    while (twins_[h] != kInvalidIndex) h = next(twins_[h]);
    return h;
  };
  auto prev_hull = [&](Index e) {  // the hull half-edge ending where e starts
    Index h = prev(e);
    while (twins_[h] != kInvalidIndex) h = prev(twins_[h]);
    return h;
  };
  // The chain of visible hull edges, in hull (counter-clockwise) order.
  std::vector<Index> chain{hull_edge};
  for (Index h = prev_hull(hull_edge); h != hull_edge && sees(h); h = prev_hull(h)) chain.insert(chain.begin(), h);
  for (Index h = next_hull(hull_edge); h != chain.front() && sees(h); h = next_hull(h)) chain.push_back(h);
  // Triangle j = (v_j, u_j, p) over hull edge u_j -> v_j; consecutive ones share the edge p - v_j.
  std::vector<Index> created;
  created.reserve(chain.size());
  for (Index h : chain) {
    const Index u = corners_[h], w = corners_[next(h)];
    created.push_back(add_triangle(w, u, v, h, kInvalidIndex, kInvalidIndex));
  }
  // In triangle j, edge 1 is u_j -> p and edge 2 is p -> v_j; triangle j+1's edge 1 is u_{j+1} (= v_j) -> p,
  // the twin of triangle j's edge 2.
  for (std::size_t j = 0; j + 1 < created.size(); ++j) link(3 * created[j] + 2, 3 * created[j + 1] + 1);
  for (Index t : created) legalize(3 * t);
}

void Delaunay2D::start_from_pending() {
  // Find a non-collinear triple among the pending points; the newest point with any two earlier ones.
  const std::size_t n = pending_.size();
  if (n < 3) return;
  const Index c = pending_.back();
  for (std::size_t i = 0; i + 1 < n; ++i) {
    for (std::size_t j = i + 1; j + 1 < n; ++j) {
      const Index a = pending_[i], b = pending_[j];
      const double o = orient2d(points_[a], points_[b], points_[c]);
      if (o == 0) continue;
      if (o > 0) {
        add_triangle(a, b, c, kInvalidIndex, kInvalidIndex, kInvalidIndex);
      } else {
        add_triangle(b, a, c, kInvalidIndex, kInvalidIndex, kInvalidIndex);
      }
      std::vector<Index> rest;
      for (Index u : pending_) {
        if (u != a && u != b && u != c) rest.push_back(u);
      }
      pending_.clear();
      for (Index u : rest) insert_vertex(u, kInvalidIndex);
      ++stamp_;
      changed_.clear();
      for (Index t = 0; t < triangle_count(); ++t) mark_changed(t);
      return;
    }
  }
}

void Delaunay2D::legalize(Index e0) {
  // Every edge on the stack has the newly inserted point as the corner opposite it (prev of e).
  stack_.clear();
  stack_.push_back(e0);
  while (!stack_.empty()) {
    const Index e = stack_.back();
    stack_.pop_back();
    const Index o = twins_[e];
    if (o == kInvalidIndex || constrained_[e]) continue;
    //        c                 c
    //      .   .             . | .
    //     a-----b   flip->  a  |  b      edge a-b becomes edge c-d
    //      '   '             ' | '
    //        d                 d
    const Index e1 = next(e), e2 = prev(e);
    const Index o1 = next(o), o2 = prev(o);
    const Index a = corners_[e], b = corners_[e1], c = corners_[e2], d = corners_[o2];
    if (incircle(points_[a], points_[b], points_[c], points_[d]) <= 0) continue;
    const Index ext_bc = twins_[e1], ext_ca = twins_[e2], ext_ad = twins_[o1], ext_db = twins_[o2];
    const std::uint8_t con_bc = constrained_[e1], con_ca = constrained_[e2], con_ad = constrained_[o1],
                       con_db = constrained_[o2];
    // t = (d, c, a): e = d->c, e1 = c->a, e2 = a->d.   u = (c, d, b): o = c->d, o1 = d->b, o2 = b->c.
    corners_[e] = d;
    corners_[e1] = c;
    corners_[e2] = a;
    corners_[o] = c;
    corners_[o1] = d;
    corners_[o2] = b;
    link(e, o);
    link(e1, ext_ca);
    constrained_[e1] = con_ca;
    link(e2, ext_ad);
    constrained_[e2] = con_ad;
    link(o1, ext_db);
    constrained_[o1] = con_db;
    link(o2, ext_bc);
    constrained_[o2] = con_bc;
    constrained_[e] = constrained_[o] = 0;
    mark_changed(e / 3);
    mark_changed(o / 3);
    // c is the new point; the edges now opposite it are a->d (e2) and d->b (o1).
    stack_.push_back(e2);
    stack_.push_back(o1);
  }
}

bool Delaunay2D::set_constrained(Index a, Index b) {
  bool found = false;
  for (Index e = 0; e < corners_.size(); ++e) {
    const Index u = corners_[e], w = corners_[next(e)];
    if ((u == a && w == b) || (u == b && w == a)) {
      constrained_[e] = 1;
      found = true;
    }
  }
  return found;
}

std::size_t Delaunay2D::count_violations(bool check_delaunay) const {
  std::size_t violations = 0;
  for (Index e = 0; e < corners_.size(); ++e) {
    const Index o = twins_[e];
    if (o != kInvalidIndex) {
      if (o >= corners_.size() || twins_[o] != e || corners_[o] != corners_[next(e)] ||
          corners_[next(o)] != corners_[e]) {
        ++violations;
        continue;
      }
      if (check_delaunay && !constrained_[e] &&
          incircle(points_[corners_[e]], points_[corners_[next(e)]], points_[corners_[prev(e)]],
                   points_[corners_[prev(o)]]) > 0) {
        ++violations;
      }
    }
  }
  for (Index t = 0; t < triangle_count(); ++t) {
    if (orient2d(points_[corners_[3 * t]], points_[corners_[3 * t + 1]], points_[corners_[3 * t + 2]]) <= 0) {
      ++violations;
    }
  }
  return violations;
}

}  // namespace meshlod
