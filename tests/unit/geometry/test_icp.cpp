#include "meshlod/geometry/icp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <filesystem>
#include <iostream>
#include <random>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/geometry/kd_tree.hpp"
#include "meshlod/io/mesh_io.hpp"

namespace meshlod::geometry {
namespace {

/// A bumpy height field over [0,1]²: no symmetry, so the registration is unique.
IndexedMesh bumpy_surface(int n = 40) {
  IndexedMesh mesh = generate::grid(n, n);
  for (Vec3& p : mesh.positions) {
    p.z() = 0.15 * std::sin(5 * p.x() + 1) * std::cos(4 * p.y()) + 0.1 * p.x() * p.x() + 0.05 * std::sin(9 * p.y());
  }
  return mesh;
}

/// A rotation of 0.12·size radians and a translation of 0.07·size (the grid spacing of bumpy_surface() is 0.025).
Eigen::Isometry3d test_transform(double size = 1.0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.12 * size, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  t.translation() = size * Vec3(0.04, -0.03, 0.05);
  return t;
}

IndexedMesh transformed(IndexedMesh mesh, const Eigen::Isometry3d& t) {
  for (Vec3& p : mesh.positions) p = t * p;
  return mesh;
}

double rotation_error(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

TEST(KdTree, NearestMatchesABruteForceSearch) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> points(2000);
  for (Vec3& p : points) p = Vec3(u(rng), u(rng), 0.1 * u(rng));
  for (int i = 0; i < 50; ++i) points.push_back(points[static_cast<std::size_t>(i)]);  // duplicates
  const KdTree tree(points, 4);
  ASSERT_EQ(tree.size(), points.size());
  for (int q = 0; q < 500; ++q) {
    const Vec3 query(1.5 * u(rng), 1.5 * u(rng), u(rng));
    double best = std::numeric_limits<double>::infinity();
    for (const Vec3& p : points) best = std::min(best, (p - query).squaredNorm());
    const KdTree::Neighbour n = tree.nearest(query);
    ASSERT_NE(n.index, kInvalidIndex);
    EXPECT_EQ(n.distance_squared, best);
    EXPECT_EQ((points[n.index] - query).squaredNorm(), best);
    // A radius below the nearest distance finds nothing; one above finds the same point.
    EXPECT_EQ(tree.nearest(query, 0.99 * best).index, kInvalidIndex);
    EXPECT_EQ(tree.nearest(query, 1.01 * best).distance_squared, best);
  }
}

TEST(KdTree, EmptyAndIdenticalPointSetsAndBadInput) {
  EXPECT_EQ(KdTree(std::vector<Vec3>{}).nearest(Vec3::Zero()).index, kInvalidIndex);
  const std::vector<Vec3> same(100, Vec3(1, 2, 3));
  const KdTree tree(same);
  EXPECT_EQ(tree.nearest(Vec3(1, 2, 4)).distance_squared, 1.0);
  EXPECT_THROW(KdTree(same, 0), InvalidInput);
  EXPECT_THROW(KdTree(std::vector<Vec3>{Vec3(0, std::nan(""), 0)}), InvalidInput);
}

TEST(BestRigidTransform, RecoversARotationAndTranslationExactlyAndNeverReflects) {
  const IndexedMesh surface = bumpy_surface(8);
  const Eigen::Isometry3d t = test_transform();
  std::vector<Vec3> to;
  for (const Vec3& p : surface.positions) to.push_back(t * p);
  const Eigen::Isometry3d found = best_rigid_transform(surface.positions, to);
  EXPECT_LT(rotation_error(found, t), 1e-12);
  EXPECT_LT((found.translation() - t.translation()).norm(), 1e-12);
  // A mirror image: the best orthogonal map is a reflection, the answer must still be a rotation.
  std::vector<Vec3> mirrored;
  for (const Vec3& p : surface.positions) mirrored.emplace_back(p.x(), p.y(), -p.z());
  EXPECT_NEAR(best_rigid_transform(surface.positions, mirrored).linear().determinant(), 1.0, 1e-12);
  EXPECT_THROW((void)best_rigid_transform(std::vector<Vec3>(2), std::vector<Vec3>(2)), InvalidInput);
  EXPECT_THROW((void)best_rigid_transform(std::vector<Vec3>(4), std::vector<Vec3>(3)), InvalidInput);
}

TEST(Icp, BothMetricsRecoverAKnownTransformAndPointToPlaneNeedsFewerIterations) {
  // Small enough for point-to-point's basin: its vertex pairs lock in a local minimum once the surfaces are off by
  // more than about a grid spacing (see the next test).
  const IndexedMesh fixed = bumpy_surface();
  const Eigen::Isometry3d t = test_transform(0.25);
  const IndexedMesh moving = transformed(fixed, t.inverse());
  const IcpResult plane = icp(moving, fixed, {.metric = IcpMetric::point_to_plane, .max_iterations = 200});
  const IcpResult point = icp(moving, fixed, {.metric = IcpMetric::point_to_point, .max_iterations = 200});
  for (const IcpResult* r : {&plane, &point}) {
    SCOPED_TRACE(r == &plane ? "point-to-plane" : "point-to-point");
    EXPECT_EQ(r->stop, IcpStop::converged);
    EXPECT_LT(rotation_error(r->transform, t), 1e-7);
    EXPECT_LT((r->transform.translation() - t.translation()).norm(), 1e-7);
    EXPECT_LT(r->rms, 1e-7);
    EXPECT_EQ(r->points, fixed.vertex_count());
    EXPECT_EQ(static_cast<int>(r->history.size()), r->iterations);
  }
  EXPECT_LT(plane.iterations, point.iterations);
  // The residual falls as the iterations proceed.
  EXPECT_LT(plane.history.back().rms, plane.history.front().rms);
}

TEST(Icp, PointToPlaneRecoversAMisalignmentWherePointToPointLocksIntoALocalMinimum) {
  const IndexedMesh fixed = bumpy_surface();
  const Eigen::Isometry3d t = test_transform();
  const IndexedMesh moving = transformed(fixed, t.inverse());
  const IcpResult plane = icp(moving, fixed, {.metric = IcpMetric::point_to_plane});
  EXPECT_EQ(plane.stop, IcpStop::converged);
  EXPECT_LT(rotation_error(plane.transform, t), 1e-9);
  EXPECT_LT((plane.transform.translation() - t.translation()).norm(), 1e-9);
  const IcpResult point = icp(moving, fixed, {.metric = IcpMetric::point_to_point, .max_iterations = 200});
  EXPECT_GT(point.rms, 1e3 * plane.rms + 1e-6);
}

TEST(Icp, NoisyPartialOverlapIsRecoveredWithOutlierRejection) {
  // Moving: the left 70 % of the surface with noise and a few far outliers; fixed: the right 70 %.
  const IndexedMesh surface = bumpy_surface(60);
  IndexedMesh fixed, moving;
  fixed.positions = surface.positions;
  for (std::size_t f = 0; f < surface.face_count(); ++f) {
    const auto [a, b, c] = surface.triangle(f);
    if ((surface.positions[a].x() + surface.positions[b].x() + surface.positions[c].x()) / 3 > 0.3) {
      fixed.add_triangle(a, b, c);
    }
  }
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.002);
  const Eigen::Isometry3d t = test_transform();
  for (const Vec3& p : surface.positions) {
    if (p.x() < 0.7) moving.positions.push_back(t.inverse() * (p + Vec3(noise(rng), noise(rng), noise(rng))));
  }
  for (int i = 0; i < 20; ++i) moving.positions.push_back(Vec3(0.5, 0.5, 3.0 + i));

