#include "terrain/detail/border_polyline.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace meshlod::terrain_detail {

BorderPolyline simplify_border(std::span<const double> heights, std::span<const std::uint8_t> valid,
                               double tolerance) {
  const std::size_t n = heights.size();
  auto is_valid = [&](std::size_t i) { return valid.empty() || valid[i] != 0; };
  std::vector<std::uint8_t> keep(n, 0);
  keep[0] = keep[n - 1] = 1;
  for (std::size_t i = 0; i < n; ++i) {
    if (is_valid(i)) continue;
    keep[i] = 1;
    if (i > 0) keep[i - 1] = 1;
    if (i + 1 < n) keep[i + 1] = 1;
  }
  BorderPolyline result;
  // Between two kept samples every sample is valid, and refinement there does not depend on any other gap, so
  // splitting each gap recursively at its worst sample keeps what a global max-first insertion would.
  std::vector<std::pair<std::size_t, std::size_t>> gaps;
  std::size_t last = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (!keep[i]) continue;
    if (i - last > 1) gaps.emplace_back(last, i);
    last = i;
  }
  while (!gaps.empty()) {
    const auto [a, b] = gaps.back();
    gaps.pop_back();
    const double za = heights[a], slope = (heights[b] - za) / static_cast<double>(b - a);
    double worst = -1.0;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
      const double e = std::abs(heights[i] - (za + slope * static_cast<double>(i - a)));
      if (e > worst) {
        worst = e;
        at = i;
      }
    }
    if (worst > tolerance) {
      keep[at] = 1;
      if (b - at > 1) gaps.emplace_back(at, b);
      if (at - a > 1) gaps.emplace_back(a, at);
    } else {
      result.max_error = std::max(result.max_error, worst);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) result.kept.push_back(i);
  }
  return result;
}

}  // namespace meshlod::terrain_detail
