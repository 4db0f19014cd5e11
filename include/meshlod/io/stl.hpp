#pragma once

#include <span>
#include <string>

#include "meshlod/io/mesh_io.hpp"

/// Stereolithography, binary and ASCII. A file is binary when its size is 84 + 50·(triangle count in the header),
/// even if it starts with "solid" (many exporters do that); ASCII when it starts with "solid" and does not match.
/// Vertices are welded on load by exact position (+0 and -0 are equal); facet normals are ignored.
namespace meshlod {

/// Parses an STL file. Throws IoError with the line (ASCII) or byte offset (binary). O(size), expected.
[[nodiscard]] IndexedMesh read_stl(std::span<const std::byte> data, const std::string& name,
                                   const ReadOptions& options = {});

/// Encodes a triangle mesh as binary (default) or ASCII STL with facet normals computed from the positions.
/// Polygons are triangulated first. Precondition: check_consistent(mesh).
[[nodiscard]] std::string write_stl(const IndexedMesh& mesh, const WriteOptions& options = {});

}  // namespace meshlod
