// Cross-check of meshlod's explicit Laplacian smoothing against OpenMesh's JacobiLaplaceSmootherT (Debian's
// libopenmesh-dev): both take the step x ← x + ½(weighted mean of the neighbours − x) on the non-boundary vertices,
// OpenMesh with uniform weights for component Tangential_and_Normal and cotangent weights for component Normal
// (continuity C0). Vertex orders are the same (the conversion keeps indices), so positions compare one to one.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Smoother/JacobiLaplaceSmootherT.hh>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/generators.hpp"
#include "meshlod/geometry/laplacian.hpp"
#include "meshlod/geometry/smoothing.hpp"

namespace meshlod::geometry {
namespace {

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;
using OmSmoother = OpenMesh::Smoother::JacobiLaplaceSmootherT<OmMesh>;

/// OpenMesh's result of `steps` Jacobi steps of the given component on a copy of `mesh`.
std::vector<Vec3> openmesh_smooth(const IndexedMesh& mesh, OmSmoother::Component component, unsigned steps) {
  OmMesh om;
  std::vector<OmMesh::VertexHandle> v;
  for (const Vec3& p : mesh.positions) v.push_back(om.add_vertex(OmMesh::Point(p.x(), p.y(), p.z())));
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    EXPECT_TRUE(om.add_face(v[t[0]], v[t[1]], v[t[2]]).is_valid());
  }
  {
    OmSmoother smoother(om);
    smoother.initialize(component, OmSmoother::C0);
    smoother.smooth(steps);
  }
  std::vector<Vec3> out;
  for (const auto& vh : om.vertices()) {
    const auto& p = om.point(vh);
    out.emplace_back(p[0], p[1], p[2]);
  }
  return out;
}

double max_distance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, (a[i] - b[i]).norm());
  return d;
}

/// A 30 × 30 grid (boundary) with random heights: smoothing moves every interior vertex a lot.
IndexedMesh noisy_grid() {
  IndexedMesh mesh = generate::grid(30, 30);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (Vec3& p : mesh.positions) p.z() += u(rng);
  return mesh;
}

TEST(SmoothingReference, UniformLaplacianMatchesOpenMeshJacobiSmoother) {
  IndexedMesh mesh = noisy_grid();
  const std::vector<Vec3> reference = openmesh_smooth(mesh, OmSmoother::Tangential_and_Normal, 10);
  const std::vector<Vec3> input = mesh.positions;
  smooth(mesh, {.method = SmoothingMethod::laplacian, .weight = LaplacianWeight::uniform, .iterations = 10,
                .lambda = 0.5});
  EXPECT_GT(max_distance(input, mesh.positions), 0.01);  // the step did move the vertices
  EXPECT_LT(max_distance(reference, mesh.positions), 1e-12);
}

TEST(SmoothingReference, CotangentLaplacianStepMatchesOpenMeshNormalSmoother) {
  // OpenMesh computes the cotangent weights once and keeps them, meshlod at every step, so one step is compared;
  // the sphere with radial noise has no negative cotangent weight, which meshlod would clamp and OpenMesh not.
  IndexedMesh mesh = generate::icosphere(3);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.97, 1.03);
  for (Vec3& p : mesh.positions) p *= u(rng);
  const std::vector<double> w =
      edge_weights(mesh, Connectivity(mesh), LaplacianWeight::cotangent, /*clamp_negative=*/false);
  ASSERT_GT(*std::min_element(w.begin(), w.end()), 0.0);
  const std::vector<Vec3> reference = openmesh_smooth(mesh, OmSmoother::Normal, 1);
  const std::vector<Vec3> input = mesh.positions;
  smooth(mesh, {.method = SmoothingMethod::laplacian, .weight = LaplacianWeight::cotangent, .iterations = 1,
                .lambda = 0.5});
  EXPECT_GT(max_distance(input, mesh.positions), 0.005);
  EXPECT_LT(max_distance(reference, mesh.positions), 1e-12);
}

}  // namespace
}  // namespace meshlod::geometry
