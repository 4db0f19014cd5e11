// Cross-checks of meshlod's subdivision schemes against the reference implementations in Debian's packages:
// CGAL's Subdivision_method_3 (Loop, Catmull–Clark, Doo–Sabin, √3) and OpenMesh's uniform subdividers (Loop,
// modified butterfly, Catmull–Clark, √3). The output vertex orders differ, so vertices are matched by position
// (a bijection within 1e-9) and faces are then compared as vertex cycles through that matching, which checks the
// connectivity and the orientation too. OpenMesh's subdividers run in double: RealType = double and a double Normal
// type (LoopT accumulates in it). All CGAL and OpenMesh subdivision code of the test suite lives in this one file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/subdivision_method_3.h>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/CatmullClarkT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/LoopT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/ModifiedButterFlyT.hh>
#include <OpenMesh/Tools/Subdivider/Uniform/Sqrt3T.hh>

#include "meshlod/core/generators.hpp"
#include "meshlod/geometry/subdivision.hpp"

namespace meshlod::geometry {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
struct OpenMeshTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;  // LoopT accumulates in the Normal type
};
using OmTriMesh = OpenMesh::TriMesh_ArrayKernelT<OpenMeshTraits>;
using OmPolyMesh = OpenMesh::PolyMesh_ArrayKernelT<OpenMeshTraits>;

CgalMesh to_cgal(const IndexedMesh& mesh) {
  CgalMesh out;
  for (const Vec3& p : mesh.positions) out.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z()));
  std::vector<CgalMesh::Vertex_index> face;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    face.clear();
    for (Index v : mesh.face(f)) face.push_back(CgalMesh::Vertex_index(v));
    EXPECT_NE(out.add_face(face), CgalMesh::null_face());
  }
  return out;
}

IndexedMesh from_cgal(CgalMesh mesh) {
  mesh.collect_garbage();  // Doo–Sabin removes the old vertices; compact so that idx() counts from 0
  IndexedMesh out;
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    out.positions.emplace_back(p.x(), p.y(), p.z());
  }
  out.face_offsets.push_back(0);
  for (auto f : mesh.faces()) {
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) out.indices.push_back(v.idx());
    out.face_offsets.push_back(static_cast<Index>(out.indices.size()));
  }
  return out;
}

template <typename OmMesh>
OmMesh to_openmesh(const IndexedMesh& mesh) {
  OmMesh out;
  std::vector<typename OmMesh::VertexHandle> handles;
  for (const Vec3& p : mesh.positions) handles.push_back(out.add_vertex(typename OmMesh::Point(p.x(), p.y(), p.z())));
  std::vector<typename OmMesh::VertexHandle> face;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    face.clear();
    for (Index v : mesh.face(f)) face.push_back(handles[v]);
    out.add_face(face);
  }
  return out;
}

template <typename OmMesh>
IndexedMesh from_openmesh(const OmMesh& mesh) {
  IndexedMesh out;
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    out.positions.emplace_back(p[0], p[1], p[2]);
  }
  out.face_offsets.push_back(0);
  for (auto f : mesh.faces()) {
    for (auto v : mesh.fv_range(f)) out.indices.push_back(static_cast<Index>(v.idx()));
    out.face_offsets.push_back(static_cast<Index>(out.indices.size()));
  }
  return out;
}

/// The cycle of a face rotated to start at its smallest vertex.
std::vector<Index> canonical(std::vector<Index> cycle) {
  std::rotate(cycle.begin(), std::min_element(cycle.begin(), cycle.end()), cycle.end());
  return cycle;
}