  const IcpResult robust = icp(moving, fixed);
  EXPECT_EQ(robust.stop, IcpStop::converged);
  EXPECT_LT(rotation_error(robust.transform, t), 2e-3);
  EXPECT_LT((robust.transform.translation() - t.translation()).norm(), 2e-3);
  EXPECT_LT(robust.inliers, robust.points);
  EXPECT_LT(robust.rms, 0.01);

  // Without rejection the overhang and the outliers pull the answer away.
  const IcpResult naive = icp(moving, fixed, {.rejection_factor = 0, .reject_boundary = false});
  EXPECT_GT(rotation_error(naive.transform, t), 5 * rotation_error(robust.transform, t));
  EXPECT_EQ(naive.inliers, naive.points);
}

TEST(Icp, ReportsTooFewPairsAndRefusesBadInput) {
  const IndexedMesh fixed = bumpy_surface(10);
  IndexedMesh far;
  far.positions = {Vec3(100, 0, 0), Vec3(100, 1, 0), Vec3(101, 0, 0)};
  const IcpResult r = icp(far, fixed, {.max_distance = 0.1});
  EXPECT_EQ(r.stop, IcpStop::too_few_pairs);
  EXPECT_EQ(r.inliers, 0u);
  EXPECT_TRUE(r.transform.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_THROW((void)icp(IndexedMesh{}, fixed), InvalidInput);
  EXPECT_THROW((void)icp(fixed, IndexedMesh{}), InvalidInput);
  EXPECT_THROW((void)icp(fixed, fixed, {.max_iterations = 0}), InvalidInput);
  EXPECT_THROW((void)icp(fixed, fixed, {.tolerance = 0}), InvalidInput);
  EXPECT_THROW((void)icp(fixed, fixed, {.rejection_factor = -1}), InvalidInput);
  IndexedMesh cloud;
  cloud.positions = fixed.positions;
  EXPECT_THROW((void)icp(fixed, cloud), InvalidInput);  // point-to-plane without faces or normals
  const IcpResult cloud_point = icp(transformed(fixed, test_transform()), cloud,
                                    {.metric = IcpMetric::point_to_point, .max_iterations = 300});
  EXPECT_LT(cloud_point.rms, 1e-6);
}

TEST(IcpRealData, ASubsampledNoisyScanIsRegisteredOntoItsSourceByBothMetrics) {
  const char* cache = std::getenv("MESHLOD_DATA_CACHE");
  if (cache == nullptr) GTEST_SKIP() << "MESHLOD_DATA_CACHE is not set";
  const std::filesystem::path path = std::filesystem::path(cache) / "cgal" / "bunny00.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is missing";
  const IndexedMesh fixed = read_mesh(path);
  const double diagonal = fixed.bounding_box().diagonal();
  // Moving: every third vertex (no exact correspondences), noise of 0.1 % of the diagonal, displaced by 6° and
  // 2 % of the diagonal.
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.1, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  t.translation() = 0.02 * diagonal * Vec3(1, -1, 0.5).normalized();
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0, 0.001 * diagonal);
  IndexedMesh moving;
  for (std::size_t v = 0; v < fixed.vertex_count(); v += 3) {
    moving.positions.push_back(t.inverse() * (fixed.positions[v] + Vec3(noise(rng), noise(rng), noise(rng))));
  }
  int iterations[2] = {0, 0};
  for (IcpMetric metric : {IcpMetric::point_to_plane, IcpMetric::point_to_point}) {
    const IcpResult r = icp(moving, fixed, {.metric = metric, .max_iterations = 300, .tolerance = 1e-7});
    const double angle = rotation_error(r.transform, t) * 180 / std::numbers::pi;
    const double shift = (r.transform.translation() - t.translation()).norm() / diagonal;
    std::cout << fmt::format("bunny00 {} moving vertices, {}: {} iterations ({}), rms {:.3e} of the diagonal, "
                             "{} inliers, rotation error {:.4f} deg, translation error {:.2e} of the diagonal, "
                             "{:.3f} s\n",
                             r.points, metric == IcpMetric::point_to_plane ? "point-to-plane" : "point-to-point",
                             r.iterations, r.stop == IcpStop::converged ? "converged" : "not converged",
                             r.rms / diagonal, r.inliers, angle, shift, r.seconds);
    EXPECT_EQ(r.stop, IcpStop::converged);
    EXPECT_LT(angle, 0.1);
    EXPECT_LT(shift, 1e-3);
    iterations[metric == IcpMetric::point_to_plane ? 0 : 1] = r.iterations;
  }
  EXPECT_LT(iterations[0], iterations[1]);
}

}  // namespace
}  // namespace meshlod::geometry
