#include "meshlod/multires/multi_triangulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <array>
#include <random>
#include <set>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/mesh_info.hpp"
#include "meshlod/multires/mt_format.hpp"
#include "multires/corrupt_bytes.hpp"
#include "multires/face_sets.hpp"
#include "test_meshes.hpp"

namespace meshlod {
namespace {

using test::canonical;
using test::face_set;
using test::Tri;

// The cut's faces in input vertex ids.
std::multiset<Tri> input_faces(const MtCut& cut, const std::vector<Index>& origin) {
  std::multiset<Tri> out;
  for (std::size_t f = 0; f < cut.mesh.face_count(); ++f) {
    const Tri t = cut.mesh.triangle(f);
    out.insert(canonical({origin[cut.vertex_id[t[0]]], origin[cut.vertex_id[t[1]]], origin[cut.vertex_id[t[2]]]}));
  }
  return out;
}

// Conforming: manifold, no degenerate or duplicate face, and the input's topology and boundary loops.
void expect_conforming(const MtCut& cut, const test::KnownMesh& known, const std::string& what) {
  const MeshInfo info = mesh_info(cut.mesh);
  EXPECT_TRUE(info.manifold) << what;
  EXPECT_TRUE(info.oriented) << what;
  EXPECT_EQ(info.nonmanifold_edges, 0u) << what;
  EXPECT_EQ(info.duplicate_faces, 0u) << what;
  EXPECT_EQ(info.euler_characteristic, known.euler_characteristic) << what;
  EXPECT_EQ(info.boundary_loops, static_cast<std::size_t>(known.boundary_loops)) << what;
  EXPECT_EQ(info.components, static_cast<std::size_t>(known.components)) << what;
  EXPECT_EQ(info.closed, known.boundary_loops == 0) << what;
}

void expect_within_bound(const MtCut& cut, const IndexedMesh& input, double bound_absolute, const std::string& what) {
  EXPECT_LE(cut.error_bound_absolute, bound_absolute * (1 + 1e-12)) << what;
  const CompareResult measured = compare(input, cut.mesh, {.samples = 40000});
  EXPECT_LE(measured.hausdorff, cut.error_bound_absolute * (1 + 1e-9) + 1e-12 * measured.diagonal) << what;
}

class MultiTriangulationSuite : public ::testing::TestWithParam<test::KnownMesh> {};

TEST_P(MultiTriangulationSuite, FullCutIsTheInputAndCoarsestIsTheBase) {
  const auto& known = GetParam();
  const MultiTriangulation mt = MultiTriangulation::build(known.mesh);
  const MtCut full = mt.extract(-1.0);
  EXPECT_EQ(full.nodes_applied, mt.node_count());
  EXPECT_EQ(input_faces(full, mt.vertex_origin()), face_set(known.mesh));
  EXPECT_EQ(full.error_bound, 0.0);
  const MtCut coarsest = mt.extract(1e300);
  EXPECT_EQ(coarsest.nodes_applied, 0u);
  IndexedMesh base = known.mesh;
  simplify(base, MultiTriangulationSettings{}.simplify);
  EXPECT_EQ(coarsest.mesh.face_count(), mt.base_faces());
  EXPECT_EQ(coarsest.mesh.face_count(), base.face_count());
  // The base as positions: the same set of triangles in space.
  std::multiset<std::array<double, 9>> a, b;
  const auto add = [](std::multiset<std::array<double, 9>>& out, const IndexedMesh& m) {
    for (std::size_t f = 0; f < m.face_count(); ++f) {
      Tri t = m.triangle(f);
      std::array<Vec3, 3> p{m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]};
      int first = 0;
      for (int k = 1; k < 3; ++k) {
        if (std::lexicographical_compare(p[k].data(), p[k].data() + 3, p[first].data(), p[first].data() + 3)) first = k;
      }
      std::array<double, 9> key{};
      for (int k = 0; k < 3; ++k) {
        for (int c = 0; c < 3; ++c) key[3 * k + c] = p[(first + k) % 3][c];
      }
      out.insert(key);
    }
  };
  add(a, coarsest.mesh);
  add(b, base);
  EXPECT_EQ(a, b);
  expect_conforming(coarsest, known, "base");
}

TEST_P(MultiTriangulationSuite, UniformCutsAreConformingAndWithinTheirError) {
  const auto& known = GetParam();
  const MultiTriangulation mt = MultiTriangulation::build(known.mesh);
  std::size_t previous_faces = 0;
  for (const double error : {0.05, 0.02, 0.01, 0.005, 0.002, 0.0005}) {
    const MtCut cut = mt.extract(error);
    const std::string what = "error " + std::to_string(error);
    expect_conforming(cut, known, what);
    expect_within_bound(cut, known.mesh, error * mt.diagonal(), what);
    EXPECT_GE(cut.mesh.face_count(), previous_faces) << what;  // a smaller error never gives fewer faces
    previous_faces = cut.mesh.face_count();
  }
}

TEST_P(MultiTriangulationSuite, RandomViewCutsAreConformingAndWithinTheirBound) {
  const auto& known = GetParam();
  const MultiTriangulation mt = MultiTriangulation::build(known.mesh);
  const BoundingBox box = known.mesh.bounding_box();
  const Vec3 center = 0.5 * (box.min + box.max);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 8; ++trial) {
    const Vec3 offset = Vec3(unit(rng), unit(rng), unit(rng)).normalized() * box.diagonal() * (0.6 + 0.5 * (unit(rng) + 1));
    const MtView view{.eye = center + offset,
                      .target = center + 0.2 * box.diagonal() * Vec3(unit(rng), unit(rng), unit(rng)),
                      .fov_degrees = 30 + 20 * (unit(rng) + 1),
                      .viewport_width = 640,
                      .viewport_height = 480,
                      .pixel_error = 0.5 + 2 * (unit(rng) + 1)};
    const MtCut cut = mt.extract(view);
    const std::string what = "trial " + std::to_string(trial);
    expect_conforming(cut, known, what);
    const CompareResult measured = compare(known.mesh, cut.mesh, {.samples = 40000});
    EXPECT_LE(measured.hausdorff, cut.error_bound_absolute * (1 + 1e-9) + 1e-12 * measured.diagonal) << what;
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, MultiTriangulationSuite, ::testing::ValuesIn(test::manifold_suite()),
                         [](const auto& p) { return p.param.name; });

TEST(MultiTriangulation, ErrorsNeverGrowTowardsTheLeavesAndSpheresNest) {
  const MultiTriangulation mt = MultiTriangulation::build(generate::torus(32, 16));
  ASSERT_GT(mt.arc_count(), 0u);
  const auto& d = mt.data();
  // Through the data: a node's children are the nodes that re-point a triangle of its top. Checked via from_data,
  // which rejects growth along an arc; here errors must also be positive somewhere and zero nowhere on a torus.
  EXPECT_NO_THROW((void)MultiTriangulation::from_data(d));
  for (std::size_t w = 0; w < mt.node_count(); ++w) EXPECT_GT(mt.node_error(w), 0.0) << w;
  auto grown = d;
  // Raising a leaf-most node above its parents breaks monotonicity: rejected.
  grown.node_error.back() = 1e9;
  EXPECT_THROW((void)MultiTriangulation::from_data(grown), InvalidInput);
}

TEST(MultiTriangulation, ViewCutIsFinerNearTheEye) {
  IndexedMesh bumpy = generate::grid(24, 24);
  const BoundingBox box = bumpy.bounding_box();
  const Vec3 center = 0.5 * (box.min + box.max);
  const double size = box.diagonal();
  // A flat grid has no error anywhere: bend it so that refinement has something to do.
  for (Vec3& p : bumpy.positions) p.z() = 0.05 * size * std::sin(9 * p.x() / size) * std::cos(7 * p.y() / size);
  const MultiTriangulation bumpy_mt = MultiTriangulation::build(bumpy, {.samples_per_edge = 8});
  const Vec3 near_corner(box.min.x(), box.min.y(), 0.0);
  const MtView view{.eye = near_corner + Vec3(0, 0, 0.1 * size), .target = center, .fov_degrees = 90,
                    .viewport_width = 800, .viewport_height = 600, .pixel_error = 3.0};
  const MtCut cut = bumpy_mt.extract(view);
  std::size_t near = 0, far = 0;
  for (std::size_t f = 0; f < cut.mesh.face_count(); ++f) {
    const Tri t = cut.mesh.triangle(f);
    const Vec3 c = (cut.mesh.positions[t[0]] + cut.mesh.positions[t[1]] + cut.mesh.positions[t[2]]) / 3;
    ((c - near_corner).head<2>().norm() < (c - (2 * center - near_corner)).head<2>().norm() ? near : far)++;
  }
  EXPECT_GT(near, 2 * far) << near << " near, " << far << " far";
  EXPECT_LT(cut.mesh.face_count(), bumpy.face_count());
}

TEST(MultiTriangulation, RejectsBadSettingsAndCameras) {
  EXPECT_THROW((void)MultiTriangulation::build(generate::icosphere(1), {.simplify = {.method = SimplifyMethod::qem}}),
               InvalidInput);
  EXPECT_THROW((void)MultiTriangulation::build(generate::icosphere(1), {.samples_per_edge = 0}), InvalidInput);
  const MultiTriangulation mt = MultiTriangulation::build(generate::icosphere(2));
  EXPECT_THROW((void)mt.extract(MtView{.eye = Vec3::Zero(), .target = Vec3::Zero()}), InvalidInput);
  EXPECT_THROW((void)mt.extract(MtView{.eye = Vec3(3, 0, 0), .target = Vec3::Zero(), .fov_degrees = 180}), InvalidInput);
  EXPECT_THROW((void)mt.extract(MtView{.eye = Vec3(3, 0, 0), .target = Vec3::Zero(), .pixel_error = 0}), InvalidInput);
}

TEST(MtFormat, RoundTripGivesTheSameCuts) {
  const MultiTriangulation mt = MultiTriangulation::build(generate::torus(24, 12));
  const auto bytes = encode_multi_triangulation(mt);
  const MultiTriangulation back = decode_multi_triangulation(bytes, "t.mt");
  EXPECT_EQ(back.node_count(), mt.node_count());
  EXPECT_EQ(back.arc_count(), mt.arc_count());
  EXPECT_EQ(back.triangle_count(), mt.triangle_count());
  for (const double error : {-1.0, 0.01, 0.001}) {
    const MtCut a = mt.extract(error), b = back.extract(error);
    EXPECT_EQ(a.mesh.indices, b.mesh.indices);
    EXPECT_EQ(a.mesh.positions, b.mesh.positions);
    EXPECT_EQ(a.error_bound, b.error_bound);
  }
}

TEST(MtFormat, MalformedFilesGiveIoErrorNeverACrash) {
  const MultiTriangulation mt = MultiTriangulation::build(generate::torus(16, 8));
  const auto good = encode_multi_triangulation(mt);
  EXPECT_THROW((void)decode_multi_triangulation(std::span(good).first(30), "bad.mt"), IoError);
  EXPECT_THROW((void)decode_multi_triangulation(std::span(good).first(good.size() - 1), "bad.mt"), IoError);
  auto bad = good;
  bad[0] = std::byte{'X'};
  EXPECT_THROW((void)decode_multi_triangulation(bad, "bad.mt"), IoError);
  std::uint32_t state = 777;
  for (int trial = 0; trial < 300; ++trial) {
    bad = good;
    test::corrupt_bytes(bad, 1 + trial % 4, state);
    try {
      const MultiTriangulation m = decode_multi_triangulation(bad, "bad.mt");
      (void)m.extract(0.01);
    } catch (const IoError& e) {
      EXPECT_EQ(e.path(), "bad.mt");
    }
  }
}

}  // namespace
}  // namespace meshlod
