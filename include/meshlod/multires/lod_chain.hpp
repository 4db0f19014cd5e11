#pragma once

/// Discrete LOD chains: a few fixed levels of detail, each simplified from the previous one, each with an honest
/// bound on its distance to the input and a suggested screen size at which a renderer may switch to it.
///
///     level 0 = the input (triangulated), error 0
///     for each target k = 1..n:
///         level k = simplify(copy of level k-1) to the target (ratio of the input, face count, or error)
///         step    = compare(level k-1, level k).hausdorff                  (measured, both ways)
///         error k = error k-1 + step      (triangle inequality: a bound on the Hausdorff distance to the input)
///         an error target gets the budget target − error k-1; a step that overshoots it is retried with half
///         the simplifier's error bound (at most kErrorRetries times), else the level repeats level k-1
///     screen_coverage k = min(1, (2·r·pixel_error / (error k · viewport_height))²)
///
/// The screen coverage is the fraction of the viewport's height, squared, spanned by the input's bounding sphere
/// (radius r = half the bounding-box diagonal): the largest on-screen size at which level k's error projects to
/// at most pixel_error pixels on a viewport of viewport_height pixels, whatever the field of view. It is what
/// glTF's MSFT_screencoverage hint holds (one value per level, non-increasing).

#include <cstddef>
#include <string_view>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/simplify/simplify.hpp"

namespace meshlod {

/// What a level of the chain aims for.
struct LodTarget {
  enum class Kind {
    ratio,  ///< faces as a fraction of the input's, in (0, 1]
    faces,  ///< a face count, >= 1
    error,  ///< a bound on the Hausdorff distance to the input, relative to its bounding-box diagonal, > 0
  };
  Kind kind = Kind::ratio;
  double value = 0.5;
};

/// Parses a comma-separated list of targets: `r0.5` or a bare number in (0, 1] is a ratio, `f1000` or a bare
/// integer above 1 a face count, `e0.01` an error. Throws InvalidInput naming the bad entry. O(length).
[[nodiscard]] std::vector<LodTarget> parse_lod_targets(std::string_view text);

/// Options of build_lod_chain().
struct LodChainSettings {
  std::vector<LodTarget> targets;  ///< one per level after the input; at least one
  /// The simplification of each step; its stop rules (target_faces, target_ratio, max_error) are set per level.
  SimplifySettings simplify{};
  /// Screen-coverage hints: the tolerated projected error in pixels (> 0) on a viewport this many pixels high.
  double pixel_error = 1.0;
  double viewport_height = 1080.0;
  /// Area samples of each step's compare() (see CompareSettings::samples; 0 = its automatic count).
  std::size_t measure_samples = 0;
};

/// One level of a chain.
struct LodLevel {
  IndexedMesh mesh;
  /// Bound on the Hausdorff distance to the input: the sum of the measured steps. Relative to the input's
  /// bounding-box diagonal, and in mesh units.
  double error = 0.0;
  double error_absolute = 0.0;
  double step_error_absolute = 0.0;  ///< measured Hausdorff distance to the previous level, mesh units
  double screen_coverage = 1.0;      ///< switch to this level at or below this coverage (see the header)
  StopReason stop_reason = StopReason::target_faces;  ///< why the simplifier stopped (level 0: target_faces)
  double simplify_ms = 0.0;  ///< wall time of this level's simplification (retries included)
  double measure_ms = 0.0;   ///< wall time of this level's compare()
};

/// A chain: levels[0] is the input, face counts never increase along it and errors never decrease.
struct LodChain {
  std::vector<LodLevel> levels;
  double diagonal = 0.0;  ///< the input's bounding-box diagonal, the unit of relative errors
};

/// The number of halvings of the simplifier's error bound tried before an error level repeats the previous one.
inline constexpr int kErrorRetries = 6;

/// Builds a LOD chain. Polygon meshes are triangulated first; per-vertex attributes follow simplify().
/// Throws InvalidInput for an empty target list, a target out of its range, non-positive pixel_error or
/// viewport_height, a mesh without faces, or what simplify() rejects.
/// Complexity: one simplify() and one compare() per level.
[[nodiscard]] LodChain build_lod_chain(const IndexedMesh& input, const LodChainSettings& settings);

}  // namespace meshlod
