#pragma once

#include <algorithm>

#include "meshlod/maps/remesh.hpp"
#include "meshlod/metrics/compare.hpp"
#include "meshlod/metrics/hausdorff_certificate.hpp"

/// An adaptive remesh whose bound is checked by measurement, not only estimated.
///
/// adaptive_remesh() bounds E(t), which samples each flat triangle at the original vertices mapped into it and at
/// a few points of its own; between them the two surfaces can be farther apart than ε·B (measured on libcgal-demo:
/// up to 1.85 × ε·B at ε = 1 %). So the remesh is measured both ways with compare() (Metro), first by a light
/// check; once the check passes, the bound is proved by certify_hausdorff_within() (metrics), or, where that
/// cannot prove it, measured by the full compare() (confirm); while the distance exceeds ε·B the remesh is rebuilt
/// from the same hierarchy with a tighter internal tolerance:
///
///   τ ← ε
///   repeat up to max_rounds:
///     r ← adaptive_remesh(τ);  d ← compare(original, r, check).hausdorff
///     if d ≤ ε·B and certify_hausdorff_within(original, r, ε·B) proves it: certified, stop
///     if d ≤ ε·B: d ← compare(original, r, confirm).hausdorff;  if d ≤ ε·B: verified, stop
///     if r missed its own estimate (max_level or the budget stopped it): stop, tightening cannot help
///     τ ← τ · max(1/4, 0.9 · ε·B / d)
///
/// "Certified" is a proof: the true two-sided Hausdorff distance, and so any compare() of the two, is at most ε·B.
/// "Verified" otherwise is what compare() measures with the confirm settings: a dense area sampling of both
/// surfaces with the maxima climbed to their local peaks, the measurement `meshlod compare` reports.

namespace meshlod::maps {

/// Options of verified_adaptive_remesh().
struct VerifiedRemeshSettings {
  AdaptiveRemeshSettings remesh = {};  ///< ε (remesh.tolerance) and the deepest level
  CompareSettings check = {.samples = 25000};  ///< the light measurement of every remesh
  CompareSettings confirm = {};   ///< the full one, of a remesh the check passes (default: compare()'s own)
  bool certify = true;            ///< try to prove the bound before the full measurement (cheaper when it proves)
  HausdorffCertificateSettings certificate = {};  ///< settings of that proof
  int max_rounds = 6;             ///< remeshes at most; >= 1
};

/// What verified_adaptive_remesh() kept: the first remesh within ε·B, else the one measured nearest to it (by the
/// full measurement where one was made).
struct VerifiedRemeshResult {
  RemeshResult remesh;
  /// compare(original, remesh.mesh, confirm), the full measurement; when is_certified, the light check instead
  CompareResult distances;
  double remesh_tolerance = 0;  ///< the internal tolerance τ of the kept remesh (relative to B, ≤ ε)
  int rounds = 0;               ///< remeshes built
  bool is_verified = false;     ///< proved (is_certified) or distances.hausdorff ≤ ε·B
  bool is_certified = false;    ///< the certificate proved the two-sided Hausdorff distance ≤ ε·B
  HausdorffCertificate certificate;  ///< the proof of the kept remesh, when is_certified

  /// The largest distance measured between the surfaces, absolute: distances.hausdorff, and when certified also
  /// the certificate's largest evaluated distance (both are exact distances at points of the surfaces).
  [[nodiscard]] double measured_distance() const {
    return is_certified ? std::max(distances.hausdorff, certificate.lower_bound) : distances.hausdorff;
  }
};

/// Adaptive remesh of `original` over `hierarchy` whose measured two-sided distance is within ε·B (see above).
/// Precondition and exceptions as adaptive_remesh(); also InvalidInput for max_rounds < 1.
[[nodiscard]] VerifiedRemeshResult verified_adaptive_remesh(const IndexedMesh& original, const Hierarchy& hierarchy,
                                                            const VerifiedRemeshSettings& settings = {});

}  // namespace meshlod::maps
