// Corner (wedge) attributes through qem and halfedge: UV seams and chart borders keep their polylines, UVs stay in
// their chart and keep their orientation, interpolated values match the surface, and attributes without seams
// leave the collapse sequence exactly as it is without attributes.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/simplify/simplify.hpp"
#include "simplify/simplify_checks.hpp"

namespace meshlod {
namespace {

constexpr double kPi = std::numbers::pi;

// A latitude–longitude unit sphere: one vertex per pole, `lon` vertices per ring; the UV seam is the meridian
// through +x (u = 0 on one side, u = 1 on the other), and each pole corner has its own u. Corner normals are the
// smooth sphere normals (no normal seam).
IndexedMesh uv_sphere(int lon, int lat) {
  IndexedMesh m;
  m.positions.emplace_back(0, 0, 1);
  for (int i = 1; i < lat; ++i) {
    const double theta = kPi * i / lat;
    for (int j = 0; j < lon; ++j) {
      const double phi = 2 * kPi * j / lon;
      m.positions.emplace_back(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    }
  }
  m.positions.emplace_back(0, 0, -1);
  const auto ring = [&](int i, int j) { return static_cast<Index>(1 + (i - 1) * lon + j % lon); };
  const Index south = static_cast<Index>(m.positions.size() - 1);
  const auto corner = [&](Index v, double u, double w) {
    m.indices.push_back(v);
    m.corner_uvs.indices.push_back(static_cast<Index>(m.corner_uvs.values.size()));
    m.corner_uvs.values.emplace_back(u, w);
  };
  for (int j = 0; j < lon; ++j) {
    const double u0 = double(j) / lon, u1 = double(j + 1) / lon, um = (j + 0.5) / lon;
    corner(0, um, 0), corner(ring(1, j), u0, 1.0 / lat), corner(ring(1, j + 1), u1, 1.0 / lat);
    for (int i = 1; i + 1 < lat; ++i) {
      const double v0 = double(i) / lat, v1 = double(i + 1) / lat;
      corner(ring(i, j), u0, v0), corner(ring(i + 1, j), u0, v1), corner(ring(i + 1, j + 1), u1, v1);
      corner(ring(i, j), u0, v0), corner(ring(i + 1, j + 1), u1, v1), corner(ring(i, j + 1), u1, v0);
    }
    corner(ring(lat - 1, j), u0, 1 - 1.0 / lat), corner(south, um, 1), corner(ring(lat - 1, j + 1), u1, 1 - 1.0 / lat);
  }
  m.corner_normals.values = m.positions;
  m.corner_normals.indices = m.indices;
  return m;
}

// The cube [-1, 1]³ with every face an n × n grid, positions shared along the cube's edges; face c is chart c of a
// 3 × 2 atlas (UV = chart origin + 0.3 × the face's own coordinates in [0, 1]²) with its flat normal per corner.
struct ChartedCube {
  IndexedMesh mesh;
  std::vector<int> chart_of_face;
  std::array<Vec3, 6> normal, axis_u, axis_v;
  static Vec2 origin(int c) { return {0.35 * (c % 3), 0.5 * (c / 3)}; }
  // The UV a point of chart c's cube face must have (the atlas map is affine on each face).
  [[nodiscard]] Vec2 uv_at(int c, const Vec3& p) const {
    return origin(c) + 0.3 * Vec2(0.5 * (p.dot(axis_u[c]) + 1), 0.5 * (p.dot(axis_v[c]) + 1));
  }
};

ChartedCube charted_cube(int n) {
  ChartedCube cube;
  IndexedMesh& m = cube.mesh;
  std::map<std::array<long, 3>, Index> vertex_at;
  const auto vertex = [&](const Vec3& p) {
    const std::array<long, 3> key{std::lround(p.x() * n), std::lround(p.y() * n), std::lround(p.z() * n)};
    const auto [it, fresh] = vertex_at.try_emplace(key, static_cast<Index>(m.positions.size()));
    if (fresh) m.positions.push_back(p);
    return it->second;
  };
  for (int c = 0; c < 6; ++c) {
    const int axis = c / 2;
    const double sign = c % 2 == 0 ? 1.0 : -1.0;
    Vec3 nrm = Vec3::Zero(), u = Vec3::Zero(), v = Vec3::Zero();
    nrm[axis] = sign;
    u[(axis + 1) % 3] = 1;
    v = nrm.cross(u);  // (u, v, n) right-handed: counter-clockwise seen from outside, positive UV area
    cube.normal[c] = nrm, cube.axis_u[c] = u, cube.axis_v[c] = v;
    const auto point = [&](int i, int j) { return Vec3(nrm + u * (2.0 * i / n - 1) + v * (2.0 * j / n - 1)); };
    const auto corner = [&](int i, int j) {
      const Vec3 p = point(i, j);
      m.indices.push_back(vertex(p));
      m.corner_uvs.indices.push_back(static_cast<Index>(m.corner_uvs.values.size()));
      m.corner_uvs.values.push_back(cube.uv_at(c, p));
      m.corner_normals.indices.push_back(static_cast<Index>(c));
    };
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        corner(i, j), corner(i + 1, j), corner(i + 1, j + 1);
        corner(i, j), corner(i + 1, j + 1), corner(i, j + 1);
        cube.chart_of_face.insert(cube.chart_of_face.end(), 2, c);
      }
    }
  }
  m.corner_normals.values.assign(cube.normal.begin(), cube.normal.end());
  return cube;
}

// The seam edges of a mesh, counted from scratch: edges whose two faces disagree on the UV or normal at both ends
// (not the edges around a pole, where only the pole's corners differ).
std::vector<std::pair<Vec3, Vec3>> seam_segments(const IndexedMesh& m) {
  struct Side {
    Index face;
    int corner_a, corner_b;
  };
  std::map<std::pair<Index, Index>, std::vector<Side>> edges;
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const Index a = m.indices[3 * f + k], b = m.indices[3 * f + (k + 1) % 3];
      const bool fwd = a < b;
      edges[{std::min(a, b), std::max(a, b)}].push_back(
          {static_cast<Index>(f), fwd ? k : (k + 1) % 3, fwd ? (k + 1) % 3 : k});
    }
  }
  const auto same = [&](std::size_t c0, std::size_t c1) {
    return m.corner_uvs.at_corner(c0) == m.corner_uvs.at_corner(c1) &&
           (m.corner_normals.empty() || m.corner_normals.at_corner(c0) == m.corner_normals.at_corner(c1));
  };
  std::vector<std::pair<Vec3, Vec3>> out;
  for (const auto& [e, sides] : edges) {
    if (sides.size() != 2) continue;
    const std::size_t f0 = 3 * sides[0].face, f1 = 3 * sides[1].face;
    if (!same(f0 + sides[0].corner_a, f1 + sides[1].corner_a) && !same(f0 + sides[0].corner_b, f1 + sides[1].corner_b)) {
      out.emplace_back(m.positions[e.first], m.positions[e.second]);
    }
  }
  return out;
}

