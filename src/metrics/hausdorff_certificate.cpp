// certify_hausdorff_within(): each triangle of one surface is bounded against the other by the convexity of the
// distance to a single triangle, split 1:4 where no single triangle covers it (see the header's pseudocode).
#include "meshlod/metrics/hausdorff_certificate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_invoke.h>
#include <oneapi/tbb/task_arena.h>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/point_triangle_distance.hpp"
#include "meshlod/metrics/triangle_bvh.hpp"
#include "metrics/detail/power_of_two_scale.hpp"

namespace meshlod {
namespace {

constexpr double kRelativeSlack = 1e-12;

/// One surface prepared as a target: triangulated if needed, its BVH and its faces around each vertex.
struct Target {
  IndexedMesh storage;
  const IndexedMesh* mesh = nullptr;
  TriangleBvh bvh;
  std::vector<std::size_t> first_face;  ///< per vertex, into faces_around; size V + 1
  std::vector<Index> faces_around;
  std::vector<Vec3> face_centre;     ///< per face: its centroid ...
  std::vector<double> face_radius;   ///< ... and the largest corner distance from it (a ball holding the face)
  double largest_radius = 0;

  Target(const IndexedMesh& input, const char* name) {
    if (input.vertex_count() == 0 || input.face_count() == 0)
      throw InvalidInput(fmt::format("certify_hausdorff_within: mesh {} is empty ({} vertices, {} faces); both "
                                     "meshes need faces",
                                     name, input.vertex_count(), input.face_count()));
    check_consistent(input);
    mesh = &as_triangle_mesh(input, storage);
  }

  /// Multiplies every position by 2^exponent (exact, barring underflow far below the slack).
  void scale(int exponent) {
    if (exponent == 0) return;
    if (mesh != &storage) {
      storage = *mesh;
      mesh = &storage;
    }
    metrics_detail::scale_positions(storage, exponent);
  }

  void build() {
    bvh = TriangleBvh(*mesh);
    first_face.assign(mesh->vertex_count() + 1, 0);
    for (Index v : mesh->indices) ++first_face[v + 1];
    for (std::size_t v = 0; v < mesh->vertex_count(); ++v) first_face[v + 1] += first_face[v];
    faces_around.resize(mesh->indices.size());
    std::vector<std::size_t> next(first_face.begin(), first_face.end() - 1);
    for (std::size_t c = 0; c < mesh->indices.size(); ++c) faces_around[next[mesh->indices[c]]++] = Index(c / 3);
    face_centre.resize(mesh->face_count());
    face_radius.resize(mesh->face_count());
    for (std::size_t f = 0; f < mesh->face_count(); ++f) {
      const std::array<Vec3, 3> t = corners(Index(f));
      face_centre[f] = (t[0] + t[1] + t[2]) / 3.0;
      face_radius[f] = std::max({(t[0] - face_centre[f]).norm(), (t[1] - face_centre[f]).norm(),
                                 (t[2] - face_centre[f]).norm()});
      largest_radius = std::max(largest_radius, face_radius[f]);
    }
  }

  [[nodiscard]] std::array<Vec3, 3> corners(Index face) const {
    const std::array<Index, 3> t = mesh->triangle(face);
    return {mesh->positions[t[0]], mesh->positions[t[1]], mesh->positions[t[2]]};
  }
};

/// A point of the source surface with its exact distance to the target and the target face that attains it.
struct Corner {
  Vec3 p;
  double distance;
  Index face;
};

/// Bounds of one source triangle, or of all of them after the reduction.
struct PieceBounds {
  double upper = 0;
  double lower = 0;
  std::size_t unproved = 0;
  std::size_t evaluations = 0;

  void merge(const PieceBounds& o) {
    upper = std::max(upper, o.upper);
    lower = std::max(lower, o.lower);
    unproved += o.unproved;
    evaluations += o.evaluations;
  }
};

/// Bounds the triangles of a source surface against one target (one direction).
class DirectionBounder {
 public:
  DirectionBounder(const Target& target, double threshold, double slack, int max_depth)
      : target_(target), threshold_(threshold), slack_(slack), max_depth_(max_depth) {}

  [[nodiscard]] Corner locate(const Vec3& p, Index hint) const {
    const ClosestPoint q = target_.bvh.closest_point(p, std::numeric_limits<double>::infinity(), hint);
    if (!q.found()) return {p, std::numeric_limits<double>::infinity(), kInvalidIndex};  // proves nothing
    return {p, q.distance, q.face};
  }

