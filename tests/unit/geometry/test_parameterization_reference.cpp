// Cross-checks of meshlod's parameterizations against CGAL's Surface_mesh_parameterization on the same meshes:
// Tutte with a circular arc-length border (Barycentric_mapping, Mean_value_coordinates, Discrete_conformal_map =
// uniform, mean-value and cotangent weights), LSCM (two pinned vertices, free boundary) and ARAP (Liu et al.,
// CGAL's λ = 1000 ≈ pure ARAP). The distortion of both results is measured by the same meshlod code. Fixed-border
// maps are the same linear system, so their figures must agree to round-off; the free-boundary maps differ in their
// pinned vertices (CGAL: extremes along the longest bounding-box axis), initialization and stopping rules, so they
// must agree within a few percent. Runs on a generated spherical cap and, with MESHLOD_DATA_CACHE, on CGAL's own
// open demo meshes (mushroom, nefertiti). Figures and times are printed for docs/GEOMETRY.md.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/ARAP_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Barycentric_mapping_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Discrete_conformal_map_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Mean_value_coordinates_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include "meshlod/core/generators.hpp"
#include "meshlod/core/mesh_editing.hpp"
#include "meshlod/geometry/parameterization.hpp"
#include "meshlod/io/mesh_io.hpp"

namespace meshlod::geometry {
namespace {

namespace SMP = CGAL::Surface_mesh_parameterization;
using Kernel = CGAL::Simple_cartesian<double>;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = CgalMesh::Vertex_index;

struct Timed {
  std::vector<Vec2> uvs;
  double seconds = 0;
};

CgalMesh to_cgal(const IndexedMesh& mesh) {
  CgalMesh out;
  for (const Vec3& p : mesh.positions) out.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z()));
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto [a, b, c] = mesh.triangle(f);
    EXPECT_NE(out.add_face(VertexIndex(a), VertexIndex(b), VertexIndex(c)), CgalMesh::null_face());
  }
  return out;
}

template <typename Parameterizer>
Timed cgal_uvs(const IndexedMesh& mesh, Parameterizer parameterizer) {
  CgalMesh cgal = to_cgal(mesh);
  auto uv_map = cgal.add_property_map<VertexIndex, Kernel::Point_2>("v:uv", Kernel::Point_2(0, 0)).first;
  const auto start = std::chrono::steady_clock::now();
  const auto border = CGAL::Polygon_mesh_processing::longest_border(cgal).first;
  const SMP::Error_code status = SMP::parameterize(cgal, parameterizer, border, uv_map);
  Timed result;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(status, SMP::OK) << SMP::get_error_message(status);
  for (VertexIndex v : cgal.vertices()) result.uvs.emplace_back(uv_map[v].x(), uv_map[v].y());
  return result;
}

/// How close meshlod's figures must be to CGAL's: `same` for the figures both minimize identically, `conformal`
/// an upper bound relative to CGAL on the angle and MIPS figures (meshlod may do better), `area` on the area figure.
struct Case {
  const char* name;
  ParameterizationSettings settings;
  double same = 0;
  double conformal = 0;
  double area = 0;
};

