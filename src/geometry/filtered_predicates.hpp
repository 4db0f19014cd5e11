#pragma once

// incircle() with its static floating-point filter inline, for hot loops that use only the sign (the terrain's
// vertex removal). The filter (Shewchuk's error bound, as in predicates.cpp) decides almost every call without a
// function call; the undecided rest go to the robust predicate, so the sign is always the exact one.
#include <cmath>

#include "meshlod/geometry/predicates.hpp"

namespace meshlod::geometry_detail {

inline constexpr double kPredicateEpsilon = 0x1p-53;  // half an ulp of 1

/// The sign of incircle(a, b, c, d) (the value may differ in magnitude).
inline double incircle_filtered(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y();
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double alift = adx * adx + ady * ady, blift = bdx * bdx + bdy * bdy, clift = cdx * cdx + cdy * cdy;
  const double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) + clift * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * alift +
                           (std::abs(cdxady) + std::abs(adxcdy)) * blift +
                           (std::abs(adxbdy) + std::abs(bdxady)) * clift;
  constexpr double kBound = (10.0 + 96.0 * kPredicateEpsilon) * kPredicateEpsilon;
  if (det > kBound * permanent || -det > kBound * permanent) return det;
  return incircle(a, b, c, d);
}

}  // namespace meshlod::geometry_detail
