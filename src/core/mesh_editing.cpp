#include "meshlod/core/mesh_editing.hpp"

namespace meshlod {
namespace {

template <typename T>
void remap_per_vertex(std::vector<T>& values, const std::vector<Index>& new_index, std::size_t new_count) {
  if (values.empty()) return;
  std::vector<T> out(new_count);
  std::vector<bool> written(new_count, false);
  for (std::size_t v = 0; v < values.size(); ++v) {
    const Index n = new_index[v];
    if (n != kInvalidIndex && !written[n]) {
      out[n] = values[v];
      written[n] = true;
    }
  }
  values = std::move(out);
}

template <typename T>
void keep_corners(CornerAttribute<T>& attribute, const std::vector<bool>& keep_corner) {
  if (attribute.empty()) return;
  std::size_t out = 0;
  for (std::size_t c = 0; c < keep_corner.size(); ++c) {
    if (keep_corner[c]) attribute.indices[out++] = attribute.indices[c];
  }
  attribute.indices.resize(out);
}

}  // namespace

void keep_faces(IndexedMesh& mesh, const std::vector<bool>& keep) {
  const std::size_t nf = mesh.face_count();
  std::vector<bool> keep_corner(mesh.indices.size(), false);
  std::vector<Index> offsets;
  if (!mesh.is_triangle_mesh()) offsets.push_back(0);
  std::size_t out_face = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    if (!keep[f]) continue;
    const std::size_t begin = mesh.face_begin(f), size = mesh.face_size(f);
    for (std::size_t k = 0; k < size; ++k) keep_corner[begin + k] = true;
    if (!offsets.empty()) offsets.push_back(offsets.back() + static_cast<Index>(size));
    if (!mesh.face_materials.empty()) mesh.face_materials[out_face] = mesh.face_materials[f];
    ++out_face;
  }
  keep_corners(mesh.corner_normals, keep_corner);
  keep_corners(mesh.corner_uvs, keep_corner);
  std::size_t out = 0;
  for (std::size_t c = 0; c < keep_corner.size(); ++c) {
    if (keep_corner[c]) mesh.indices[out++] = mesh.indices[c];
  }
  mesh.indices.resize(out);
  if (!mesh.face_materials.empty()) mesh.face_materials.resize(out_face);
  if (!mesh.is_triangle_mesh()) mesh.face_offsets = std::move(offsets);
}

void remap_vertices(IndexedMesh& mesh, const std::vector<Index>& new_index, std::size_t new_count) {
  remap_per_vertex(mesh.positions, new_index, new_count);
  remap_per_vertex(mesh.normals, new_index, new_count);
  remap_per_vertex(mesh.colors, new_index, new_count);
  remap_per_vertex(mesh.uvs, new_index, new_count);
  for (NamedChannel& channel : mesh.channels) remap_per_vertex(channel.values, new_index, new_count);
  for (Index& i : mesh.indices) i = new_index[i];
}

std::vector<Index> compact_vertices(IndexedMesh& mesh) {
  std::vector<Index> new_index(mesh.vertex_count(), kInvalidIndex);
  for (Index i : mesh.indices) new_index[i] = 0;
  Index next = 0;
  for (Index& n : new_index) {
    if (n != kInvalidIndex) n = next++;
  }
  remap_vertices(mesh, new_index, next);
  return new_index;
}

}  // namespace meshlod
