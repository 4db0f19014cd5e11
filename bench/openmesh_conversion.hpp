#pragma once

// The conversion of an IndexedMesh (triangles) to an OpenMesh triangle mesh, shared by the benchmarks that run
// OpenMesh beside meshlod. Vertex i of the input is vertex i of the output.

#include <vector>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod::bench {

template <typename OmMesh>
OmMesh to_openmesh(const IndexedMesh& mesh) {
  OmMesh out;
  std::vector<typename OmMesh::VertexHandle> v;
  v.reserve(mesh.vertex_count());
  for (const auto& p : mesh.positions) v.push_back(out.add_vertex(typename OmMesh::Point(p.x(), p.y(), p.z())));
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const auto t = mesh.triangle(f);
    out.add_face(v[t[0]], v[t[1]], v[t[2]]);
  }
  return out;
}

}  // namespace meshlod::bench
