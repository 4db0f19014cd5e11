#pragma once

#include <filesystem>
#include <span>
#include <string>

#include "meshlod/io/mesh_io.hpp"

/// glTF 2.0 (.gltf JSON and .glb binary) through tinygltf. Reads every triangle primitive (mode 4, and strips and
/// fans converted to triangles) of every node of the default scene (all scenes' nodes when none is default; every
/// mesh when there are no scenes) with the node transforms applied: POSITION, NORMAL, TEXCOORD_0, COLOR_0 and
/// indices of any width; non-indexed primitives too. Primitives' materials become face_materials.
namespace meshlod {

/// Parses glTF JSON (`binary` false) or GLB. External buffers are resolved against `base_dir`; an empty base_dir
/// forbids file access (only data: URIs and the GLB chunk). Throws IoError. O(size).
[[nodiscard]] IndexedMesh read_gltf(std::span<const std::byte> data, bool binary, const std::string& name,
                                    const std::filesystem::path& base_dir, const ReadOptions& options = {});

/// Encodes a mesh as one glTF primitive (triangles; polygons are triangulated) with POSITION, NORMAL, TEXCOORD_0
/// and COLOR_0 when present, uint32 indices; `binary` selects GLB, else JSON with an embedded data: buffer.
/// Corner attributes are dropped. Precondition: check_consistent(mesh).
[[nodiscard]] std::string write_gltf(const IndexedMesh& mesh, bool binary, const WriteOptions& options = {});

}  // namespace meshlod
