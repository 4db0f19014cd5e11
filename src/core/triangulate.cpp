// Polygon triangulation in the polygon's best-fit plane (Newell's normal): a fan for convex polygons (checked in
// O(n)), ear clipping for non-convex ones. Ear clipping is O(n^2) to O(n^3) in the worst case, so polygons of more
// than kMaxEarClipCorners corners (which no real file has, but a hostile one may) take the fan as well: a reader must
// never hang.
#include <cmath>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {
namespace {

Vec3 newell_normal(const IndexedMesh& mesh, std::span<const Index> face) {
  Vec3 n = Vec3::Zero();
  for (std::size_t i = 0; i < face.size(); ++i) {
    const Vec3& a = mesh.positions[face[i]];
    const Vec3& b = mesh.positions[face[(i + 1) % face.size()]];
    n += Vec3((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()), (a.x() - b.x()) * (a.y() + b.y()));
  }
  return n;
}

double cross2(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

bool inside_triangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0;
}

constexpr std::size_t kMaxEarClipCorners = 256;

std::vector<std::array<std::uint32_t, 3>> fan(std::size_t n) {
  std::vector<std::array<std::uint32_t, 3>> out;
  out.reserve(n - 2);
  for (std::uint32_t k = 1; k + 1 < n; ++k) out.push_back({0, k, k + 1});
  return out;
}

/// True if every turn of the closed polygon is counter-clockwise or straight.
bool is_convex(const std::vector<Vec2>& pts) {
  const std::size_t n = pts.size();
  for (std::size_t i = 0; i < n; ++i) {
    if (cross2(pts[i], pts[(i + 1) % n], pts[(i + 2) % n]) < 0) return false;
  }
  return true;
}

/// Returns triples of local corner numbers (0..n-1) covering the polygon.
std::vector<std::array<std::uint32_t, 3>> clip_ears(const std::vector<Vec2>& pts) {
  if (pts.size() > kMaxEarClipCorners || is_convex(pts)) return fan(pts.size());
  const std::size_t n = pts.size();
  std::vector<std::array<std::uint32_t, 3>> out;
  std::vector<std::uint32_t> ring(n);
  for (std::uint32_t i = 0; i < n; ++i) ring[i] = i;
  std::size_t guard = 0;
  std::size_t i = 0;
  while (ring.size() > 3 && guard < 2 * n * n) {
    ++guard;
    const std::size_t m = ring.size();
    const std::uint32_t a = ring[(i + m - 1) % m], b = ring[i % m], c = ring[(i + 1) % m];
    bool is_ear = cross2(pts[a], pts[b], pts[c]) > 0;
    for (std::size_t k = 0; is_ear && k < m; ++k) {
      const std::uint32_t q = ring[k];
      if (q != a && q != b && q != c && inside_triangle(pts[q], pts[a], pts[b], pts[c])) is_ear = false;
    }
    if (is_ear) {
      out.push_back({a, b, c});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i % m));
      guard = 0;
    } else {
      ++i;
    }
    // No ear found in a whole round (degenerate or self-intersecting polygon): fall back to a fan on what is left.
    if (guard > ring.size()) {
      for (std::size_t k = 1; k + 1 < ring.size(); ++k) out.push_back({ring[0], ring[k], ring[k + 1]});
      return out;
    }
  }
  if (ring.size() == 3) out.push_back({ring[0], ring[1], ring[2]});
  return out;
}

}  // namespace

const IndexedMesh& as_triangle_mesh(const IndexedMesh& mesh, IndexedMesh& storage) {
  if (mesh.is_triangle_mesh()) return mesh;
  storage = IndexedMesh{};
  storage.positions = mesh.positions;
  storage.indices = mesh.indices;
  storage.face_offsets = mesh.face_offsets;
  triangulate(storage);
  return storage;
}

void triangulate(IndexedMesh& mesh) {
  if (mesh.is_triangle_mesh()) return;
  const std::size_t nf = mesh.face_count();
  std::vector<Index> indices;
  indices.reserve(mesh.indices.size() * 3);
  std::vector<Index> source_corner;  // corner of the polygon mesh each new corner copies
  source_corner.reserve(indices.capacity());
  std::vector<std::int32_t> materials;
  std::vector<Vec2> local;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto face = mesh.face(f);
    const std::size_t begin = mesh.face_begin(f);
    std::vector<std::array<std::uint32_t, 3>> tris;
    if (face.size() == 3) {
      tris.push_back({0, 1, 2});
    } else {
      const Vec3 n = newell_normal(mesh, face);
      // Project onto the plane orthogonal to the dominant normal axis, keeping orientation.
      int axis = 0;
      n.cwiseAbs().maxCoeff(&axis);
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const double sign = n[axis] >= 0 ? 1.0 : -1.0;
      local.clear();
      for (Index vi : face) local.emplace_back(mesh.positions[vi][u], sign * mesh.positions[vi][v]);
      tris = clip_ears(local);
    }
    for (const auto& t : tris) {
      for (std::uint32_t k : t) {
        indices.push_back(face[k]);
        source_corner.push_back(static_cast<Index>(begin + k));
      }
      if (!mesh.face_materials.empty()) materials.push_back(mesh.face_materials[f]);
    }
  }
  auto remap_corners = [&](auto& attribute) {
    if (attribute.empty()) return;
    std::vector<Index> remapped(source_corner.size());
    for (std::size_t c = 0; c < source_corner.size(); ++c) remapped[c] = attribute.indices[source_corner[c]];
    attribute.indices = std::move(remapped);
  };
  remap_corners(mesh.corner_normals);
  remap_corners(mesh.corner_uvs);
  mesh.indices = std::move(indices);
  mesh.face_offsets.clear();
  if (!mesh.face_materials.empty()) mesh.face_materials = std::move(materials);
}

}  // namespace meshlod
