#include "level_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "meshlod/geometry/conformal_flattening.hpp"
#include "meshlod/geometry/predicates.hpp"
#include "meshlod/maps/polygon_triangulation.hpp"

namespace meshlod::maps::detail {

namespace {

// Face f's corners rotated so that v comes first.
Face rotate_to(const Face& f, Index v) {
  if (f[1] == v) return {f[1], f[2], f[0]};
  if (f[2] == v) return {f[2], f[0], f[1]};
  return f;
}

// Barycentric coordinates of q in the counter-clockwise triangle (a, b, c); the smallest one tells how far
// inside (negative: outside).
Vec3 barycentric_2d(const Vec2& q, const Vec2& a, const Vec2& b, const Vec2& c) {
  const double area = orient2d_fast(a, b, c);
  return Vec3(orient2d_fast(q, b, c), orient2d_fast(a, q, c), orient2d_fast(a, b, q)) / area;
}

}  // namespace

LevelMesh::LevelMesh(const IndexedMesh& mesh, std::unordered_set<std::uint64_t> constrained_edges,
                     double max_normal_cone_degrees, bool keep_triangles_in_stars)
    : positions_(mesh.positions),
      constrained_(std::move(constrained_edges)),
      // cos(90°) rounds to 6e-17, not 0: test the degrees so that 90 and more leave only the no-fold test.
      min_normal_cosine_(max_normal_cone_degrees >= 90 ? 0.0 : std::cos(max_normal_cone_degrees * std::numbers::pi / 180)),
      keep_triangles_in_stars_(keep_triangles_in_stars) {
  const std::size_t face_count = mesh.face_count();
  faces_.reserve(2 * face_count);
  face_alive_.assign(face_count, 1);
  face_points_.resize(face_count);
  vertex_faces_.resize(mesh.vertex_count());
  parameter_.resize(mesh.vertex_count());
  for (std::size_t f = 0; f < face_count; ++f) {
    faces_.push_back(mesh.triangle(f));
    for (const Index v : faces_.back()) vertex_faces_[v].push_back(static_cast<Index>(f));
  }
  original_face_offsets_.assign(mesh.vertex_count() + 1, 0);
  for (Index v = 0; v < mesh.vertex_count(); ++v) {
    original_face_offsets_[v + 1] = original_face_offsets_[v] + static_cast<Index>(vertex_faces_[v].size());
  }
  original_faces_.reserve(3 * face_count);
  for (Index v = 0; v < mesh.vertex_count(); ++v) {
    original_faces_.insert(original_faces_.end(), vertex_faces_[v].begin(), vertex_faces_[v].end());
  }
}

bool LevelMesh::keeps_triangles_in_stars(Index v, const Replacement& replacement) const {
  // Where original vertex u lies after the removal: a coarser-level face, or (nullptr) u is a vertex of it.
  auto face_of = [&](Index u) -> const Face* {
    for (const auto& [p, point] : replacement.moved) {
      if (p == u) return &replacement.faces[point.face];
    }
    return parameter_[u].face == kInvalidIndex ? nullptr : &faces_[parameter_[u].face];
  };
  // Whether u lies in the star of level vertex x after the removal.
  auto in_star = [&](Index u, const Face* face, Index x) {
    if (face != nullptr) return std::find(face->begin(), face->end(), x) != face->end();
    if (u == x) return true;
    if (x == v) return false;
    return edge_exists(u, x) || std::any_of(replacement.faces.begin(), replacement.faces.end(), [&](const Face& f) {
             return std::find(f.begin(), f.end(), u) != f.end() && std::find(f.begin(), f.end(), x) != f.end();
           });
  };
  std::array<const Face*, 3> faces{};
  for (const auto& [p, point] : replacement.moved) {
    for (Index i = original_face_offsets_[p]; i < original_face_offsets_[p + 1]; ++i) {
      const Face& t = faces_[original_faces_[i]];
      for (std::size_t k = 0; k < 3; ++k) faces[k] = face_of(t[k]);
      bool is_held = false;
      for (const Index x : replacement.faces[point.face]) {
        is_held = is_held || (in_star(t[0], faces[0], x) && in_star(t[1], faces[1], x) && in_star(t[2], faces[2], x));
      }
      if (!is_held) return false;
    }
  }
  return true;
}

std::size_t LevelMesh::valence(Index v) const {
  std::vector<Index> seen;
  for (const Index f : vertex_faces_[v]) {
    for (const Index w : faces_[f]) {
      if (w != v && std::find(seen.begin(), seen.end(), w) == seen.end()) seen.push_back(w);
    }
  }
  return seen.size();
}

std::size_t LevelMesh::constrained_degree(Index v) const {
  // Each constrained edge at v appears in one or two of v's faces; count distinct other endpoints.
  std::vector<Index> seen;
  for (const Index f : vertex_faces_[v]) {
    for (const Index w : faces_[f]) {
      if (w != v && is_constrained(v, w) && std::find(seen.begin(), seen.end(), w) == seen.end()) seen.push_back(w);
    }
  }
  return seen.size();
}

bool LevelMesh::ring(Index v, Ring& out) const {
  const std::vector<Index>& faces = vertex_faces_[v];
  const std::size_t n = faces.size();
  out.vertices.clear();
  out.faces.clear();
  if (n == 0) return false;
  // The fan starts at the face whose first spoke has no face before it (open fan), or anywhere (closed fan).
  std::size_t start = 0;
  std::size_t starts = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Index a = rotate_to(faces_[faces[i]], v)[1];
    const bool has_before = std::any_of(faces.begin(), faces.end(),
                                        [&](Index g) { return rotate_to(faces_[g], v)[2] == a; });
    if (!has_before) {
      start = i;
      ++starts;
    }
  }
  if (starts > 1) return false;
  out.is_open = starts == 1;
  std::size_t current = start;
  for (std::size_t step = 0; step < n; ++step) {
    const Face f = rotate_to(faces_[faces[current]], v);
    out.vertices.push_back(f[1]);
    out.faces.push_back(faces[current]);
    if (step + 1 == n) {
      if (out.is_open) {
        out.vertices.push_back(f[2]);
      } else if (f[2] != out.vertices.front()) {
        return false;
      }
      break;
    }
    const auto next = std::find_if(faces.begin(), faces.end(),
                                   [&](Index g) { return rotate_to(faces_[g], v)[1] == f[2]; });
    if (next == faces.end()) return false;
    current = static_cast<std::size_t>(next - faces.begin());
  }
  return true;
}

