#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/terrain/height_field.hpp"

/// Right-triangulated irregular network (the restricted quadtree as a bintree of right isosceles triangles:
/// von Herzen & Barr 1987, Evans et al. 2001; the structure of martini), with a true error bound.
///
///   the square (2^k + 1)^2 grid is split along a diagonal into two right triangles; a triangle (a, b, c) with
///   hypotenuse a-b and right angle c splits at m = (a + b) / 2 into (c, a, m) and (b, c, m)
///
///   build (once, bottom-up, level by level from the finest):
///     E(T)      = exact max |height - plane(T)| over every grid sample in T            (martini: only at m)
///     err[m]    = max(E(T), E(T') for the diamond partner T' sharing the hypotenuse, err[child midpoints])
///   extract(tolerance): split T (and so its partner: same m) while err[m] > tolerance
///
/// Why it is a bound: a leaf T is left unsplit only when err[m] <= tolerance, and err[m] >= E(T). Why it is
/// crack-free: the two triangles of a diamond share m and hence the decision; err[] is monotone towards the
/// root, so a split child implies a split parent (adjacent leaves differ by at most one level).
namespace meshlod {

/// err[] along the four outer lines of an RTIN grid of n samples per side, n values per line: north = row 0,
/// south = row n - 1 (both by column), west = column 0, east = column n - 1 (both by row). A tiled triangulation
/// exchanges them between neighbouring tiles: a border midpoint's diamond has one triangle in each tile.
struct RtinBorderErrors {
  enum Side { north, south, west, east };
  std::array<std::vector<double>, 4> lines;
  friend bool operator==(const RtinBorderErrors&, const RtinBorderErrors&) = default;
};

class RtinModel {
 public:
  /// Precomputes the per-midpoint errors. Precondition: a square grid of (2^k + 1)^2 samples, k >= 1, else
  /// InvalidInput (other sizes: use greedy_insertion, or HeightField::extended() to back-fill). No-data samples
  /// are excluded from the errors; a triangle holding one is split to the finest level, where those with a
  /// no-data corner are left out (holes exactly at the no-data samples). O(samples * log(samples)) time, one double per sample.
  explicit RtinModel(const HeightField& field);

  /// Like RtinModel(field), with err[] on the outer lines raised to at least `floors` before it propagates (empty
  /// lines raise nothing): the errors of the diamond halves outside this grid. Throws InvalidInput if a non-empty
  /// line does not hold size() values.
  RtinModel(const HeightField& field, const RtinBorderErrors& floors);

  /// err[] on the four outer lines (which include the floors given).
  [[nodiscard]] RtinBorderErrors border_errors() const;

  /// The mesh whose every triangle has an exact max vertical error <= max_error (height units), crack-free.
  /// O(output). `bound` (if not null) receives the largest err[] of the emitted triangles: the guaranteed bound.
  [[nodiscard]] IndexedMesh extract(double max_error, double* bound = nullptr) const;

  /// Face count extract(max_error) would produce, without building it. O(output).
  [[nodiscard]] std::size_t count_faces(double max_error) const;

  [[nodiscard]] std::size_t size() const { return size_; }
  /// err[] for a grid point (0 for the corners).
  [[nodiscard]] double error_at(std::size_t x, std::size_t y) const { return errors_[y * size_ + x]; }

 private:
  [[nodiscard]] std::size_t border_offset(int side, std::size_t i) const;

  const HeightField* field_;
  std::size_t size_ = 0;  // samples per side, 2^k + 1
  std::vector<double> errors_;
};

/// Settings of rtin_triangulate().
struct RtinSettings {
  double max_error = 0.0;  ///< height units, >= 0
};

struct RtinResult {
  IndexedMesh mesh;
  double error_bound = 0.0;  ///< guaranteed max vertical error of `mesh` (<= settings.max_error)
  double time_ms = 0.0;      ///< build + extract
};

/// RtinModel(field).extract(settings.max_error), timed. Throws like RtinModel.
[[nodiscard]] RtinResult rtin_triangulate(const HeightField& field, const RtinSettings& settings = {});

}  // namespace meshlod
