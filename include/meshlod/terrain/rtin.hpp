#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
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

  /// A model for one tolerance (extract() and count_faces() accept only that one): a triangle's exact error is
  /// scanned only when cheap bounds cannot decide its split — the split is already forced by its diamond partner or
  /// its children, its hypotenuse midpoint's own error (a lower bound) is above the tolerance, or its children's
  /// bounds plus that error (an upper bound) are within it. err[] then holds, per midpoint, a value above the
  /// tolerance exactly when the exact model's is, and >= the exact error where it is not. Same mesh as the exact
  /// model at that tolerance, in a fraction of the time.
  RtinModel(const HeightField& field, const RtinBorderErrors& floors, double tolerance);

  /// err[] on the four outer lines (which include the floors given).
  [[nodiscard]] RtinBorderErrors border_errors() const;

  /// The mesh whose every triangle has an exact max vertical error <= max_error (height units), crack-free.
  /// O(output). `bound` (if not null) receives the largest err[] of the emitted triangles: the guaranteed bound.
  /// Throws InvalidInput if the model was built for another tolerance.
  [[nodiscard]] IndexedMesh extract(double max_error, double* bound = nullptr) const;

  /// Face count extract(max_error) would produce, without building it. O(output).
  [[nodiscard]] std::size_t count_faces(double max_error) const;

  [[nodiscard]] std::size_t size() const { return size_; }
  /// err[] for a grid point (0 for the corners).
  [[nodiscard]] double error_at(std::size_t x, std::size_t y) const { return errors_[y * size_ + x]; }

 private:
  RtinModel(const HeightField& field, const RtinBorderErrors& floors, std::optional<double> tolerance);
  [[nodiscard]] std::size_t border_offset(int side, std::size_t i) const;
  // The exact error of triangle a, b, c (grid points), infinite if it holds no-data.
  [[nodiscard]] double scan_error(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by,
                                  std::int64_t cx, std::int64_t cy) const;
  void check_tolerance(double max_error) const;

  const HeightField* field_;
  std::size_t size_ = 0;  // samples per side, 2^k + 1
  std::optional<double> tolerance_;  // set: a model for this tolerance only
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
