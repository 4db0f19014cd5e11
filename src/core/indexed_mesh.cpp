#include "meshlod/core/indexed_mesh.hpp"

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "meshlod/core/error.hpp"

namespace meshlod {

BoundingBox IndexedMesh::bounding_box() const {
  BoundingBox box;
  for (const Vec3& p : positions) box.add(p);
  return box;
}

namespace {

template <typename Container>
void check_size(const Container& c, std::size_t expected, const char* what, const char* per) {
  if (!c.empty() && c.size() != expected) {
    throw InvalidInput(fmt::format("{} has {} entries, expected one per {} ({})", what, c.size(), per, expected));
  }
}

template <typename T>
void check_corner_attribute(const CornerAttribute<T>& a, std::size_t corners, const char* what) {
  check_size(a.indices, corners, what, "corner");
  for (std::size_t c = 0; c < a.indices.size(); ++c) {
    if (a.indices[c] >= a.values.size()) {
      throw InvalidInput(fmt::format("{} index {} at corner {} is out of range (values: {})", what, a.indices[c], c,
                                     a.values.size()));
    }
  }
}

}  // namespace

void check_consistent(const IndexedMesh& mesh) {
  const std::size_t nv = mesh.vertex_count();
  for (std::size_t v = 0; v < nv; ++v) {
    if (!mesh.positions[v].allFinite()) throw InvalidInput(fmt::format("vertex {} has a non-finite coordinate", v));
  }
  if (mesh.is_triangle_mesh()) {
    if (mesh.indices.size() % 3 != 0) {
      throw InvalidInput(fmt::format("{} corners is not a multiple of 3 in a triangle mesh", mesh.indices.size()));
    }
  } else {
    if (mesh.face_offsets.front() != 0 || mesh.face_offsets.back() != mesh.indices.size()) {
      throw InvalidInput("face_offsets must start at 0 and end at the corner count");
    }
    for (std::size_t f = 0; f + 1 < mesh.face_offsets.size(); ++f) {
      if (mesh.face_offsets[f + 1] < mesh.face_offsets[f] + 3) {
        throw InvalidInput(fmt::format("face {} has fewer than 3 corners", f));
      }
    }
  }
  for (std::size_t c = 0; c < mesh.indices.size(); ++c) {
    if (mesh.indices[c] >= nv) {
      throw InvalidInput(fmt::format("corner {} refers to vertex {}, but the mesh has {} vertices", c,
                                     mesh.indices[c], nv));
    }
  }
  check_size(mesh.normals, nv, "normals", "vertex");
  check_size(mesh.colors, nv, "colors", "vertex");
  check_size(mesh.uvs, nv, "uvs", "vertex");
  for (const NamedChannel& channel : mesh.channels) check_size(channel.values, nv, channel.name.c_str(), "vertex");
  check_corner_attribute(mesh.corner_normals, mesh.indices.size(), "corner_normals");
  check_corner_attribute(mesh.corner_uvs, mesh.indices.size(), "corner_uvs");
  check_size(mesh.face_materials, mesh.face_count(), "face_materials", "face");
  for (std::size_t f = 0; f < mesh.face_materials.size(); ++f) {
    const auto m = mesh.face_materials[f];
    if (m < 0 || static_cast<std::size_t>(m) >= mesh.material_names.size()) {
      throw InvalidInput(fmt::format("face {} has material {}, but {} materials are named", f, m,
                                     mesh.material_names.size()));
    }
  }
}

}  // namespace meshlod
