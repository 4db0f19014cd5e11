// Robust orient2d / incircle: a static floating-point filter with Shewchuk's error bounds, then an exact
// evaluation with non-overlapping floating-point expansions. Exact products use fma (two_product is then two
// instructions); expansion sums use Shewchuk's fast_expansion_sum_zeroelim, which needs round-to-nearest-even
// IEEE doubles (x86-64 SSE2, AArch64).
#include "meshlod/geometry/predicates.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <initializer_list>

#include "geometry/filtered_predicates.hpp"

namespace meshlod {
namespace {

constexpr double kEpsilon = 0x1p-53;  // half an ulp of 1
constexpr double kOrientBound = (3.0 + 16.0 * kEpsilon) * kEpsilon;
constexpr double kOrient3dBound = (7.0 + 56.0 * kEpsilon) * kEpsilon;

inline void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a;
  const double av = x - bv;
  y = (a - av) + (b - bv);
}

inline void two_diff(double a, double b, double& x, double& y) {
  x = a - b;
  const double bv = a - x;
  const double av = x + bv;
  y = (a - av) + (bv - b);
}

inline void two_product(double a, double b, double& x, double& y) {
  x = a * b;
  y = std::fma(a, b, -x);
}

// An expansion: components of increasing magnitude, non-overlapping, zeros eliminated. Its value is the exact
// sum of its components and its sign is the sign of the last (largest) one.
template <std::size_t N>
struct Expansion {
  std::array<double, N> c;
  std::size_t n = 0;

  [[nodiscard]] double sign_value() const { return n == 0 ? 0.0 : c[n - 1]; }
  [[nodiscard]] double estimate() const {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) s += c[i];
    return s;
  }
};

// h = e + f (Shewchuk's fast_expansion_sum_zeroelim).
template <std::size_t NH, std::size_t NE, std::size_t NF>
void expansion_sum(const Expansion<NE>& e, const Expansion<NF>& f, Expansion<NH>& h) {
  // The caller guarantees NH >= e.n + f.n (expansion_product's accumulator is sized for its final total).
  h.n = 0;
  if (e.n == 0) {
    for (std::size_t i = 0; i < f.n; ++i) h.c[i] = f.c[i];
    h.n = f.n;
    return;
  }
  if (f.n == 0) {
    for (std::size_t i = 0; i < e.n; ++i) h.c[i] = e.c[i];
    h.n = e.n;
    return;
  }
  std::size_t ei = 0, fi = 0;
  double enow = e.c[0], fnow = f.c[0];
  double q;
  if ((fnow > enow) == (fnow > -enow)) {
    q = enow;
    enow = ++ei < e.n ? e.c[ei] : 0.0;
  } else {
    q = fnow;
    fnow = ++fi < f.n ? f.c[fi] : 0.0;
  }
  double qnew, hh;
  if (ei < e.n && fi < f.n) {
    if ((fnow > enow) == (fnow > -enow)) {
      // fast_two_sum(enow, q)
      qnew = enow + q;
      hh = q - (qnew - enow);
      enow = ++ei < e.n ? e.c[ei] : 0.0;
    } else {
      qnew = fnow + q;
      hh = q - (qnew - fnow);
      fnow = ++fi < f.n ? f.c[fi] : 0.0;
    }
    q = qnew;
    if (hh != 0.0) h.c[h.n++] = hh;
    while (ei < e.n && fi < f.n) {
      if ((fnow > enow) == (fnow > -enow)) {
        two_sum(q, enow, qnew, hh);
        enow = ++ei < e.n ? e.c[ei] : 0.0;
      } else {
        two_sum(q, fnow, qnew, hh);
        fnow = ++fi < f.n ? f.c[fi] : 0.0;
      }
      q = qnew;
      if (hh != 0.0) h.c[h.n++] = hh;
    }
  }
  while (ei < e.n) {
    two_sum(q, enow, qnew, hh);
    enow = ++ei < e.n ? e.c[ei] : 0.0;
    q = qnew;
    if (hh != 0.0) h.c[h.n++] = hh;
  }
  while (fi < f.n) {
    two_sum(q, fnow, qnew, hh);
    fnow = ++fi < f.n ? f.c[fi] : 0.0;
    q = qnew;
    if (hh != 0.0) h.c[h.n++] = hh;
  }
  if (q != 0.0 || h.n == 0) h.c[h.n++] = q;
  if (h.n == 1 && h.c[0] == 0.0) h.n = 0;
}