/// Same vertices (a bijection by position within `tolerance`) and the same oriented faces.
void expect_same_mesh(const IndexedMesh& ours, const IndexedMesh& reference, double tolerance = 1e-9) {
  ASSERT_EQ(ours.vertex_count(), reference.vertex_count());
  ASSERT_EQ(ours.face_count(), reference.face_count());
  // Match by position: sort the reference by x, then search a window.
  std::vector<Index> order(reference.vertex_count());
  for (Index i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](Index a, Index b) { return reference.positions[a].x() < reference.positions[b].x(); });
  std::vector<Index> match(ours.vertex_count(), kInvalidIndex);
  std::vector<bool> taken(reference.vertex_count(), false);
  double worst = 0;
  for (Index v = 0; v < ours.vertex_count(); ++v) {
    const Vec3& p = ours.positions[v];
    auto it = std::lower_bound(order.begin(), order.end(), p.x() - tolerance,
                               [&](Index a, double x) { return reference.positions[a].x() < x; });
    double best = tolerance;
    for (; it != order.end() && reference.positions[*it].x() <= p.x() + tolerance; ++it) {
      const double d = (reference.positions[*it] - p).norm();
      if (d <= best) best = d, match[v] = *it;
    }
    ASSERT_NE(match[v], kInvalidIndex) << "vertex " << v << " at " << p.transpose() << " has no counterpart";
    ASSERT_FALSE(taken[match[v]]) << "two vertices match reference vertex " << match[v];
    taken[match[v]] = true;
    worst = std::max(worst, best);
  }
  std::vector<std::vector<Index>> a, b;
  for (std::size_t f = 0; f < ours.face_count(); ++f) {
    std::vector<Index> cycle;
    for (Index v : ours.face(f)) cycle.push_back(match[v]);
    a.push_back(canonical(cycle));
  }
  for (std::size_t f = 0; f < reference.face_count(); ++f) {
    const auto face = reference.face(f);
    b.push_back(canonical({face.begin(), face.end()}));
  }
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b) << "same positions, different faces";
}

IndexedMesh ours(IndexedMesh mesh, SubdivisionScheme scheme, int iterations) {
  subdivide(mesh, {.scheme = scheme, .iterations = iterations});
  return mesh;
}

/// A closed mesh of pentagons, quads and triangles (see test_subdivision.cpp).
IndexedMesh pentagonal_prism() {
  IndexedMesh mesh;
  for (int z = 0; z < 2; ++z) {
    for (int i = 0; i < 5; ++i) {
      const double a = 2 * M_PI * i / 5;
      mesh.positions.emplace_back(std::cos(a), std::sin(a), 1.5 * z);
    }
  }
  mesh.face_offsets.push_back(0);
  auto add = [&](std::initializer_list<Index> face) {
    mesh.indices.insert(mesh.indices.end(), face);
    mesh.face_offsets.push_back(static_cast<Index>(mesh.indices.size()));
  };
  add({4, 3, 2, 1, 0});
  add({5, 6, 7, 8, 9});
  for (Index i = 0; i < 5; ++i) {
    const Index j = (i + 1) % 5;
    if (i == 2) {
      add({i, j, j + 5});
      add({i, j + 5, i + 5});
    } else {
      add({i, j, j + 5, i + 5});
    }
  }
  return mesh;
}

/// Triangle inputs: closed with extraordinary vertices, closed and regular, open.
std::vector<std::pair<const char*, IndexedMesh>> triangle_inputs(bool with_boundary) {
  std::vector<std::pair<const char*, IndexedMesh>> inputs;
  inputs.emplace_back("icosphere", generate::icosphere(1));
  inputs.emplace_back("torus", generate::torus(9, 6));
  inputs.emplace_back("cube", generate::cube(1));
  if (with_boundary) inputs.emplace_back("grid", generate::grid(5, 4));
  return inputs;
}

TEST(SubdivisionReference, LoopMatchesCgal) {
  for (const auto& [name, input] : triangle_inputs(true)) {
    SCOPED_TRACE(name);
    CgalMesh reference = to_cgal(input);
    CGAL::Subdivision_method_3::Loop_subdivision(reference, CGAL::parameters::number_of_iterations(2));
    expect_same_mesh(ours(input, SubdivisionScheme::loop, 2), from_cgal(reference));
  }
}

