#pragma once

#include "meshlod/core/indexed_mesh.hpp"

/// Procedural meshes with known topology: test subjects, benchmark inputs and the CLI's built-in models.
namespace meshlod::generate {

/// Closed genus-0 sphere: the icosahedron subdivided `level` times (20·4^level triangles), projected to `radius`.
[[nodiscard]] IndexedMesh icosphere(int level, double radius = 1.0);

/// Closed genus-1 torus in the xy plane: `major_segments` × `minor_segments` quads split into triangles.
/// Preconditions: both segment counts ≥ 3.
[[nodiscard]] IndexedMesh torus(int major_segments, int minor_segments, double major_radius = 1.0,
                                double minor_radius = 0.3);

/// Open grid of nx × ny quads (2·nx·ny triangles) over [0,sx]×[0,sy] at z = 0; one boundary loop.
[[nodiscard]] IndexedMesh grid(int nx, int ny, double sx = 1.0, double sy = 1.0);

/// Closed axis-aligned box [0,1]³ with sharp edges, each side an n × n grid of quads split into triangles.
/// Precondition: 1 ≤ n ≤ 2048. The grid-based models (torus, grid, trefoil) throw InvalidInput above 2^28 triangles.
[[nodiscard]] IndexedMesh cube(int n = 1);

/// Closed surface of a voxel plate with `holes` square holes through it: a manifold of genus `holes`
/// (holes = 3 gives the classic 3-holed torus). Precondition: holes ≥ 0.
[[nodiscard]] IndexedMesh holed_plate(int holes);

/// A trefoil torus knot swept by a circle with gentle bumps: the CLI's built-in demo model, genus 1, closed.
/// About 2·segments·sides triangles.
[[nodiscard]] IndexedMesh trefoil(int segments = 400, int sides = 48);

/// Two triangles that share only a vertex (a bow-tie): one non-manifold vertex.
[[nodiscard]] IndexedMesh bowtie();

/// `fins` triangles sharing one edge: a non-manifold edge when fins ≥ 3.
[[nodiscard]] IndexedMesh edge_fan(int fins = 3);

}  // namespace meshlod::generate
