#include "simplify/detail/loop_splitting.hpp"

#include <cmath>
#include <limits>

namespace meshlod::detail {
namespace {

bool split(const MutableTriangles& mesh, std::vector<Index> loop, const Vec3& normal,
           std::span<const Index> replaced, LoopTriangles& out) {
  const std::size_t n = loop.size();
  if (n == 3) {
    if (mesh.has_face(loop[0], loop[1], loop[2], replaced)) return false;  // would duplicate a face
    out.push_back({loop[0], loop[1], loop[2]});
    return true;
  }
  double best_ratio = 0;
  std::size_t best_i = n, best_j = n;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent around the loop
      const Vec3& pi = mesh.position(loop[i]);
      const Vec3 line = mesh.position(loop[j]) - pi;
      const double length = line.norm();
      const Vec3 m = line.cross(normal);
      const double m_length = m.norm();
      if (length == 0 || m_length == 0) continue;
      const Vec3 u = m / m_length;
      // One half strictly on each side; the smallest clearance decides the aspect ratio.
      double clearance = std::numeric_limits<double>::infinity();
      bool separated = true;
      for (std::size_t k = 0; k < n && separated; ++k) {
        if (k == i || k == j) continue;
        const double d = u.dot(mesh.position(loop[k]) - pi);
        const bool first_half = k > i && k < j;
        separated = first_half ? d > 0 : d < 0;
        clearance = std::min(clearance, std::abs(d));
      }
      if (!separated) continue;
      const double ratio = clearance / length;
      if (ratio > best_ratio && !mesh.has_edge(loop[i], loop[j])) {
        best_ratio = ratio;
        best_i = i, best_j = j;
      }
    }
  }
  if (best_i == n) return false;
  std::vector<Index> first(loop.begin() + static_cast<std::ptrdiff_t>(best_i),
                           loop.begin() + static_cast<std::ptrdiff_t>(best_j) + 1);
  std::vector<Index> second(loop.begin() + static_cast<std::ptrdiff_t>(best_j), loop.end());
  second.insert(second.end(), loop.begin(), loop.begin() + static_cast<std::ptrdiff_t>(best_i) + 1);
  return split(mesh, std::move(first), normal, replaced, out) && split(mesh, std::move(second), normal, replaced, out);
}

}  // namespace

bool split_loop(const MutableTriangles& mesh, std::span<const Index> loop, const Vec3& normal,
                std::span<const Index> replaced, LoopTriangles& out) {
  if (loop.size() < 3) return false;
  return split(mesh, std::vector<Index>(loop.begin(), loop.end()), normal, replaced, out);
}

}  // namespace meshlod::detail