// h = e * b (Shewchuk's scale_expansion_zeroelim).
template <std::size_t NH, std::size_t NE>
void scale_expansion(const Expansion<NE>& e, double b, Expansion<NH>& h) {
  static_assert(NH >= 2 * NE);
  h.n = 0;
  if (e.n == 0 || b == 0.0) return;
  double q, hh;
  two_product(e.c[0], b, q, hh);
  if (hh != 0.0) h.c[h.n++] = hh;
  for (std::size_t i = 1; i < e.n; ++i) {
    double p1, p0, sum;
    two_product(e.c[i], b, p1, p0);
    two_sum(q, p0, sum, hh);
    if (hh != 0.0) h.c[h.n++] = hh;
    // fast_two_sum(p1, sum): |p1| >= |sum|
    q = p1 + sum;
    hh = sum - (q - p1);
    if (hh != 0.0) h.c[h.n++] = hh;
  }
  if (q != 0.0 || h.n == 0) h.c[h.n++] = q;
  if (h.n == 1 && h.c[0] == 0.0) h.n = 0;
}

// h = e * f, as the sum over f's components of e scaled by each.
template <std::size_t NH, std::size_t NE, std::size_t NF>
void expansion_product(const Expansion<NE>& e, const Expansion<NF>& f, Expansion<NH>& h) {
  static_assert(NH >= 2 * NE * NF);
  h.n = 0;
  Expansion<2 * NE> term;
  Expansion<NH> acc;
  for (std::size_t i = 0; i < f.n; ++i) {
    scale_expansion(e, f.c[i], term);
    expansion_sum(h, term, acc);  // acc and h are both NH: sizes are bounded by the static_assert above
    h.n = acc.n;
    for (std::size_t k = 0; k < acc.n; ++k) h.c[k] = acc.c[k];
  }
}

Expansion<2> difference(double a, double b) {
  Expansion<2> e;
  double x, y;
  two_diff(a, b, x, y);
  if (y != 0.0) e.c[e.n++] = y;
  if (x != 0.0) e.c[e.n++] = x;
  return e;
}

template <std::size_t N>
Expansion<N> negated(Expansion<N> e) {
  for (std::size_t i = 0; i < e.n; ++i) e.c[i] = -e.c[i];
  return e;
}

// Exact (a * d - b * c) for 2-component differences.
Expansion<16> det2(const Expansion<2>& a, const Expansion<2>& b, const Expansion<2>& c, const Expansion<2>& d) {
  Expansion<8> ad, bc;
  expansion_product(a, d, ad);
  expansion_product(b, c, bc);
  Expansion<16> out;
  expansion_sum(ad, negated(bc), out);
  return out;
}

// Integer coordinates of magnitude <= 2^k (grid points, as terrain uses): every difference, product and sum of the
// double formulas below is then an integer small enough to be exact (orient2d: k = 24, below 2^52; incircle: k = 11,
// differences <= 2^12, lifts <= 2^25, terms <= 2^50, sum < 2^52), so the filter's value is the exact one and the
// expansions are not needed where the filter fails (collinear and cocircular grid points, which are common).
bool all_small_integers(std::initializer_list<double> values, double limit) {
  for (double v : values) {
    if (!(std::abs(v) <= limit) || v != std::trunc(v)) return false;
  }
  return true;
}

}  // namespace

double orient2d_fast(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (a.x() - c.x()) * (b.y() - c.y()) - (a.y() - c.y()) * (b.x() - c.x());
}

double incircle_fast(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y();
  const double alift = adx * adx + ady * ady;
  const double blift = bdx * bdx + bdy * bdy;
  const double clift = cdx * cdx + cdy * cdy;
  return alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy) + clift * (adx * bdy - bdx * ady);
}

double orient2d_exact(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Expansion<16> det = det2(difference(a.x(), c.x()), difference(a.y(), c.y()), difference(b.x(), c.x()),
                                 difference(b.y(), c.y()));
  return det.sign_value();
}

