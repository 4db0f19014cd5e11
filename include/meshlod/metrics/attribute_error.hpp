#pragma once

// How far a derived mesh's per-vertex attributes (normals, colours, UVs) stray from a reference's over the surface:
// the attribute counterpart of compare(), for judging attribute-aware simplification.
//
//   for each face of B: samples at its centroid and at the three points halfway from the centroid to a corner,
//                       plus every vertex of B
//     value_B <- B's attributes interpolated barycentrically at the sample (normals renormalised)
//     value_A <- A's attributes interpolated at the closest point of A (BVH query, triangle_bvh.hpp)
//     deviation <- |value_B − value_A|
//   mean: area-weighted over the face samples; max: over all samples

#include <cstddef>

#include "meshlod/core/indexed_mesh.hpp"

namespace meshlod {

/// Deviation of one attribute over the samples of B.
struct AttributeDeviation {
  double max = 0;           ///< largest deviation of a sample
  double mean = 0;          ///< area-weighted mean over the face samples
  std::size_t samples = 0;  ///< 0 when A or B lacks the attribute (max and mean then 0)
};

/// Outcome of attribute_error().
struct AttributeErrorResult {
  AttributeDeviation normal;  ///< angle between the unit normals, in degrees
  AttributeDeviation color;   ///< Euclidean distance of the RGBA colours (channels in [0, 1])
  AttributeDeviation uv;      ///< Euclidean distance of the UVs, in UV units
};

/// Measures how B's per-vertex attributes (IndexedMesh::normals, colors, uvs) deviate from A's at the closest
/// points of A (see the pseudocode above). Only attributes both meshes have are measured; corner attributes are
/// not. Polygon faces are triangulated in a copy. Throws InvalidInput when a mesh fails check_consistent() or A
/// has no face. Deterministic. O((F_B + V_B) log F_A) time, O(F_A) memory.
[[nodiscard]] AttributeErrorResult attribute_error(const IndexedMesh& a, const IndexedMesh& b);

}  // namespace meshlod
