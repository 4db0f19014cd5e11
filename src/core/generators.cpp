#include "meshlod/core/generators.hpp"

#include <cmath>
#include <numbers>
#include <unordered_map>

#include "meshlod/core/error.hpp"

namespace meshlod::generate {
namespace {

constexpr double kPi = std::numbers::pi;

/// Triangulates a (u, v) parameter grid whose rows and columns wrap as asked.
void add_grid_triangles(IndexedMesh& mesh, int nu, int nv, bool wrap_u, bool wrap_v, Index base = 0) {
  const int cols = wrap_u ? nu : nu + 1;
  const int rows = wrap_v ? nv : nv + 1;
  auto id = [&](int i, int j) { return base + static_cast<Index>((j % rows) * cols + (i % cols)); };
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const Index a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      mesh.add_triangle(a, b, c);
      mesh.add_triangle(a, c, d);
    }
  }
}

void require(bool ok, const char* what) {
  if (!ok) throw InvalidInput(what);
}

/// Grid-based models must stay far below the 32-bit index range.
void require_grid_size(long long nu, long long nv, const char* what) {
  constexpr long long kMaxTriangles = 1LL << 28;
  require(2 * nu * nv <= kMaxTriangles, what);
}

}  // namespace

IndexedMesh icosphere(int level, double radius) {
  require(level >= 0 && level <= 10, "icosphere: level must be in [0, 10]");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  IndexedMesh mesh;
  mesh.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                    {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  mesh.indices = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2, 10, 7, 6, 7, 1, 8,
                  3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5, 2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
  for (int l = 0; l < level; ++l) {
    std::unordered_map<std::uint64_t, Index> midpoint;
    auto mid = [&](Index a, Index b) {
      const std::uint64_t key = (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
      auto [it, inserted] = midpoint.try_emplace(key, static_cast<Index>(mesh.positions.size()));
      if (inserted) mesh.positions.push_back((mesh.positions[a] + mesh.positions[b]) / 2);
      return it->second;
    };
    std::vector<Index> next;
    next.reserve(mesh.indices.size() * 4);
    for (std::size_t f = 0; f < mesh.face_count(); ++f) {
      const auto [a, b, c] = mesh.triangle(f);
      const Index ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
      next.insert(next.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    mesh.indices = std::move(next);
  }
  for (Vec3& p : mesh.positions) p = p.normalized() * radius;
  return mesh;
}

IndexedMesh torus(int major_segments, int minor_segments, double major_radius, double minor_radius) {
  require(major_segments >= 3 && minor_segments >= 3, "torus: segment counts must be at least 3");
  require_grid_size(major_segments, minor_segments, "torus: more than 2^28 triangles");
  IndexedMesh mesh;
  for (int j = 0; j < minor_segments; ++j) {
    const double phi = 2 * kPi * j / minor_segments;
    for (int i = 0; i < major_segments; ++i) {
      const double theta = 2 * kPi * i / major_segments;
      const double r = major_radius + minor_radius * std::cos(phi);
      mesh.positions.emplace_back(r * std::cos(theta), r * std::sin(theta), minor_radius * std::sin(phi));
    }
  }
  add_grid_triangles(mesh, major_segments, minor_segments, true, true);
  return mesh;
}

IndexedMesh grid(int nx, int ny, double sx, double sy) {
  require(nx >= 1 && ny >= 1, "grid: nx and ny must be at least 1");
  require_grid_size(nx, ny, "grid: more than 2^28 triangles");
  IndexedMesh mesh;
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) mesh.positions.emplace_back(sx * i / nx, sy * j / ny, 0.0);
  }
  add_grid_triangles(mesh, nx, ny, false, false);
  return mesh;
}

namespace {

/// Emits the boundary quads of a set of unit voxels; shared grid points are welded by their integer coordinates.
IndexedMesh voxel_surface(const std::vector<std::array<int, 3>>& voxels, double scale) {
  auto key = [](int x, int y, int z) {
    return (std::uint64_t(x + 1024) << 42) | (std::uint64_t(y + 1024) << 21) | std::uint64_t(z + 1024);
  };
  std::unordered_map<std::uint64_t, bool> filled;
  for (const auto& v : voxels) filled[key(v[0], v[1], v[2])] = true;
  std::unordered_map<std::uint64_t, Index> point_ids;
  IndexedMesh mesh;
  auto point = [&](int x, int y, int z) {
    auto [it, inserted] = point_ids.try_emplace(key(x, y, z), static_cast<Index>(mesh.positions.size()));
    if (inserted) mesh.positions.emplace_back(x * scale, y * scale, z * scale);
    return it->second;
  };
  // For each axis direction, the 4 corners of the outward face, counter-clockwise seen from outside.
  static constexpr int kDirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  static constexpr int kQuads[6][4][3] = {
      {{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}, {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}},
      {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}}, {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}},
      {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}, {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}};
  for (const auto& v : voxels) {
    for (int d = 0; d < 6; ++d) {
      if (filled.count(key(v[0] + kDirs[d][0], v[1] + kDirs[d][1], v[2] + kDirs[d][2]))) continue;
      Index q[4];
      for (int k = 0; k < 4; ++k) {
        q[k] = point(v[0] + kQuads[d][k][0], v[1] + kQuads[d][k][1], v[2] + kQuads[d][k][2]);
      }
      mesh.add_triangle(q[0], q[1], q[2]);
      mesh.add_triangle(q[0], q[2], q[3]);
    }
  }
  return mesh;
}

}  // namespace

