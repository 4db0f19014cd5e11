#pragma once

#include <array>
#include <vector>

#include "meshlod/core/connectivity.hpp"
#include "meshlod/geometry/parameterization.hpp"

/// The steps of parameterize() shared between its source files (parameterization.cpp: disk check, Tutte, LSCM;
/// parameterization_arap.cpp: ARAP).
namespace meshlod::geometry::detail {

/// What the solvers need to know about a mesh that passed the disk check.
struct DiskTopology {
  std::vector<Index> boundary;     ///< the boundary loop, interior on its left (counter-clockwise in UV)
  std::vector<bool> on_boundary;   ///< per vertex
  std::vector<bool> referenced;    ///< per vertex: used by a face
  std::size_t referenced_count = 0;
};

/// The triangle in an orthonormal frame of its plane: p0 = (0, 0), p1 on the +x axis, p2 above it, so the
/// orientation is kept. Precondition: a non-degenerate triangle.
[[nodiscard]] std::array<Vec2, 3> flatten_triangle(const Vec3& a, const Vec3& b, const Vec3& c);

/// Free-boundary LSCM; `pinned` receives the two pinned boundary vertices. Unreferenced vertices get (0, 0).
[[nodiscard]] std::vector<Vec2> lscm_uvs(const IndexedMesh& mesh, const DiskTopology& disk,
                                         std::array<Index, 2>& pinned);

struct ArapOutcome {
  int iterations = 0;
  double energy = 0;
};

/// Refines `uvs` by ARAP local/global iterations with `pinned_vertex` held in place.
ArapOutcome arap_refine(const IndexedMesh& mesh, const DiskTopology& disk, Index pinned_vertex,
                        const ParameterizationSettings& settings, std::vector<Vec2>& uvs);

}  // namespace meshlod::geometry::detail
