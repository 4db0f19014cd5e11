#include "meshlod/metrics/mesh_info.hpp"

#include <algorithm>
#include <array>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/core/mesh_measures.hpp"
#include "meshlod/core/repair.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"

namespace meshlod {
namespace {

std::size_t count_duplicate_triangles(const IndexedMesh& mesh) {
  std::vector<std::array<Index, 3>> keys(mesh.face_count());
  for (std::size_t f = 0; f < keys.size(); ++f) {
    keys[f] = mesh.triangle(f);
    std::sort(keys[f].begin(), keys[f].end());
  }
  std::sort(keys.begin(), keys.end());
  std::size_t duplicates = 0;
  for (std::size_t i = 1; i < keys.size(); ++i) duplicates += keys[i] == keys[i - 1] ? 1 : 0;
  return duplicates;
}

std::size_t count_flipped_faces(const IndexedMesh& mesh, const IndexedMesh& reference) {
  const TriangleBvh bvh(reference);
  std::size_t flipped = 0;
  Index hint = kInvalidIndex;
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto [a, b, c] = mesh.triangle(f);
    const Vec3 n = triangle_area_vector(mesh.positions[a], mesh.positions[b], mesh.positions[c]);
    if (n.squaredNorm() == 0) continue;
    const ClosestPoint closest = bvh.closest_point((mesh.positions[a] + mesh.positions[b] + mesh.positions[c]) / 3,
                                                   std::numeric_limits<double>::infinity(), hint);
    if (!closest.found()) continue;
    hint = closest.face;
    const auto [ra, rb, rc] = reference.triangle(closest.face);
    const Vec3 rn = triangle_area_vector(reference.positions[ra], reference.positions[rb], reference.positions[rc]);
    flipped += n.dot(rn) < 0 ? 1 : 0;
  }
  return flipped;
}

// A triangulation of a polygon mesh with the polygons' own topology: each polygon becomes a fan around a new centre
// vertex. χ, fans, boundaries and components are unchanged (each polygon stays a disk), and no edge between two
// input vertices is added, whereas an ear-clipping diagonal may coincide with an existing edge and fake a
// non-manifold one. Triangle faces are copied as they are. The centre vertices are the last ones.
IndexedMesh topological_triangulation(const IndexedMesh& mesh) {
  IndexedMesh out;
  out.positions = mesh.positions;
  out.indices.reserve(3 * mesh.indices.size());
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto face = mesh.face(f);
    if (face.size() == 3) {
      out.indices.insert(out.indices.end(), face.begin(), face.end());
      continue;
    }
    const auto centre = static_cast<Index>(out.positions.size());
    Vec3 sum = Vec3::Zero();
    for (const Index v : face) sum += mesh.positions[v];
    out.positions.push_back(sum / static_cast<double>(face.size()));
    for (std::size_t k = 0; k < face.size(); ++k) {
      out.indices.insert(out.indices.end(), {centre, face[k], face[(k + 1) % face.size()]});
    }
  }
  return out;
}

}  // namespace

MeshInfo mesh_info(const IndexedMesh& input, const IndexedMesh* reference) {
  check_consistent(input);
  MeshInfo info;
  info.vertices = input.vertex_count();
  info.faces = input.face_count();
  for (std::size_t f = 0; f < input.face_count(); ++f) info.polygons += input.face_size(f) > 3 ? 1 : 0;
  IndexedMesh triangulated;
  const IndexedMesh* mesh = &as_triangle_mesh(input, triangulated);
  info.triangles = mesh->face_count();
  info.bbox = mesh->bounding_box();

  // Topology of the faces that have three distinct corners; the others are reported as degenerate. Polygons are
  // counted on their own edges (see topological_triangulation), geometry below on the triangulation.
  const IndexedMesh polygon_topology = mesh == &input ? IndexedMesh{} : topological_triangulation(input);
  const IndexedMesh& topology_mesh = mesh == &input ? input : polygon_topology;
  const std::size_t centres = topology_mesh.vertex_count() - input.vertex_count();
  bool has_repeated_vertex = false;
  for (std::size_t f = 0; f < topology_mesh.face_count() && !has_repeated_vertex; ++f) {
    const auto [a, b, c] = topology_mesh.triangle(f);
    has_repeated_vertex = a == b || b == c || c == a;
  }
  IndexedMesh proper;
  if (has_repeated_vertex) {
    proper.positions = topology_mesh.positions;
    proper.indices = topology_mesh.indices;
    remove_degenerate_faces(proper);
  }
  const Connectivity topology(has_repeated_vertex ? proper : topology_mesh);
  std::size_t spokes = 0;  // edges to a polygon's centre vertex: not edges of the input
  if (centres > 0) {
    for (Index e = 0; e < topology.edge_count(); ++e) {
      const Index h = topology.edge_halfedge(e);
      spokes += std::max(topology.source(h), topology.target(h)) >= input.vertex_count() ? 1 : 0;
    }
  }
  std::size_t referenced = 0;
  for (Index v = 0; v < input.vertex_count(); ++v) referenced += topology.is_isolated(v) ? 0 : 1;
  info.unreferenced_vertices = info.vertices - referenced;
  info.edges = topology.edge_count() - spokes;
  info.components = topology.face_components().count;
  for (Index e = 0; e < topology.edge_count(); ++e) {
    info.boundary_edges += topology.is_boundary_edge(e) ? 1 : 0;  // a spoke always has two faces
    info.nonmanifold_edges += topology.is_nonmanifold_edge(e) ? 1 : 0;
    info.inconsistent_edges += topology.is_inconsistent_edge(e) ? 1 : 0;
  }
  info.boundary_loops = topology.boundary_loops().size();
  info.nonmanifold_vertices = topology.nonmanifold_vertices().size();
  info.euler_characteristic = topology.euler_characteristic();
  info.closed = info.boundary_edges == 0;
  info.manifold = info.nonmanifold_edges == 0 && info.nonmanifold_vertices == 0;
  info.oriented = info.inconsistent_edges == 0;

  const double diagonal = info.bbox.diagonal();
  const double area_epsilon = 1e-12 * diagonal * diagonal;
  for (std::size_t f = 0; f < mesh->face_count(); ++f) {
    const auto [a, b, c] = mesh->triangle(f);
    const double area = triangle_area(mesh->positions[a], mesh->positions[b], mesh->positions[c]);
    info.area += area;
    const bool repeated = a == b || b == c || c == a;
    info.degenerate_faces += (repeated || area <= area_epsilon) ? 1 : 0;
  }
  info.duplicate_faces = count_duplicate_triangles(*mesh);

  if (info.closed && info.manifold && info.oriented) {
    info.volume = signed_volume(*mesh);
    // Each closed orientable component has χ = 2 − 2g, so the total genus is C − χ/2.
    if (info.euler_characteristic % 2 == 0) {
      info.genus = static_cast<long long>(info.components) - info.euler_characteristic / 2;
    }
  }
  if (reference != nullptr) {
    IndexedMesh triangulated_reference;
    info.flipped_faces = count_flipped_faces(*mesh, as_triangle_mesh(*reference, triangulated_reference));
  }
  return info;
}

}  // namespace meshlod