  /// Bounds triangle (c0, c1, c2) at `depth` splits below its source triangle; adds to `out`, returns its bound.
  double bound(const Corner& c0, const Corner& c1, const Corner& c2, int depth, PieceBounds& out) const {
    const std::array<Vec3, 3> p = {c0.p, c1.p, c2.p};
    const Vec3 centre = (p[0] + p[1] + p[2]) / 3.0;
    const double reach = std::max({(p[0] - centre).norm(), (p[1] - centre).norm(), (p[2] - centre).norm()});
    const double corner_largest = std::max({c0.distance, c1.distance, c2.distance});
    // The corners of a piece some face covers lie in a ball of radius face radius + threshold, and reach is at most
    // 4/3 of the smallest ball's radius (2/3 of a median, a median at most the longest edge): a larger piece can
    // be proved neither by a face nor by the Lipschitz bound (reach > threshold), so it is split at once.
    if (reach > 4.0 / 3.0 * (target_.largest_radius + threshold_) && depth < max_depth_ &&
        corner_largest + slack_ <= threshold_)
      return split(c0, c1, c2, depth, std::numeric_limits<double>::infinity(), out);

    double best = covering_distance(p, c0.face, std::numeric_limits<double>::infinity());
    if (!is_proved(best) && c1.face != c0.face) best = std::min(best, covering_distance(p, c1.face, best));
    if (!is_proved(best) && c2.face != c0.face && c2.face != c1.face)
      best = std::min(best, covering_distance(p, c2.face, best));
    if (is_proved(best)) return best + slack_;

    const Corner mid = locate(centre, c0.face);
    ++out.evaluations;
    out.lower = std::max(out.lower, mid.distance);
    best = std::min(best, mid.distance + reach);
    const std::array<Index, 4> tested = {c0.face, c1.face, c2.face, mid.face};
    if (mid.face != c0.face && mid.face != c1.face && mid.face != c2.face)
      best = std::min(best, covering_distance(p, mid.face, best));
    // The faces around f(c): each once (a face is in the fans of up to three of its corners), and none tested above.
    const std::array<Index, 3> hub =
        mid.face == kInvalidIndex ? std::array<Index, 3>{} : target_.mesh->triangle(mid.face);
    for (int k = 0; k < 3 && !is_proved(best) && mid.face != kInvalidIndex; ++k) {
      for (std::size_t i = target_.first_face[hub[k]]; i < target_.first_face[hub[k] + 1] && !is_proved(best); ++i) {
        const Index f = target_.faces_around[i];
        if (std::find(tested.begin(), tested.end(), f) != tested.end() || is_in_earlier_fan(f, hub, k)) continue;
        best = std::min(best, covering_distance(p, f, best));
      }
    }
    if (is_proved(best)) return best + slack_;

    // Disproved here (a distance over the threshold was evaluated) or out of depth: refining cannot prove it.
    if (std::max(corner_largest, mid.distance) + slack_ > threshold_ || depth == max_depth_) {
      ++out.unproved;
      return best + slack_;
    }
    return split(c0, c1, c2, depth, best, out);
  }

 private:
  /// The bound of a piece as the largest of its four 1:4 children's, or `best` (already a bound) if smaller.
  double split(const Corner& c0, const Corner& c1, const Corner& c2, int depth, double best, PieceBounds& out) const {
    const std::array<Vec3, 3> p = {c0.p, c1.p, c2.p};
    const Corner m01 = locate((p[0] + p[1]) * 0.5, c0.face);
    const Corner m12 = locate((p[1] + p[2]) * 0.5, c1.face);
    const Corner m20 = locate((p[2] + p[0]) * 0.5, c2.face);
    out.evaluations += 3;
    out.lower = std::max({out.lower, m01.distance, m12.distance, m20.distance});
    const double children = std::max({bound(c0, m01, m20, depth + 1, out), bound(m01, c1, m12, depth + 1, out),
                                      bound(m20, m12, c2, depth + 1, out), bound(m01, m12, m20, depth + 1, out)});
    return std::min(best + slack_, children);
  }

  [[nodiscard]] bool is_proved(double bound) const { return bound + slack_ <= threshold_; }

  /// Whether `face` uses one of hub[0 .. k-1], so it was in an earlier fan.
  [[nodiscard]] bool is_in_earlier_fan(Index face, const std::array<Index, 3>& hub, int k) const {
    const std::array<Index, 3> t = target_.mesh->triangle(face);
    for (int e = 0; e < k; ++e)
      if (t[0] == hub[e] || t[1] == hub[e] || t[2] == hub[e]) return true;
    return false;
  }

  /// max_i d(p_i, face): every point of the triangle p lies within it of `face` (convexity). Stops early, returning
  /// at least `enough`, once it reaches `enough`.
  [[nodiscard]] double covering_distance(const std::array<Vec3, 3>& p, Index face, double enough) const {
    if (face == kInvalidIndex) return enough;
    // |q - centre| - radius is at most d(q, face): a cheap refusal of the faces that are clearly too far.
    for (const Vec3& q : p)
      if ((q - target_.face_centre[face]).norm() - target_.face_radius[face] >= enough) return enough;
    const std::array<Vec3, 3> t = target_.corners(face);
    double largest2 = 0;
    const double enough2 = enough * enough;
    for (const Vec3& q : p) {
      // Written so that a NaN distance counts as too far instead of being dropped by a max().
      const double d2 = closest_point_on_triangle(q, t[0], t[1], t[2]).squared_distance;
      if (!(d2 <= largest2)) largest2 = d2;
      if (!(largest2 < enough2)) return enough;
    }
    return std::sqrt(largest2);
  }

