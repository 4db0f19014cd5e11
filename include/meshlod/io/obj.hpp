#pragma once

#include <span>
#include <string>

#include "meshlod/io/mesh_io.hpp"

/// Wavefront OBJ. Reads `v` (optionally with r g b), `vt`, `vn`, `f` with any corner form (v, v/vt, v//vn,
/// v/vt/vn; negative = relative), `usemtl`; ignores `o`, `g`, `s`, `l`, `p` and free-form geometry; warns on
/// `mtllib` (materials are kept by name only). vt/vn become corner_uvs/corner_normals so seams survive.
namespace meshlod {

/// Parses OBJ text. `name` is the path printed in errors. Throws IoError with the 1-based line. O(size).
[[nodiscard]] IndexedMesh read_obj(std::span<const std::byte> data, const std::string& name,
                                   const ReadOptions& options = {});

/// Encodes a mesh as OBJ: positions (with colors as r g b when present), corner or per-vertex uvs and normals,
/// polygons, `usemtl` runs. Precondition: check_consistent(mesh).
[[nodiscard]] std::string write_obj(const IndexedMesh& mesh, const WriteOptions& options = {});

}  // namespace meshlod
