#include "meshlod/maps/verified_remesh.hpp"

#include <algorithm>
#include <utility>

#include "meshlod/core/error.hpp"

namespace meshlod::maps {

VerifiedRemeshResult verified_adaptive_remesh(const IndexedMesh& original, const Hierarchy& hierarchy,
                                              const VerifiedRemeshSettings& settings) {
  if (settings.max_rounds < 1) throw InvalidInput("verified_adaptive_remesh: max_rounds must be >= 1");
  const double bound = settings.remesh.tolerance * largest_box_side(original);
  VerifiedRemeshResult kept;
  double kept_distance = 0;
  bool is_kept_confirmed = false;
  AdaptiveRemeshSettings round_settings = settings.remesh;
  for (int round = 1; round <= settings.max_rounds; ++round) {
    RemeshResult remesh = adaptive_remesh(original, hierarchy, round_settings);
    const bool is_estimate_met = remesh.is_bound_met;
    CompareResult distances = compare(original, remesh.mesh, settings.check);
    bool is_confirmed = false;
    bool is_certified = false;
    HausdorffCertificate certificate;
    if (distances.hausdorff <= bound && settings.certify) {
      certificate = certify_hausdorff_within(original, remesh.mesh, bound, settings.certificate);
      is_certified = is_confirmed = certificate.is_within;
    }
    if (distances.hausdorff <= bound && !is_certified) {
      distances = compare(original, remesh.mesh, settings.confirm);
      is_confirmed = true;
    }
    const double measured = is_certified ? std::max(distances.hausdorff, certificate.lower_bound) : distances.hausdorff;
    // A full measurement outranks a light one: a remesh only the light check measured replaces a confirmed one
    // never, an unconfirmed one when it measures nearer.
    const bool is_better = is_confirmed == is_kept_confirmed ? measured < kept_distance : is_confirmed;
    if (round == 1 || is_better) {
      kept.remesh = std::move(remesh);
      kept.distances = std::move(distances);
      kept.remesh_tolerance = round_settings.tolerance;
      kept_distance = measured;
      is_kept_confirmed = is_confirmed;
      kept.is_certified = is_certified;
      kept.certificate = certificate;
    }
    kept.rounds = round;
    if (is_certified || (is_confirmed && measured <= bound)) {
      kept.is_verified = true;
      break;
    }
    // A remesh that missed its own estimate was stopped by max_level or the budget: a smaller τ only refines
    // more of what was already cut short.
    if (!is_estimate_met) break;
    round_settings.tolerance *= std::max(0.25, 0.9 * bound / measured);
  }
  if (!is_kept_confirmed) kept.distances = compare(original, kept.remesh.mesh, settings.confirm);
  return kept;
}

}  // namespace meshlod::maps