double point_segment_distance(const Vec3& p, const std::pair<Vec3, Vec3>& s) {
  const Vec3 d = s.second - s.first;
  const double t = std::clamp((p - s.first).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (p - (s.first + t * d)).norm();
}

// One-sided Hausdorff distance from polyline set a to b, sampling each segment of a at steps + 1 points (steps = 1:
// the endpoints only).
double polyline_distance(const std::vector<std::pair<Vec3, Vec3>>& a, const std::vector<std::pair<Vec3, Vec3>>& b,
                         int steps = 8) {
  double worst = 0;
  for (const auto& s : a) {
    for (int i = 0; i <= steps; ++i) {
      const Vec3 p = s.first + (double(i) / steps) * (s.second - s.first);
      double best = std::numeric_limits<double>::infinity();
      for (const auto& t : b) best = std::min(best, point_segment_distance(p, t));
      worst = std::max(worst, best);
    }
  }
  return worst;
}

double uv_area(const IndexedMesh& m, std::size_t f) {
  const Vec2 a = m.corner_uvs.at_corner(3 * f), b = m.corner_uvs.at_corner(3 * f + 1), c = m.corner_uvs.at_corner(3 * f + 2);
  return 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
}

class SeamMethods : public ::testing::TestWithParam<SimplifyMethod> {};

TEST_P(SeamMethods, CubeChartsKeepTheirBordersDomainsAndOrientation) {
  const ChartedCube cube = charted_cube(8);
  IndexedMesh mesh = cube.mesh;
  const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_ratio = 0.1});
  check_consistent(mesh);
  ASSERT_FALSE(mesh.corner_uvs.empty());
  ASSERT_FALSE(mesh.corner_normals.empty());
  EXPECT_LT(mesh.face_count(), cube.mesh.face_count() / 4) << "the charts' interiors simplify";
  EXPECT_EQ(test::topology(mesh).euler(), 2);
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const int c = cube.chart_of_face[r.face_origin[f]];
    EXPECT_GT(uv_area(mesh, f), 0) << "face " << f << " turned over in UV (every input face is positive)";
    for (int k = 0; k < 3; ++k) {
      const Vec3& p = mesh.positions[mesh.indices[3 * f + k]];
      EXPECT_NEAR(p.dot(cube.normal[c]), 1.0, 1e-9) << "face " << f << " left its cube face";
      // The atlas map is affine on a cube face, so interpolation must reproduce it exactly.
      EXPECT_LT((mesh.corner_uvs.at_corner(3 * f + k) - cube.uv_at(c, p)).norm(), 1e-9) << "face " << f;
      EXPECT_LT((mesh.corner_normals.at_corner(3 * f + k) - cube.normal[c]).norm(), 1e-12);
    }
  }
  // The 12 cube edges are the seams: all still present, none added.
  const auto before = seam_segments(cube.mesh), after = seam_segments(mesh);
  EXPECT_LT(polyline_distance(before, after), 1e-9);
  EXPECT_LT(polyline_distance(after, before), 1e-9);
}