IndexedMesh cube(int n) {
  require(n >= 1 && n <= 2048, "cube: n must be in [1, 2048]");
  IndexedMesh mesh;
  // Six n×n grids; corner and edge points are shared by welding on exact integer coordinates.
  std::unordered_map<std::uint64_t, Index> ids;
  auto point = [&](int x, int y, int z) {
    const std::uint64_t k = (std::uint64_t(x) << 42) | (std::uint64_t(y) << 21) | std::uint64_t(z);
    auto [it, inserted] = ids.try_emplace(k, static_cast<Index>(mesh.positions.size()));
    if (inserted) mesh.positions.emplace_back(double(x) / n, double(y) / n, double(z) / n);
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
          int c[4][3];
          const int uv[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
          for (int k = 0; k < 4; ++k) {
            c[k][axis] = side * n;
            c[k][(axis + 1) % 3] = uv[k][0];
            c[k][(axis + 2) % 3] = uv[k][1];
          }
          Index q[4];
          for (int k = 0; k < 4; ++k) q[k] = point(c[k][0], c[k][1], c[k][2]);
          // (axis+1, axis+2) is right-handed with the axis: counter-clockwise on the positive side.
          if (side == 1) {
            mesh.add_triangle(q[0], q[1], q[2]);
            mesh.add_triangle(q[0], q[2], q[3]);
          } else {
            mesh.add_triangle(q[0], q[2], q[1]);
            mesh.add_triangle(q[0], q[3], q[2]);
          }
        }
      }
    }
  }
  return mesh;
}

IndexedMesh holed_plate(int holes) {
  require(holes >= 0 && holes <= 1000, "holed_plate: holes must be in [0, 1000]");
  std::vector<std::array<int, 3>> voxels;
  const int length = 2 * holes + 1;
  for (int x = 0; x < length; ++x) {
    for (int y = 0; y < 3; ++y) {
      const bool is_hole = y == 1 && x % 2 == 1;
      if (!is_hole) voxels.push_back({x, y, 0});
    }
  }
  return voxel_surface(voxels, 1.0);
}

IndexedMesh trefoil(int segments, int sides) {
  require(segments >= 8 && sides >= 3, "trefoil: need at least 8 segments and 3 sides");
  require_grid_size(segments, sides, "trefoil: more than 2^28 triangles");
  auto curve = [](double t) {
    return Vec3(std::sin(t) + 2 * std::sin(2 * t), std::cos(t) - 2 * std::cos(2 * t), -std::sin(3 * t));
  };
  IndexedMesh mesh;
  for (int j = 0; j < segments; ++j) {
    const double t = 2 * kPi * j / segments;
    const Vec3 c = curve(t);
    const Vec3 tangent = (curve(t + 1e-4) - curve(t - 1e-4)).normalized();
    const Vec3 normal = tangent.cross(Vec3::UnitZ()).normalized();
    const Vec3 binormal = tangent.cross(normal);
    for (int i = 0; i < sides; ++i) {
      const double a = 2 * kPi * i / sides;
      const double r = 0.45 * (1.0 + 0.12 * std::sin(9 * t) * std::cos(3 * a));
      mesh.positions.push_back(c + r * (std::cos(a) * normal + std::sin(a) * binormal));
    }
  }
  // Parameter grid: i around the tube (columns), j along the curve (rows).
  add_grid_triangles(mesh, sides, segments, true, true);
  return mesh;
}

IndexedMesh bowtie() {
  IndexedMesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  mesh.indices = {0, 1, 2, 0, 3, 4};
  return mesh;
}

IndexedMesh edge_fan(int fins) {
  require(fins >= 1 && fins <= 10000, "edge_fan: fins must be in [1, 10000]");
  IndexedMesh mesh;
  mesh.positions = {{0, 0, 0}, {0, 0, 1}};
  for (int k = 0; k < fins; ++k) {
    const double a = 2 * kPi * k / fins;
    mesh.positions.emplace_back(std::cos(a), std::sin(a), 0.5);
    mesh.add_triangle(0, 1, static_cast<Index>(k + 2));
  }
  return mesh;
}

}  // namespace meshlod::generate
