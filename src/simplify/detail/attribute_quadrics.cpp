#include "simplify/detail/attribute_quadrics.hpp"

#include <algorithm>
#include <cmath>

namespace meshlod::detail {

void AttributeQuadrics::build(const IndexedMesh& mesh, const SimplifySettings& settings,
                              std::span<const Index> vertex_old, double diagonal) {
  groups_.clear();
  channels_ = 0;
  const auto add_group = [&](Kind kind, int size, double weight) {
    groups_.push_back({kind, channels_, size, weight * diagonal});
    channels_ += size;
  };
  if (settings.normal_weight > 0 && !mesh.normals.empty()) add_group(Kind::normal, 3, settings.normal_weight);
  if (settings.color_weight > 0 && !mesh.colors.empty()) {
    // Alpha enters only where it varies: a constant channel adds nothing to the metric but its cost.
    const float alpha = mesh.colors.front().w();
    const bool varies = std::any_of(mesh.colors.begin(), mesh.colors.end(), [&](const Color& c) { return c.w() != alpha; });
    add_group(Kind::color, varies ? 4 : 3, settings.color_weight);
  }
  if (settings.uv_weight > 0 && !mesh.uvs.empty()) add_group(Kind::uv, 2, settings.uv_weight);
  if (channels_ == 0) return;

  stride_ = 5 * static_cast<std::size_t>(channels_);
  const std::size_t nv = vertex_old.size();
  data_.assign(nv * stride_, 0.0);
  changed_.assign(nv, 0);
  for (std::size_t n = 0; n < nv; ++n) {
    double* s = record(static_cast<Index>(n)) + 4 * channels_;
    const Index v = vertex_old[n];
    for (const Group& g : groups_) {
      for (int k = 0; k < g.size; ++k) {
        const double value = g.kind == Kind::normal  ? mesh.normals[v][k]
                             : g.kind == Kind::color ? static_cast<double>(mesh.colors[v][k])
                                                     : mesh.uvs[v][k];
        s[g.first + k] = g.scale * value;
      }
    }
  }
}

// The gradient g (in the face's plane) and offset d of the linear function taking the channel's values at the
// three corners: g·e1 = s1 − s0, g·e2 = s2 − s0 for the edge vectors e1, e2 (a 2×2 system in their Gram matrix).
void AttributeQuadrics::add_face(Index v0, Index v1, Index v2, const Vec3& p0, const Vec3& p1, const Vec3& p2,
                                 double area, Quadric& q) {
  const Vec3 e1 = p1 - p0, e2 = p2 - p0;
  const double d00 = e1.dot(e1), d01 = e1.dot(e2), d11 = e2.dot(e2);
  const double det = d00 * d11 - d01 * d01;
  if (!(area > 0) || !(det > 0)) return;
  const Vec3 u1 = (d11 * e1 - d01 * e2) / det;  // g = (s1 − s0) u1 + (s2 − s0) u2
  const Vec3 u2 = (d00 * e2 - d01 * e1) / det;
  const double* s0 = record(v0) + 4 * channels_;
  const double* s1 = record(v1) + 4 * channels_;
  const double* s2 = record(v2) + 4 * channels_;
  double* g0 = record(v0);
  double* g1 = record(v1);
  double* g2 = record(v2);
  for (int j = 0; j < channels_; ++j) {
    const Vec3 g = (s1[j] - s0[j]) * u1 + (s2[j] - s0[j]) * u2;
    const double d = s0[j] - g.dot(p0);
    q.a00 += area * g.x() * g.x(), q.a01 += area * g.x() * g.y(), q.a02 += area * g.x() * g.z();
    q.a11 += area * g.y() * g.y(), q.a12 += area * g.y() * g.z(), q.a22 += area * g.z() * g.z();
    q.b0 += area * g.x() * d, q.b1 += area * g.y() * d, q.b2 += area * g.z() * d;
    q.c += area * d * d;
    const double sum[4] = {area * g.x(), area * g.y(), area * g.z(), area * d};
    for (int k = 0; k < 4; ++k) g0[4 * j + k] += sum[k], g1[4 * j + k] += sum[k], g2[4 * j + k] += sum[k];
  }
}

double AttributeQuadrics::mean_squared_error(const Quadric& q, Index a, Index b, const Vec3& p,
                                             Index values_of) const {
  const double* ga = record(a);
  const double* gb = record(b);
  const double* s = record(values_of) + 4 * channels_;
  double e = q.evaluate(p);
  for (int j = 0; j < channels_; ++j) {
    const double gp = (ga[4 * j] + gb[4 * j]) * p.x() + (ga[4 * j + 1] + gb[4 * j + 1]) * p.y() +
                      (ga[4 * j + 2] + gb[4 * j + 2]) * p.z() + ga[4 * j + 3] + gb[4 * j + 3];
    e += s[j] * (q.weight * s[j] - 2 * gp);
  }
  e = std::max(e, 0.0);
  return q.weight > 0 ? e / q.weight : e;
}

void AttributeQuadrics::endpoint_errors(const Quadric& q, Index a, Index b, const Vec3& pa, const Vec3& pb,
                                        double& e_a, double& e_b) const {
  const double* ga = record(a);
  const double* gb = record(b);
  const double* sa = ga + 4 * channels_;
  const double* sb = gb + 4 * channels_;
  double ea = q.evaluate(pa), eb = q.evaluate(pb);
  for (int j = 0; j < channels_; ++j) {
    const double gx = ga[4 * j] + gb[4 * j], gy = ga[4 * j + 1] + gb[4 * j + 1], gz = ga[4 * j + 2] + gb[4 * j + 2];
    const double d = ga[4 * j + 3] + gb[4 * j + 3];
    ea += sa[j] * (q.weight * sa[j] - 2 * (gx * pa.x() + gy * pa.y() + gz * pa.z() + d));
    eb += sb[j] * (q.weight * sb[j] - 2 * (gx * pb.x() + gy * pb.y() + gz * pb.z() + d));
  }
  ea = std::max(ea, 0.0), eb = std::max(eb, 0.0);
  e_a = q.weight > 0 ? ea / q.weight : ea;
  e_b = q.weight > 0 ? eb / q.weight : eb;
}

Quadric AttributeQuadrics::reduced(const Quadric& q, Index a, Index b) const {
  Quadric r = q;
  if (!(q.weight > 0)) return r;
  const double inv = 1.0 / q.weight;
  const double* ga = record(a);
  const double* gb = record(b);
  for (int j = 0; j < channels_; ++j) {
    const double gx = ga[4 * j] + gb[4 * j], gy = ga[4 * j + 1] + gb[4 * j + 1], gz = ga[4 * j + 2] + gb[4 * j + 2];
    const double d = ga[4 * j + 3] + gb[4 * j + 3];
    r.a00 -= inv * gx * gx, r.a01 -= inv * gx * gy, r.a02 -= inv * gx * gz;
    r.a11 -= inv * gy * gy, r.a12 -= inv * gy * gz, r.a22 -= inv * gz * gz;
    r.b0 -= inv * gx * d, r.b1 -= inv * gy * d, r.b2 -= inv * gz * d;
    r.c -= inv * d * d;
  }
  return r;
}

void AttributeQuadrics::merge(Index k, Index r) {
  double* gk = record(k);
  const double* gr = record(r);
  for (int j = 0; j < 4 * channels_; ++j) gk[j] += gr[j];
}

void AttributeQuadrics::set_optimal(Index k, const Vec3& p, double weight) {
  if (!(weight > 0)) return;
  double* g = record(k);
  double* s = g + 4 * channels_;
  for (int j = 0; j < channels_; ++j) {
    s[j] = (g[4 * j] * p.x() + g[4 * j + 1] * p.y() + g[4 * j + 2] * p.z() + g[4 * j + 3]) / weight;
  }
  changed_[k] = 1;
}

void AttributeQuadrics::write_back(IndexedMesh& mesh, std::span<const Index> vertex_old) const {
  if (!is_active()) return;
  for (std::size_t n = 0; n < vertex_old.size(); ++n) {
    if (!changed_[n]) continue;  // unchanged vertices keep their input values bit for bit
    const double* s = record(static_cast<Index>(n)) + 4 * channels_;
    const Index v = vertex_old[n];
    for (const Group& g : groups_) {
      const double* x = s + g.first;
      if (g.kind == Kind::normal) {
        const Vec3 normal = Vec3(x[0], x[1], x[2]) / g.scale;
        const double len = normal.norm();
        if (len > 0) mesh.normals[v] = normal / len;  // a zero mean (opposite normals) keeps the input's
      } else if (g.kind == Kind::color) {
        for (int k = 0; k < g.size; ++k) mesh.colors[v][k] = static_cast<float>(std::clamp(x[k] / g.scale, 0.0, 1.0));
      } else {
        mesh.uvs[v] = Vec2(x[0], x[1]) / g.scale;
      }
    }
  }
}

}  // namespace meshlod::detail
