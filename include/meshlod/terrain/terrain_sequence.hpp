#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/terrain/height_field.hpp"

/// A continuous multiresolution terrain model: the greedy insertion sequence (the Delaunay pyramid of
/// De Floriani and Garland–Heckbert), i.e. every vertex in insertion order with the error it removed, and every
/// triangle that ever existed with the level it was born at and the level it died at.
///
///   level k (base_level() <= k <= vertex_count()) = the triangulation of the first k vertices
///   alive(t, k)  <=>  born(t) <= k < died(t)
///   triangles are stored by non-decreasing born, so level k is found in the prefix born <= k:
///   extract(k) scans that prefix once, O(k) amortised (each insertion creates O(1) triangles on average)
namespace meshlod {

class TerrainSequence {
 public:
  /// A vertex: a grid sample and its height.
  struct Vertex {
    std::uint32_t column = 0;
    std::uint32_t row = 0;
    double height = 0.0;
  };
  /// A triangle of some level: vertex ids (counter-clockwise in world x, y), and its lifetime in levels.
  struct Triangle {
    std::array<Index, 3> v{};
    std::uint32_t born = 0;
    std::uint32_t died = 0;  ///< kNever if alive at the finest level
  };
  static constexpr std::uint32_t kNever = 0xffffffffu;

  /// The grid the model was built on (size and georeference).
  std::size_t width = 0, height = 0;
  GeoReference geo;
  /// Vertices in insertion order; the first base_level() are the starting triangulation (the grid corners).
  std::vector<Vertex> vertices;
  /// Triangle records by non-decreasing born.
  std::vector<Triangle> triangles;
  /// level_error[k]: the verified max vertical error (height units) of level k, for k >= base_level();
  /// vertex k was inserted because level k's largest error was at it.
  std::vector<double> level_error;
  /// level_faces[k]: triangle count of level k.
  std::vector<std::uint32_t> level_faces;
  std::size_t base = 4;

  [[nodiscard]] std::size_t base_level() const { return base; }
  [[nodiscard]] std::size_t finest_level() const { return vertices.size(); }

  /// The coarsest level whose max error is <= max_error (the finest level if none is). O(levels).
  [[nodiscard]] std::size_t level_for_error(double max_error) const;
  /// The finest level with at most `faces` triangles (the base level if even that has more). O(log levels).
  [[nodiscard]] std::size_t level_for_faces(std::size_t faces) const;

  /// The mesh of `level`: positions in world units (geo), z = height; vertex i is vertices[i].
  /// Precondition: base_level() <= level <= finest_level(), else InvalidInput. O(level) amortised.
  [[nodiscard]] IndexedMesh extract(std::size_t level) const;

  /// Binary file ("MLTSEQ1", little-endian; layout in docs/TERRAIN.md). Throws IoError.
  void save(const std::filesystem::path& path) const;
  /// Reads a file written by save(), validating every count and index against the file size. Throws IoError.
  [[nodiscard]] static TerrainSequence load(const std::filesystem::path& path);
};

}  // namespace meshlod