TEST(SubdivisionReference, LoopMatchesOpenMesh) {
  for (const auto& [name, input] : triangle_inputs(true)) {
    SCOPED_TRACE(name);
    auto reference = to_openmesh<OmTriMesh>(input);
    OpenMesh::Subdivider::Uniform::LoopT<OmTriMesh, double> loop;
    loop.attach(reference);
    loop(2);
    loop.detach();
    expect_same_mesh(ours(input, SubdivisionScheme::loop, 2), from_openmesh(reference));
  }
}

TEST(SubdivisionReference, ButterflyMatchesOpenMesh) {
  for (const auto& [name, input] : triangle_inputs(true)) {
    SCOPED_TRACE(name);
    auto reference = to_openmesh<OmTriMesh>(input);
    OpenMesh::Subdivider::Uniform::ModifiedButterflyT<OmTriMesh, double> butterfly;
    butterfly.attach(reference);
    butterfly(2);
    butterfly.detach();
    expect_same_mesh(ours(input, SubdivisionScheme::butterfly, 2), from_openmesh(reference));
  }
}

TEST(SubdivisionReference, CatmullClarkMatchesCgalAndOpenMeshOnMixedPolygons) {
  std::vector<std::pair<const char*, IndexedMesh>> inputs;
  inputs.emplace_back("prism", pentagonal_prism());
  inputs.emplace_back("icosphere", generate::icosphere(1));
  for (const auto& [name, input] : inputs) {
    SCOPED_TRACE(name);
    const IndexedMesh result = ours(input, SubdivisionScheme::catmull_clark, 2);
    CgalMesh cgal = to_cgal(input);
    CGAL::Subdivision_method_3::CatmullClark_subdivision(cgal, CGAL::parameters::number_of_iterations(2));
    expect_same_mesh(result, from_cgal(cgal));
    auto om = to_openmesh<OmPolyMesh>(input);
    OpenMesh::Subdivider::Uniform::CatmullClarkT<OmPolyMesh, double> catmull_clark;
    catmull_clark.attach(om);
    catmull_clark(2);
    catmull_clark.detach();
    expect_same_mesh(result, from_openmesh(om));
  }
}

TEST(SubdivisionReference, DooSabinMatchesCgal) {
  std::vector<std::pair<const char*, IndexedMesh>> inputs;
  inputs.emplace_back("prism", pentagonal_prism());
  inputs.emplace_back("icosphere", generate::icosphere(1));
  inputs.emplace_back("torus", generate::torus(8, 5));
  for (const auto& [name, input] : inputs) {
    SCOPED_TRACE(name);
    CgalMesh reference = to_cgal(input);
    CGAL::Subdivision_method_3::DooSabin_subdivision(reference, CGAL::parameters::number_of_iterations(2));
    expect_same_mesh(ours(input, SubdivisionScheme::doo_sabin, 2), from_cgal(reference));
  }
}

TEST(SubdivisionReference, Sqrt3MatchesCgalAndOpenMeshOnClosedMeshes) {
  for (const auto& [name, input] : triangle_inputs(false)) {
    SCOPED_TRACE(name);
    const IndexedMesh result = ours(input, SubdivisionScheme::sqrt3, 2);
    CgalMesh cgal = to_cgal(input);
    CGAL::Subdivision_method_3::Sqrt3_subdivision(cgal, CGAL::parameters::number_of_iterations(2));
    expect_same_mesh(result, from_cgal(cgal));
    auto om = to_openmesh<OmTriMesh>(input);
    OpenMesh::Subdivider::Uniform::Sqrt3T<OmTriMesh, double> sqrt3;
    sqrt3.attach(om);
    sqrt3(2);
    sqrt3.detach();
    expect_same_mesh(result, from_openmesh(om));
  }
}

}  // namespace
}  // namespace meshlod::geometry
