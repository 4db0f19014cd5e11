#pragma once

#include <algorithm>

#include "meshlod/core/types.hpp"

namespace meshlod {

/// A Garland–Heckbert error quadric: Q(p) = pᵀAp + 2bᵀp + c, A symmetric 3×3, stored as its 10 distinct terms in
/// double (quadric sums cancel badly in float). `weight` is the total area the quadric was built from, so that
/// Q(p) / weight is a mean squared distance (unit: length²).
struct Quadric {
  double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
  double b0 = 0, b1 = 0, b2 = 0;
  double c = 0;
  double weight = 0;

  /// The quadric of the plane n·p + d = 0 (n unit), scaled by `scale`; `weight` is stored as is.
  [[nodiscard]] static Quadric plane(const Vec3& n, double d, double scale, double weight) {
    Quadric q;
    q.a00 = scale * n.x() * n.x();
    q.a01 = scale * n.x() * n.y();
    q.a02 = scale * n.x() * n.z();
    q.a11 = scale * n.y() * n.y();
    q.a12 = scale * n.y() * n.z();
    q.a22 = scale * n.z() * n.z();
    q.b0 = scale * n.x() * d;
    q.b1 = scale * n.y() * d;
    q.b2 = scale * n.z() * d;
    q.c = scale * d * d;
    q.weight = weight;
    return q;
  }

  Quadric& operator+=(const Quadric& o) {
    a00 += o.a00, a01 += o.a01, a02 += o.a02, a11 += o.a11, a12 += o.a12, a22 += o.a22;
    b0 += o.b0, b1 += o.b1, b2 += o.b2, c += o.c, weight += o.weight;
    return *this;
  }
  [[nodiscard]] friend Quadric operator+(Quadric a, const Quadric& b) { return a += b; }

  /// Q(p), clamped at 0 (round-off can make it slightly negative). Unit: weight × length².
  [[nodiscard]] double evaluate(const Vec3& p) const {
    const double x = p.x(), y = p.y(), z = p.z();
    const double r = x * (a00 * x + 2 * (a01 * y + a02 * z + b0)) + y * (a11 * y + 2 * (a12 * z + b1)) +
                     z * (a22 * z + 2 * b2) + c;
    return r > 0 ? r : 0;
  }
  /// Q(p) / weight: a mean squared distance (length²); Q(p) when the weight is 0.
  [[nodiscard]] double mean_squared_distance(const Vec3& p) const {
    const double e = evaluate(p);
    return weight > 0 ? e / weight : e;
  }

  /// The minimiser of Q, when A is well conditioned: solves A p = −b by Cramer's rule and returns true if
  /// det(A) > `relative_epsilon` × (trace A / 3)³ (a bound on the smallest eigenvalue relative to the mean one).
  [[nodiscard]] bool minimizer(Vec3& p, double relative_epsilon = 1e-5) const {
    const double c00 = a11 * a22 - a12 * a12;
    const double c01 = a02 * a12 - a01 * a22;
    const double c02 = a01 * a12 - a02 * a11;
    const double det = a00 * c00 + a01 * c01 + a02 * c02;
    const double mean = (a00 + a11 + a22) * (1.0 / 3.0);
    if (!(det > relative_epsilon * mean * mean * mean)) return false;
    const double c11 = a00 * a22 - a02 * a02;
    const double c12 = a01 * a02 - a00 * a12;
    const double c22 = a00 * a11 - a01 * a01;
    const double inv = -1.0 / det;
    p = Vec3(inv * (c00 * b0 + c01 * b1 + c02 * b2), inv * (c01 * b0 + c11 * b1 + c12 * b2),
             inv * (c02 * b0 + c12 * b1 + c22 * b2));
    return true;
  }

  /// The minimiser of Q on the segment [p0, p1] (Q restricted to a line is a convex parabola).
  [[nodiscard]] Vec3 segment_minimizer(const Vec3& p0, const Vec3& p1) const {
    const Vec3 d = p1 - p0;
    const double ad0 = a00 * d.x() + a01 * d.y() + a02 * d.z();
    const double ad1 = a01 * d.x() + a11 * d.y() + a12 * d.z();
    const double ad2 = a02 * d.x() + a12 * d.y() + a22 * d.z();
    const double dad = ad0 * d.x() + ad1 * d.y() + ad2 * d.z();
    // d·(A p0 + b)
    const double g = ad0 * p0.x() + ad1 * p0.y() + ad2 * p0.z() + b0 * d.x() + b1 * d.y() + b2 * d.z();
    double t = 0.5;
    if (dad > 0) t = std::clamp(-g / dad, 0.0, 1.0);
    return p0 + t * d;
  }
};

}  // namespace meshlod
