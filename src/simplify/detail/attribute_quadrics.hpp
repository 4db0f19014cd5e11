#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "meshlod/core/indexed_mesh.hpp"
#include "meshlod/simplify/quadric.hpp"
#include "meshlod/simplify/simplify.hpp"

/// Per-vertex attributes in the edge-collapse engine's quadrics: H. Hoppe, "New quadric metric for simplifying
/// meshes with appearance attributes", IEEE Visualization 1999 (the memory-efficient form that
/// meshopt_simplifyWithAttributes also uses).
///
///     per face f (area a) and attribute channel j: the linear function s_j(p) = g·p + d that interpolates the
///         channel's corner values over the face's plane (g in the plane)
///     E(p, s) = Q_geometric(p) + Σ_f a_f Σ_j (g_fj·p + d_fj − s_j)²
///             = pᵀAp + 2bᵀp + c  − 2 Σ_j s_j (G_j·p + D_j) + W Σ_j s_j²
///         with A, b, c holding the geometric terms plus Σ a g gᵀ, Σ a g d, Σ a d²;  G_j = Σ a g,  D_j = Σ a d,
///         W = Σ a: 4 numbers per channel and vertex on top of the 3×3 quadric (Garland–Heckbert 1998's full
///         (3 + m)-dimensional quadric would need (m + 3)(m + 4)/2)
///     optimum: s_j = (G_j·p + D_j) / W for any p, so the placement is a 3×3 solve of the reduced quadric
///         A − Σ G Gᵀ / W,  b − Σ G D / W,  c − Σ D² / W
///
/// Channels are the attribute values scaled by weight × the bounding-box diagonal, so the metric stays in length²
/// and an attribute difference of 1 weighs like a distance of weight × the diagonal. Only per-vertex attributes
/// (IndexedMesh::normals, colors, uvs) enter it; corner attributes keep their own seam handling (wedges.hpp).
namespace meshlod::detail {

/// The weighted channels, in this order: normal (3), colour (RGB, plus alpha where it varies), UV (2).
class AttributeQuadrics {
 public:
  /// Reads the per-vertex attributes of `mesh` whose weight in `settings` is positive; `vertex_old[n]` is the input
  /// vertex of the engine's vertex n. Inactive (is_active() false) when no weighted attribute is present.
  void build(const IndexedMesh& mesh, const SimplifySettings& settings, std::span<const Index> vertex_old,
             double diagonal);
  [[nodiscard]] bool is_active() const { return channels_ > 0; }

  /// Adds face (v0, v1, v2) of area `area` to its corners' gradient sums, and its attribute terms (the same for the
  /// three corners; weight 0) to `terms`, for the caller to add to each corner's quadric.
  void add_face(Index v0, Index v1, Index v2, const Vec3& p0, const Vec3& p1, const Vec3& p2, double area,
                Quadric& terms);

  /// E(p, s) / W of the quadric q = Q[a] + Q[b] (with a's and b's gradient sums) at position p with the channel
  /// values of vertex `values_of`: a mean squared error in length².
  [[nodiscard]] double mean_squared_error(const Quadric& q, Index a, Index b, const Vec3& p, Index values_of) const;
  /// mean_squared_error() at each endpoint with its own values: e_a at (p_a, s_a), e_b at (p_b, s_b), summing the
  /// two gradient records once.
  void endpoint_errors(const Quadric& q, Index a, Index b, const Vec3& pa, const Vec3& pb, double& e_a,
                       double& e_b) const;
  /// The quadric of q = Q[a] + Q[b] minimised over the channels: its value at p is min_s E(p, s).
  [[nodiscard]] Quadric reduced(const Quadric& q, Index a, Index b) const;

  /// After collapsing r into k: k's gradient sums absorb r's.
  void merge(Index k, Index r);
  /// Sets k's channels to their optimum at p for k's merged quadric of total area `weight`.
  void set_optimal(Index k, const Vec3& p, double weight);

  /// Writes the channels of the vertices whose values changed back into mesh's attribute arrays (input indices):
  /// normals renormalised, colours clamped to [0, 1].
  void write_back(IndexedMesh& mesh, std::span<const Index> vertex_old) const;

 private:
  enum class Kind : std::uint8_t { normal, color, uv };
  struct Group {
    Kind kind;
    int first;  // channel index of the group's first component
    int size;   // components
    double scale;
  };

  // Per vertex, one record of stride_ = 5 × channels doubles: (G_j.x, G_j.y, G_j.z, D_j) per channel, then the
  // channel values; one record so an evaluation's two vertices cost two streams, not four.
  [[nodiscard]] const double* record(Index v) const { return data_.data() + static_cast<std::size_t>(v) * stride_; }
  [[nodiscard]] double* record(Index v) { return data_.data() + static_cast<std::size_t>(v) * stride_; }

  int channels_ = 0;
  std::size_t stride_ = 0;
  std::vector<Group> groups_;
  std::vector<double> data_;
  std::vector<std::uint8_t> changed_;  // per vertex: its channels differ from its input values
};

}  // namespace meshlod::detail