double incircle_exact(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const Expansion<2> adx = difference(a.x(), d.x()), ady = difference(a.y(), d.y());
  const Expansion<2> bdx = difference(b.x(), d.x()), bdy = difference(b.y(), d.y());
  const Expansion<2> cdx = difference(c.x(), d.x()), cdy = difference(c.y(), d.y());
  auto lift = [](const Expansion<2>& dx, const Expansion<2>& dy) {
    Expansion<8> xx, yy;
    expansion_product(dx, dx, xx);
    expansion_product(dy, dy, yy);
    Expansion<16> out;
    expansion_sum(xx, yy, out);
    return out;
  };
  // det = alift * (bdx*cdy - cdx*bdy) + blift * (cdx*ady - adx*cdy) + clift * (adx*bdy - bdx*ady)
  static thread_local Expansion<512> ta, tb, tc;
  static thread_local Expansion<1024> tab;
  static thread_local Expansion<1536> total;
  expansion_product(lift(adx, ady), det2(bdx, cdx, bdy, cdy), ta);
  expansion_product(lift(bdx, bdy), det2(cdx, adx, cdy, ady), tb);
  expansion_product(lift(cdx, cdy), det2(adx, bdx, ady, bdy), tc);
  expansion_sum(ta, tb, tab);
  expansion_sum(tab, tc, total);
  return total.sign_value();
}

double orient3d_exact(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Expansion<2> adx = difference(a.x(), d.x()), ady = difference(a.y(), d.y()), adz = difference(a.z(), d.z());
  const Expansion<2> bdx = difference(b.x(), d.x()), bdy = difference(b.y(), d.y()), bdz = difference(b.z(), d.z());
  const Expansion<2> cdx = difference(c.x(), d.x()), cdy = difference(c.y(), d.y()), cdz = difference(c.z(), d.z());
  // det = adx * (bdy*cdz - bdz*cdy) + bdx * (cdy*adz - cdz*ady) + cdx * (ady*bdz - adz*bdy)
  Expansion<64> ta, tb, tc;
  Expansion<128> tab;
  Expansion<192> total;
  expansion_product(adx, det2(bdy, bdz, cdy, cdz), ta);
  expansion_product(bdx, det2(cdy, cdz, ady, adz), tb);
  expansion_product(cdx, det2(ady, adz, bdy, bdz), tc);
  expansion_sum(ta, tb, tab);
  expansion_sum(tab, tc, total);
  return total.sign_value();
}

double orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y(), adz = a.z() - d.z();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y(), bdz = b.z() - d.z();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y(), cdz = c.z() - d.z();
  const double bdycdz = bdy * cdz, bdzcdy = bdz * cdy;
  const double cdyadz = cdy * adz, cdzady = cdz * ady;
  const double adybdz = ady * bdz, adzbdy = adz * bdy;
  const double det = adx * (bdycdz - bdzcdy) + bdx * (cdyadz - cdzady) + cdx * (adybdz - adzbdy);
  const double permanent = (std::abs(bdycdz) + std::abs(bdzcdy)) * std::abs(adx) +
                           (std::abs(cdyadz) + std::abs(cdzady)) * std::abs(bdx) +
                           (std::abs(adybdz) + std::abs(adzbdy)) * std::abs(cdx);
  const double bound = kOrient3dBound * permanent;
  if (det > bound || -det > bound) return det;
  const double exact = orient3d_exact(a, b, c, d);
  if (exact == 0.0) return 0.0;
  return std::copysign(std::max(std::abs(det), std::abs(exact)), exact);
}

double orient2d(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double left = (a.x() - c.x()) * (b.y() - c.y());
  const double right = (a.y() - c.y()) * (b.x() - c.x());
  const double det = left - right;
  double detsum;
  if (left > 0.0) {
    if (right <= 0.0) return det;
    detsum = left + right;
  } else if (left < 0.0) {
    if (right >= 0.0) return det;
    detsum = -left - right;
  } else {
    return det;
  }
  if (det >= kOrientBound * detsum || -det >= kOrientBound * detsum) return det;
  if (all_small_integers({a.x(), a.y(), b.x(), b.y(), c.x(), c.y()}, 0x1p24)) return det;
  const double exact = orient2d_exact(a, b, c);
  // Keep the approximation's magnitude but the exact sign; exact zero stays zero.
  if (exact == 0.0) return 0.0;
  return std::copysign(std::max(std::abs(det), std::abs(exact)), exact);
}

double incircle(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  double det = 0.0;
  if (geometry_detail::incircle_filter(a, b, c, d, det)) return det;
  if (all_small_integers({a.x(), a.y(), b.x(), b.y(), c.x(), c.y(), d.x(), d.y()}, 0x1p11)) return det;
  const double exact = incircle_exact(a, b, c, d);
  if (exact == 0.0) return 0.0;
  return std::copysign(std::max(std::abs(det), std::abs(exact)), exact);
}

}  // namespace meshlod
