#pragma once

// The vertices a tiled triangulation puts on a border shared by two tiles. Both tiles compute them from the
// border's own samples and nothing else, so they agree exactly, and the tiles meet without cracks.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace meshlod::terrain_detail {

struct BorderPolyline {
  std::vector<std::size_t> kept;  ///< offsets along the border, increasing; the first and last sample always
  double max_error = 0.0;         ///< largest |height - polyline| over the valid samples
};

/// 1D greedy insertion over the samples of a border (heights[i], valid[i] or every sample valid when `valid` is
/// empty): keeps both ends, every no-data sample and every valid neighbour of one (so no polyline edge spans a
/// no-data sample), then, between consecutive kept samples, the sample farthest from the chord while that is
/// above `tolerance` (the first of equals). Precondition: heights.size() >= 2.
/// O(n * kept) worst case, O(n log n) typical.
[[nodiscard]] BorderPolyline simplify_border(std::span<const double> heights, std::span<const std::uint8_t> valid,
                                             double tolerance);

}  // namespace meshlod::terrain_detail