TEST_P(SeamMethods, SphereSeamStaysOnItsMeridianAndUvsFollowTheSurface) {
  const IndexedMesh input = uv_sphere(48, 24);
  IndexedMesh mesh = input;
  const SimplifyResult r = simplify(mesh, {.method = GetParam(), .target_ratio = 0.15});
  check_consistent(mesh);
  ASSERT_EQ(mesh.corner_uvs.indices.size(), mesh.indices.size());
  EXPECT_LE(mesh.face_count(), input.face_count() * 16 / 100);
  EXPECT_EQ(test::topology(mesh).euler(), 2);
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    EXPECT_GT(uv_area(mesh, f) * uv_area(input, r.face_origin[f]), 0) << "face " << f << " turned over in UV";
    double u_min = 1, u_max = 0;
    for (int k = 0; k < 3; ++k) {
      const Vec2 uv = mesh.corner_uvs.at_corner(3 * f + k);
      EXPECT_TRUE(uv.x() >= 0 && uv.x() <= 1 && uv.y() >= 0 && uv.y() <= 1) << "UV outside the chart";
      u_min = std::min(u_min, uv.x()), u_max = std::max(u_max, uv.x());
      const Vec3 p = mesh.positions[mesh.indices[3 * f + k]];
      const Vec3 n = mesh.corner_normals.at_corner(3 * f + k);
      EXPECT_NEAR(n.norm(), 1.0, 1e-9);
      EXPECT_GT(n.dot(p.normalized()), 0.99) << "corner normal does not follow the surface";
      EXPECT_NEAR(uv.y(), std::acos(std::clamp(p.normalized().z(), -1.0, 1.0)) / kPi, 0.03);
      if (std::abs(p.normalized().z()) < 0.95) {  // longitude is undefined near the poles
        double u = std::atan2(p.y(), p.x()) / (2 * kPi);
        if (u < 0) u += 1;
        const double d = std::abs(u - uv.x());
        EXPECT_LT(std::min(d, 1 - d), 0.03) << "corner UV does not follow the surface";
      }
    }
    EXPECT_LT(u_max - u_min, 0.5) << "face " << f << " spans the seam: a corner took the other side's u";
  }
  const auto before = seam_segments(input), after = seam_segments(mesh);
  ASSERT_FALSE(after.empty());
  // Seam vertices move only along seam edges: the output seam's vertices lie on the input seam, and its chords
  // still span it from pole to pole (Hausdorff both ways under 3 % of the diagonal, 2√3).
  EXPECT_LT(polyline_distance(after, before, 1), 1e-9);
  EXPECT_LT(polyline_distance(after, before), 0.1);
  EXPECT_LT(polyline_distance(before, after), 0.1);
  if (GetParam() == SimplifyMethod::halfedge) {
    // Input values only: every output corner's UV is one its vertex had in the input.
    std::map<Index, std::vector<Vec2>> input_uvs;
    for (std::size_t c = 0; c < input.indices.size(); ++c) input_uvs[input.indices[c]].push_back(input.corner_uvs.at_corner(c));
    for (std::size_t c = 0; c < mesh.indices.size(); ++c) {
      const auto& options = input_uvs[r.vertex_origin[mesh.indices[c]]];
      EXPECT_NE(std::find(options.begin(), options.end(), mesh.corner_uvs.at_corner(c)), options.end());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Simplify, SeamMethods, ::testing::Values(SimplifyMethod::qem, SimplifyMethod::halfedge),
                         [](const auto& param_info) { return param_info.param == SimplifyMethod::qem ? "qem" : "halfedge"; });

// Attributes that make no seam (smooth normals; one material) must not change a single collapse.
TEST(SimplifySeams, AttributesWithoutSeamsLeaveTheResultUnchanged) {
  IndexedMesh bare = uv_sphere(40, 20);
  bare.corner_uvs = {};
  bare.corner_normals = {};
  IndexedMesh attributed = uv_sphere(40, 20);
  attributed.corner_uvs = {};
  attributed.face_materials.assign(attributed.face_count(), 0);
  attributed.material_names = {"one"};
  for (const SimplifyMethod method : {SimplifyMethod::qem, SimplifyMethod::halfedge}) {
    IndexedMesh a = bare, b = attributed;
    simplify(a, {.method = method, .target_ratio = 0.1});
    simplify(b, {.method = method, .target_ratio = 0.1});
    EXPECT_EQ(a.indices, b.indices);
    ASSERT_EQ(a.positions.size(), b.positions.size());
    for (std::size_t v = 0; v < a.positions.size(); ++v) EXPECT_EQ(a.positions[v], b.positions[v]);
    ASSERT_EQ(b.corner_normals.indices.size(), b.indices.size());
  }
}

// A material border is a seam even where UVs are continuous: the two hemispheres keep their equator.
TEST(SimplifySeams, MaterialBorderKeepsItsPolyline) {
  IndexedMesh mesh = uv_sphere(32, 16);
  mesh.corner_uvs = {};
  mesh.corner_normals = {};
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    const double z = (mesh.positions[t[0]] + mesh.positions[t[1]] + mesh.positions[t[2]]).z();
    mesh.face_materials.push_back(z > 0 ? 0 : 1);
  }
  mesh.material_names = {"north", "south"};
  const IndexedMesh input = mesh;
  const SimplifyResult r = simplify(mesh, {.target_ratio = 0.1});
  EXPECT_GT(r.collapses, 0U);
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    for (const Index v : t) {
      // Every vertex of a northern face is on or above the equator (and the reverse).
      const double z = mesh.positions[v].z();
      EXPECT_TRUE(mesh.face_materials[f] == 0 ? z > -1e-9 : z < 1e-9) << "face " << f << " crossed the border";
    }
  }
  std::vector<std::pair<Vec3, Vec3>> before, after;
  const auto border = [](const IndexedMesh& m, std::vector<std::pair<Vec3, Vec3>>& out) {
    for (std::size_t f = 0; f < m.face_count(); ++f) {
      if (m.face_materials[f] != 0) continue;
      const auto t = m.triangle(f);
      for (int k = 0; k < 3; ++k) {
        const Vec3 &a = m.positions[t[k]], &b = m.positions[t[(k + 1) % 3]];
        if (std::abs(a.z()) < 1e-9 && std::abs(b.z()) < 1e-9) out.emplace_back(a, b);
      }
    }
  };
  border(input, before), border(mesh, after);
  ASSERT_FALSE(after.empty());
  EXPECT_LT(polyline_distance(after, before, 1), 1e-9);
  EXPECT_LT(polyline_distance(after, before), 0.1);
  EXPECT_LT(polyline_distance(before, after), 0.1);
}

}  // namespace
}  // namespace meshlod
