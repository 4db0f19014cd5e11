#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "meshlod/io/mesh_io.hpp"

/// glTF 2.0 (.gltf JSON and .glb binary) through tinygltf. Reads every triangle primitive (mode 4, and strips and
/// fans converted to triangles) of every node of the default scene (all scenes' nodes when none is default; every
/// mesh when there are no scenes) with the node transforms applied: POSITION, NORMAL, TEXCOORD_0, COLOR_0 and
/// indices of any width; non-indexed primitives too. A face's material id is its primitive's material index (all
/// the file's materials are named in material_names, then "default" if some primitive has none); primitives of a
/// mesh naming the same vertex accessors share their vertices.
namespace meshlod {

/// Parses glTF JSON (`binary` false) or GLB. External buffers are resolved against `base_dir`; an empty base_dir
/// forbids file access (only data: URIs and the GLB chunk). Throws IoError. O(size).
[[nodiscard]] IndexedMesh read_gltf(std::span<const std::byte> data, bool binary, const std::string& name,
                                    const std::filesystem::path& base_dir, const ReadOptions& options = {});

/// Encodes a mesh as one glTF mesh of triangles (polygons are triangulated) with POSITION, NORMAL, TEXCOORD_0 and
/// COLOR_0 when present, uint32 indices; `binary` selects GLB, else JSON with an embedded data: buffer. Corner
/// attributes become vertices of their own (each distinct vertex/UV/normal triple), so seams survive. Face
/// materials: one primitive per used material id, in id order, all sharing the vertex accessors, and one glTF
/// material per name (named only; same name, same material); faces keep their order within a material.
/// Precondition: check_consistent(mesh).
[[nodiscard]] std::string write_gltf(const IndexedMesh& mesh, bool binary, const WriteOptions& options = {});

/// Encodes a chain of levels of detail as one glTF scene with the MSFT_lod extension: node 0 (the only scene root)
/// holds levels[0] and lists, in its MSFT_lod `ids`, one node per coarser level (levels[1..], in order, each with
/// its own mesh); node 0's extras carry MSFT_screencoverage = screen_coverage (one value per level). Each level is
/// written as write_gltf() writes a mesh. Throws InvalidInput when levels is empty or screen_coverage's size
/// differs from it. Precondition: check_consistent() of every level. O(total size).
[[nodiscard]] std::string write_gltf_lod(std::span<const IndexedMesh> levels, std::span<const double> screen_coverage,
                                         bool binary);

/// The levels of detail of a glTF file, as write_gltf_lod() stores them.
struct GltfLod {
  std::vector<IndexedMesh> levels;     ///< the root's mesh, then the meshes of its MSFT_lod ids, in order
  std::vector<double> screen_coverage;  ///< the root's extras.MSFT_screencoverage (empty when absent)
  std::vector<int> nodes;               ///< the node of each level
};

/// Reads the LOD chain of the first root node of the default scene (of the first scene when none is default)
/// that carries MSFT_lod; a file without one gives that root's mesh as the only level. Node transforms are not
/// applied (the levels share one). Throws IoError for a malformed file, a MSFT_lod id that names no node or a node
/// without a mesh. O(size).
[[nodiscard]] GltfLod read_gltf_lod(std::span<const std::byte> data, bool binary, const std::string& name,
                                    const std::filesystem::path& base_dir, const ReadOptions& options = {});

}  // namespace meshlod