bool LevelMesh::edge_exists(Index a, Index b) const {
  return std::any_of(vertex_faces_[a].begin(), vertex_faces_[a].end(), [&](Index f) {
    return faces_[f][0] == b || faces_[f][1] == b || faces_[f][2] == b;
  });
}

bool LevelMesh::face_exists(Index a, Index b, Index c) const {
  return std::any_of(vertex_faces_[a].begin(), vertex_faces_[a].end(), [&](Index f) {
    const Face& g = faces_[f];
    return std::find(g.begin(), g.end(), b) != g.end() && std::find(g.begin(), g.end(), c) != g.end();
  });
}

bool LevelMesh::retriangulate_side(Index v, const Ring& ring, const Side& side, bool takes_centre,
                                   Replacement& out) const {
  const std::size_t k = ring.vertices.size();
  const std::size_t corners = side.is_open ? side.count + 1 : side.count;
  std::vector<Index> polygon(corners);
  std::vector<Vec3> points(corners);
  for (std::size_t i = 0; i < corners; ++i) {
    polygon[i] = ring.vertices[(side.first + i) % k];
    points[i] = positions_[polygon[i]];
    if (!((points[i] - positions_[v]).squaredNorm() > 0)) return false;
  }
  if (corners < 3) return false;
  const geometry::FlattenedRing flat = geometry::flatten_one_ring(positions_[v], points, side.is_open);
  if (!geometry::is_star_shaped_fan(flat.points, side.is_open)) return false;
  const std::optional<PolygonTriangles> triangles = triangulate_polygon_cdt(flat.points);
  if (!triangles) return false;

  // The new edges: diagonals, and for a half disk the side that closes it.
  auto is_side = [&](Index a, Index b) {
    return (a + 1) % corners == b || (b + 1) % corners == a;
  };
  if (side.is_open && edge_exists(polygon.front(), polygon.back())) return false;
  if (!side.is_open && corners == 3 && face_exists(polygon[0], polygon[1], polygon[2])) return false;
  Vec3 ring_normal = Vec3::Zero();
  for (std::size_t j = 0; j < side.count; ++j) {
    const Face& f = faces_[ring.faces[(side.first + j) % k]];
    ring_normal += (positions_[f[1]] - positions_[f[0]]).cross(positions_[f[2]] - positions_[f[0]]);
  }
  // Inside the normal cone: at an angle of at most max_normal_cone_degrees from the ring's normal.
  auto is_in_cone = [&](const Vec3& normal) {
    return normal.dot(ring_normal) > min_normal_cosine_ * normal.norm() * ring_normal.norm();
  };
  if (min_normal_cosine_ > 0) {
    // The surface bends too much over this ring for one flattened patch to stand for it.
    for (std::size_t j = 0; j < side.count; ++j) {
      const Face& f = faces_[ring.faces[(side.first + j) % k]];
      if (!is_in_cone((positions_[f[1]] - positions_[f[0]]).cross(positions_[f[2]] - positions_[f[0]]))) {
        return false;
      }
    }
  }
  const std::size_t first_face = out.faces.size();
  for (const auto& t : *triangles) {
    for (int e = 0; e < 3; ++e) {
      const Index a = t[e], b = t[(e + 1) % 3];
      if (!is_side(a, b) && edge_exists(polygon[a], polygon[b])) return false;
    }
    const Vec3& p0 = positions_[polygon[t[0]]];
    const Vec3 normal = (positions_[polygon[t[1]]] - p0).cross(positions_[polygon[t[2]]] - p0);
    // A triangle facing against the ring would fold the surface over (the cone is at most a half-space).
    if (!is_in_cone(normal)) return false;
    out.faces.push_back({polygon[t[0]], polygon[t[1]], polygon[t[2]]});
  }

  // Flattened position of every point to move: the centre, then the points of the side's faces.
  auto flat_of = [&](Index corner) {
    if (corner == v) return Vec2(0, 0);
    for (std::size_t i = 0; i < corners; ++i) {
      if (polygon[i] == corner) return flat.points[i];
    }
    return Vec2(0, 0);  // unreachable: every corner of a ring face is v or a ring vertex
  };
  // A feature path a - v - b is straightened onto the new edge (a, b) by arc length. z^a puts v at
  // |v - a|^α : |v - b|^α with a different α on each side of the path, which could swap neighbours along it
  // between the sides and fold both triangles at them. A boundary has one side: z^a agrees with itself there, and
  // arc length would disagree with the points inside (ALSTOM_TEST4 at 45°: 35 folds instead of 1).
  const bool is_feature_side = side.is_open && !ring.is_open;
  const Index path_a = polygon.front(), path_b = polygon.back();
  const double to_a = (positions_[v] - positions_[path_a]).norm(), to_b = (positions_[v] - positions_[path_b]).norm();
  // A degenerate ring (v on both a and b) has no position along the path: the middle, not 0 / 0.
  const double centre_along = to_a + to_b > 0 ? to_a / (to_a + to_b) : 0.5;
  // Position along a -> b of a point of face f on the spoke v - a or v - b; false if it is on neither.
  auto along_path = [&](const Face& f, const Vec3& w, double& along) {
    double wv = 0, wa = 0, wb = 0, other = 0;
    for (int m = 0; m < 3; ++m) {
      (f[m] == v ? wv : f[m] == path_a ? wa : f[m] == path_b ? wb : other) += w[m];
    }
    if (other != 0 || (wa != 0 && wb != 0)) return false;
    along = wb == 0 ? wv * centre_along : 1 - wv * (1 - centre_along);
    return true;
  };
  std::vector<std::pair<Index, Vec2>> moving;
  if (takes_centre && !(is_feature_side && place_on_path(path_a, path_b, centre_along, first_face, out, v))) {
    moving.emplace_back(v, Vec2(0, 0));
  }
  for (std::size_t j = 0; j < side.count; ++j) {
    const Index f = ring.faces[(side.first + j) % k];
    const Face& corners_of = faces_[f];
    const Vec2 a = flat_of(corners_of[0]), b = flat_of(corners_of[1]), c = flat_of(corners_of[2]);
    for (const Index p : face_points_[f]) {
      const Vec3& w = parameter_[p].barycentric;
      const int centre = corners_of[0] == v ? 0 : corners_of[1] == v ? 1 : 2;
      if (w[centre] == 0 && place_on_side(corners_of, centre, w, first_face, out, p)) continue;
      double along = 0;
      if (is_feature_side && along_path(corners_of, w, along) &&
          place_on_path(path_a, path_b, along, first_face, out, p)) {
        continue;
      }
      moving.emplace_back(p, w[0] * a + w[1] * b + w[2] * c);
    }
  }
  for (const auto& [p, q] : moving) {
    double best = -std::numeric_limits<double>::infinity();
    DomainPoint located;
    for (std::size_t t = 0; t < triangles->size(); ++t) {
      const auto& tri = (*triangles)[t];
      const Vec3 w = barycentric_2d(q, flat.points[tri[0]], flat.points[tri[1]], flat.points[tri[2]]);
      if (w.minCoeff() > best) {
        best = w.minCoeff();
        located.face = static_cast<Index>(first_face + t);
        located.barycentric = w;
      }
    }
    // The fan covers exactly the polygon, so q is inside some triangle up to rounding: clamp that away.
    located.barycentric = located.barycentric.cwiseMax(0.0);
    located.barycentric /= located.barycentric.sum();
    out.moved.emplace_back(p, located);
  }
  return true;
}