  const Target& target_;
  double threshold_;
  double slack_;
  int max_depth_;
};

OneSidedCertificate bound_direction(const IndexedMesh& source, const Target& target, double threshold, double slack,
                                    int max_depth) {
  const DirectionBounder bounder(target, threshold, slack, max_depth);
  std::vector<Corner> vertex(source.vertex_count());
  std::vector<char> is_referenced(source.vertex_count(), 0);
  for (Index v : source.indices) is_referenced[v] = 1;
  // Fixed blocks, each restarting its hint: the hint can decide between equidistant faces, so the blocks must not
  // depend on how the work is split between threads.
  constexpr std::size_t kBlock = 1024;
  tbb::parallel_for(std::size_t{0}, (vertex.size() + kBlock - 1) / kBlock, [&](std::size_t block) {
    Index hint = kInvalidIndex;
    for (std::size_t v = block * kBlock; v < std::min(vertex.size(), (block + 1) * kBlock); ++v) {
      if (!is_referenced[v]) continue;
      vertex[v] = bounder.locate(source.positions[v], hint);
      hint = vertex[v].face;
    }
  });
  const std::size_t faces = source.face_count();
  std::vector<PieceBounds> per_face(faces);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f < r.end(); ++f) {
      const std::array<Index, 3> t = source.triangle(f);
      PieceBounds& out = per_face[f];
      out.upper = bounder.bound(vertex[t[0]], vertex[t[1]], vertex[t[2]], 0, out);
    }
  });
  PieceBounds all;
  for (std::size_t v = 0; v < vertex.size(); ++v) {
    if (!is_referenced[v]) continue;
    all.lower = std::max(all.lower, vertex[v].distance);
    ++all.evaluations;
  }
  for (const PieceBounds& b : per_face) all.merge(b);
  return {all.upper, all.lower, all.unproved, all.evaluations};
}


}  // namespace

HausdorffCertificate certify_hausdorff_within(const IndexedMesh& a, const IndexedMesh& b, double threshold,
                                              const HausdorffCertificateSettings& settings) {
  if (!(threshold >= 0) || !std::isfinite(threshold))
    throw InvalidInput(fmt::format("certify_hausdorff_within: threshold = {} (must be finite and >= 0)", threshold));
  if (settings.max_depth < 0 || settings.max_depth > 16)
    throw InvalidInput(
        fmt::format("certify_hausdorff_within: max_depth = {} (must be in [0, 16])", settings.max_depth));
  if (settings.threads < 0)
    throw InvalidInput(fmt::format("certify_hausdorff_within: threads = {} (must be >= 0)", settings.threads));
  Target ta(a, "A");
  Target tb(b, "B");
  // Beyond 2^±200 both surfaces are scaled by one power of two (exact) so that the largest coordinate lies in
  // [0.5, 1): the point-triangle distance multiplies up to four coordinates, which overflows above ~1e77 and
  // underflows below ~1e-150, and a NaN or a zero from either would pass for a proof. Nearer 1, no copy is made.
  int exponent = metrics_detail::unit_scale_exponent(*ta.mesh, *tb.mesh);
  if (std::abs(exponent) <= metrics_detail::kLargestSafeExponent) exponent = 0;
  ta.scale(-exponent);
  tb.scale(-exponent);
  const double scaled_threshold = std::min(std::ldexp(threshold, -exponent), std::numeric_limits<double>::max());
  const double slack = kRelativeSlack * std::max(metrics_detail::largest_magnitude(*ta.mesh),
                                                    metrics_detail::largest_magnitude(*tb.mesh));
  HausdorffCertificate result;
  tbb::task_arena arena(settings.threads == 0 ? tbb::task_arena::automatic : settings.threads);
  arena.execute([&] {
    tbb::parallel_invoke([&] { ta.build(); }, [&] { tb.build(); });
    result.a_to_b = bound_direction(*ta.mesh, tb, scaled_threshold, slack, settings.max_depth);
    result.b_to_a = bound_direction(*tb.mesh, ta, scaled_threshold, slack, settings.max_depth);
  });
  const double upper = std::max(result.a_to_b.upper_bound, result.b_to_a.upper_bound);
  const double lower = std::max(result.a_to_b.lower_bound, result.b_to_a.lower_bound);
  result.is_within = result.a_to_b.unproved == 0 && result.b_to_a.unproved == 0 && upper <= scaled_threshold &&
                     lower <= upper;
  for (OneSidedCertificate* side : {&result.a_to_b, &result.b_to_a}) {
    side->upper_bound = std::ldexp(side->upper_bound, exponent);
    side->lower_bound = std::ldexp(side->lower_bound, exponent);
  }
  result.upper_bound = std::ldexp(upper, exponent);
  result.lower_bound = std::ldexp(lower, exponent);
  return result;
}

}  // namespace meshlod