void compare_with_cgal(const std::string& label, const IndexedMesh& input) {
  using M = ParameterizationMethod;
  const auto tutte = [](TutteWeight w) { return ParameterizationSettings{.method = M::tutte, .weight = w}; };
  // The fixed-border maps solve the same system; ARAP converges to the same minimum from other starts; LSCM's
  // minimum depends on the pinned pair, and the farthest pair gives lower angle distortion than CGAL's extremes
  // along the longest axis on these meshes.
  const Case cases[] = {
      {"tutte uniform", tutte(TutteWeight::uniform), 1e-6, 1e-6, 1e-6},
      {"tutte mean-value", tutte(TutteWeight::mean_value), 1e-6, 1e-6, 1e-6},
      {"tutte cotangent", tutte(TutteWeight::cotangent), 1e-6, 1e-6, 1e-6},
      {"lscm", {.method = M::lscm}, 0, 0.05, 0.15},
      {"arap", {.method = M::arap}, 0.01, 0.01, 0.01},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(label + ": " + c.name);
    IndexedMesh mesh = input;
    const ParameterizationResult ours = parameterize(mesh, c.settings);
    Timed theirs;
    switch (c.settings.method) {
      case M::tutte:
        theirs = c.settings.weight == TutteWeight::uniform
                     ? cgal_uvs(input, SMP::Barycentric_mapping_parameterizer_3<CgalMesh>())
                 : c.settings.weight == TutteWeight::mean_value
                     ? cgal_uvs(input, SMP::Mean_value_coordinates_parameterizer_3<CgalMesh>())
                     : cgal_uvs(input, SMP::Discrete_conformal_map_parameterizer_3<CgalMesh>());
        break;
      case M::lscm: theirs = cgal_uvs(input, SMP::LSCM_parameterizer_3<CgalMesh>()); break;
      case M::arap: theirs = cgal_uvs(input, SMP::ARAP_parameterizer_3<CgalMesh>()); break;
    }
    const ParameterizationDistortion& a = ours.distortion;
    const ParameterizationDistortion b = measure_distortion(input, theirs.uvs);
    std::cout << fmt::format("{:<10} {:<17} meshlod: angle {:.5f} area {:.5f} mips {:.5f} flips {} {:.4f} s | "
                             "CGAL: angle {:.5f} area {:.5f} mips {:.5f} flips {} {:.4f} s\n",
                             label, c.name, a.angle_mean, a.area_mean, a.mips_energy, a.flipped_triangles, ours.seconds,
                             b.angle_mean, b.area_mean, b.mips_energy, b.flipped_triangles, theirs.seconds);
    if (c.same > 0) {
      EXPECT_NEAR(a.angle_mean, b.angle_mean, c.same * b.angle_mean);
      EXPECT_NEAR(a.mips_energy - 2, b.mips_energy - 2, c.same * (b.mips_energy - 2));
    }
    EXPECT_LE(a.angle_mean, (1 + c.conformal) * b.angle_mean);
    EXPECT_LE(a.mips_energy - 2, (1 + c.conformal) * (b.mips_energy - 2));
    EXPECT_NEAR(a.area_mean, b.area_mean, c.area * b.area_mean);
    if (c.settings.method == M::tutte) {
      EXPECT_EQ(a.flipped_triangles, b.flipped_triangles);
    }
    EXPECT_LE(a.flipped_triangles, b.flipped_triangles);
  }
}

TEST(ParameterizationReference, SameDistortionAsCgalOnASphericalCap) {
  const IndexedMesh sphere = generate::icosphere(3);
  IndexedMesh cap;
  cap.positions = sphere.positions;
  for (std::size_t f = 0; f < sphere.face_count(); ++f) {
    const auto [a, b, c] = sphere.triangle(f);
    if (sphere.positions[a].z() + sphere.positions[b].z() + sphere.positions[c].z() > 0.6) cap.add_triangle(a, b, c);
  }
  (void)compact_vertices(cap);  // CGAL's solvers size their systems by all vertices, isolated ones included
  compare_with_cgal("cap", cap);
}

TEST(ParameterizationReference, SameDistortionAsCgalOnRealDiskMeshes) {
  const char* cache = std::getenv("MESHLOD_DATA_CACHE");
  if (cache == nullptr) GTEST_SKIP() << "MESHLOD_DATA_CACHE is not set";
  for (const char* name : {"nefertiti", "mushroom"}) {
    const std::filesystem::path path = std::filesystem::path(cache) / "cgal" / (std::string(name) + ".off");
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is missing";
    compare_with_cgal(name, read_mesh(path));
  }
}

}  // namespace
}  // namespace meshlod::geometry
