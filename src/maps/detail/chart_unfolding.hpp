#pragma once

#include <vector>

#include "base_charts.hpp"
#include "meshlod/core/connectivity.hpp"

/// Domain points near a base triangle t in t's barycentric coordinates (negative ones outside t), one fixed
/// unfolding of t's neighbourhood per t (as Lee et al. 1998 §4.3 flatten the domain: hinge maps across two base
/// triangles, conformal flattening across more):
///   in t's closure:                           exactly
///   in the closure of a triangle across an    the hinge map (that triangle unfolded into t's plane across the
///   edge of t:                                shared edge, keeping its 3D shape)
///   around one corner X of t:                 X's base 1-ring flattened with z^a (BaseCharts), X a corner of the
///                                             point's own base triangle where one is
///   farther:                                  the extended chart of a corner of t
/// Used by the UV atlas: a straddling triangle's corners in one chart.
namespace meshlod::maps::detail {

class ChartUnfolding {
 public:
  /// Precondition: both outlive the unfolding.
  ChartUnfolding(const Hierarchy& hierarchy, const BaseCharts& charts);

  /// Appends the base triangles whose closure holds d: d's own, or all around the base vertex or edge d lies on.
  void add_holding_faces(const DomainPoint& d, std::vector<Index>& out) const;
  /// d in t's barycentrics; false when no unfolding of t's neighbourhood holds it.
  bool express(Index t, const DomainPoint& d, Vec3& out) const;

 private:
  const Hierarchy& hierarchy_;
  const BaseCharts& charts_;
  Connectivity topology_;
  std::vector<Vec3> apex_;  ///< per half-edge h of t: the apex across h, unfolded into t's plane, in t's barycentrics
};

}  // namespace meshlod::maps::detail