bool LevelMesh::place_on_side(const Face& old_face, int centre, const Vec3& w, std::size_t first_face,
                              Replacement& out, Index p) const {
  // The point lies on the ring side a -> b opposite the centre; that side is an edge of exactly one new face, and
  // keeping the point exactly on it (no rounding through the plane) keeps points on feature and boundary edges.
  const Index a = old_face[(centre + 1) % 3], b = old_face[(centre + 2) % 3];
  const double wa = w[(centre + 1) % 3], wb = w[(centre + 2) % 3];
  for (std::size_t t = first_face; t < out.faces.size(); ++t) {
    const Face& f = out.faces[t];
    for (int m = 0; m < 3; ++m) {
      if (f[m] != a || f[(m + 1) % 3] != b) continue;
      DomainPoint located;
      located.face = static_cast<Index>(t);
      located.barycentric[m] = wa;
      located.barycentric[(m + 1) % 3] = wb;
      out.moved.emplace_back(p, located);
      return true;
    }
  }
  return false;
}

bool LevelMesh::place_on_path(Index a, Index b, double along, std::size_t first_face, Replacement& out,
                              Index p) const {
  for (std::size_t t = first_face; t < out.faces.size(); ++t) {
    const Face& f = out.faces[t];
    const auto ia = std::find(f.begin(), f.end(), a), ib = std::find(f.begin(), f.end(), b);
    if (ia == f.end() || ib == f.end()) continue;
    DomainPoint located;
    located.face = static_cast<Index>(t);
    located.barycentric[ia - f.begin()] = 1 - along;
    located.barycentric[ib - f.begin()] = along;
    out.moved.emplace_back(p, located);
    return true;
  }
  return false;
}

