#pragma once

#include <cstddef>

#include "meshlod/simplify/simplify.hpp"

namespace meshlod::detail {

/// Where the kept vertex of a collapse goes.
enum class Placement {
  optimal,   ///< the quadric minimiser (qem)
  endpoint,  ///< the kept vertex's own position (halfedge)
};

/// The stop rules resolved to counts and squared absolute errors.
struct StopRule {
  std::size_t target_faces = 0;  ///< stop before going below this many faces
  StopReason target_reason = StopReason::target_ratio;
  double max_error_absolute = 0;  ///< +inf when unset
  double diagonal = 1;            ///< input bounding-box diagonal (error unit when relative)
};

/// Fills result's stop reason and error at the end of a run that left `faces` faces: the target's reason once the
/// target is reached (unless cancelled), else `reason`; `error_absolute` in mesh units.
inline void report_stop(const StopRule& stop, std::size_t faces, StopReason reason, double error_absolute,
                        SimplifyResult& result) {
  if (faces <= stop.target_faces && reason != StopReason::cancelled) reason = stop.target_reason;
  result.stop_reason = reason;
  result.error_absolute = error_absolute;
  result.error = error_absolute / stop.diagonal;
}

/// Runs the edge-collapse engine on a triangle mesh in place: updates mesh.positions and mesh.indices, and marks
/// deleted faces by setting their three corners to kInvalidIndex (compaction is the caller's job). Fills the
/// counters, error and stop reason of `result`.
/// Preconditions: mesh is a consistent triangle mesh; settings validated; locked_vertices empty or sized V.
void collapse_edges(IndexedMesh& mesh, const SimplifySettings& settings, const StopRule& stop, Placement placement,
                    SimplifyObserver* observer, SimplifyResult& result);

}  // namespace meshlod::detail
