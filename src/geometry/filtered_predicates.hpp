#pragma once

// incircle() with its static floating-point filter inline, for hot loops that use only the sign (the terrain's
// vertex removal). The filter (Shewchuk's error bound; predicates.cpp's incircle() uses the same one) decides
// almost every call without a function call; the undecided rest go to the robust predicate, so the sign is always
// the exact one.
#include <cmath>

#include "meshlod/geometry/predicates.hpp"

namespace meshlod::geometry_detail {

inline constexpr double kPredicateEpsilon = 0x1p-53;  // half an ulp of 1

/// The floating-point value of incircle(a, b, c, d) in `det`, and whether its sign is certain (Shewchuk's static
/// error bound). The one home of the filter: predicates.cpp's incircle() starts with it.
inline bool incircle_filter(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d, double& det) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y();
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double alift = adx * adx + ady * ady, blift = bdx * bdx + bdy * bdy, clift = cdx * cdx + cdy * cdy;
  det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * alift +
                           (std::abs(cdxady) + std::abs(adxcdy)) * blift +
                           (std::abs(adxbdy) + std::abs(bdxady)) * clift;
  constexpr double kBound = (10.0 + 96.0 * kPredicateEpsilon) * kPredicateEpsilon;
  return det > kBound * permanent || -det > kBound * permanent;
}

/// The sign of incircle(a, b, c, d) (the value may differ in magnitude).
inline double incircle_filtered(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  double det = 0.0;
  if (incircle_filter(a, b, c, d, det)) return det;
  return incircle(a, b, c, d);
}

}  // namespace meshlod::geometry_detail