bool LevelMesh::try_remove(Index v, std::vector<Index>& neighbours) {
  Ring r;
  if (!ring(v, r)) return false;
  const std::size_t k = r.vertices.size();
  std::vector<std::size_t> spokes;
  for (std::size_t j = 0; j < k; ++j) {
    if (is_constrained(v, r.vertices[j])) spokes.push_back(j);
  }
  std::vector<Side> sides;
  if (r.is_open) {
    // A boundary vertex: its two boundary edges and nothing else constrained.
    if (spokes.size() != 2 || spokes[0] != 0 || spokes[1] != k - 1) return false;
    sides.push_back({0, k - 1, true});
  } else if (spokes.empty()) {
    sides.push_back({0, k, false});
  } else if (spokes.size() == 2) {
    // On a feature path: each side of the path is flattened to its own half disk.
    sides.push_back({spokes[0], spokes[1] - spokes[0], true});
    sides.push_back({spokes[1], k - spokes[1] + spokes[0], true});
  } else {
    return false;  // a dart or a corner
  }
  Replacement replacement;
  for (std::size_t s = 0; s < sides.size(); ++s) {
    if (!retriangulate_side(v, r, sides[s], s == 0, replacement)) return false;
  }
  if (keep_triangles_in_stars_ && !keeps_triangles_in_stars(v, replacement)) return false;

  for (const Index f : r.faces) {
    face_alive_[f] = 0;
    for (const Index w : faces_[f]) {
      if (w == v) continue;
      std::vector<Index>& list = vertex_faces_[w];
      list.erase(std::remove(list.begin(), list.end(), f), list.end());
    }
    face_points_[f].clear();
    face_points_[f].shrink_to_fit();
  }
  vertex_faces_[v].clear();
  vertex_faces_[v].shrink_to_fit();
  const Index base = static_cast<Index>(faces_.size());
  for (const Face& f : replacement.faces) {
    const Index id = static_cast<Index>(faces_.size());
    faces_.push_back(f);
    face_alive_.push_back(1);
    face_points_.emplace_back();
    for (const Index w : f) vertex_faces_[w].push_back(id);
  }
  for (auto& [p, point] : replacement.moved) {
    point.face += base;
    parameter_[p] = point;
    face_points_[point.face].push_back(p);
  }
  if (sides.front().is_open) {
    const Index a = r.vertices[sides[0].first];
    const Index b = r.vertices[(sides[0].first + sides[0].count) % k];
    constrained_.erase(key(v, a));
    constrained_.erase(key(v, b));
    constrained_.insert(key(a, b));
  }
  neighbours = r.vertices;
  return true;
}

}  // namespace meshlod::maps::detail
