#include "meshlod/multires/lod_chain.hpp"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "meshlod/core/error.hpp"
#include "meshlod/metrics/compare.hpp"

namespace meshlod {
namespace {

double elapsed_ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

void check_target(const LodTarget& t) {
  const bool ok = std::isfinite(t.value) &&
                  (t.kind == LodTarget::Kind::ratio   ? t.value > 0.0 && t.value <= 1.0
                   : t.kind == LodTarget::Kind::faces ? t.value >= 1.0 && t.value == std::floor(t.value)
                                                      : t.value > 0.0);
  if (!ok) throw InvalidInput("LOD target " + std::to_string(t.value) + " is out of range for its kind");
}

}  // namespace

std::vector<LodTarget> parse_lod_targets(std::string_view text) {
  std::vector<LodTarget> out;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    std::string_view entry = text.substr(begin, end - begin);
    const std::string shown(entry);
    LodTarget t;
    bool explicit_kind = true;
    if (entry.starts_with('r')) {
      t.kind = LodTarget::Kind::ratio;
    } else if (entry.starts_with('f')) {
      t.kind = LodTarget::Kind::faces;
    } else if (entry.starts_with('e')) {
      t.kind = LodTarget::Kind::error;
    } else {
      explicit_kind = false;
    }
    if (explicit_kind) entry.remove_prefix(1);
    const auto [ptr, ec] = std::from_chars(entry.data(), entry.data() + entry.size(), t.value);
    if (entry.empty() || ec != std::errc{} || ptr != entry.data() + entry.size()) {
      throw InvalidInput("LOD level '" + shown + "' is not a number (use r0.5, f1000 or e0.01)");
    }
    if (!explicit_kind) t.kind = t.value > 1.0 ? LodTarget::Kind::faces : LodTarget::Kind::ratio;
    try {
      check_target(t);
    } catch (const InvalidInput&) {
      throw InvalidInput("LOD level '" + shown + "' is out of range (ratio in (0, 1], integer faces >= 1, error > 0)");
    }
    out.push_back(t);
    begin = end + 1;
  }
  return out;
}

LodChain build_lod_chain(const IndexedMesh& input, const LodChainSettings& settings) {
  if (settings.targets.empty()) throw InvalidInput("a LOD chain needs at least one level target");
  for (const LodTarget& t : settings.targets) check_target(t);
  if (!(settings.pixel_error > 0.0) || !(settings.viewport_height > 0.0) || !std::isfinite(settings.pixel_error) ||
      !std::isfinite(settings.viewport_height)) {
    throw InvalidInput("LOD chain: pixel_error and viewport_height must be positive and finite");
  }
  check_consistent(input);
  if (input.face_count() == 0) throw InvalidInput("LOD chain: the input has no face");

  LodChain chain;
  LodLevel first;
  first.mesh = input;
  triangulate(first.mesh);
  chain.diagonal = first.mesh.bounding_box().diagonal();
  const std::size_t input_faces = first.mesh.face_count();
  chain.levels.push_back(std::move(first));

  CompareSettings measure;
  measure.samples = settings.measure_samples;
  const double radius = 0.5 * chain.diagonal;
  for (const LodTarget& target : settings.targets) {
    const LodLevel& previous = chain.levels.back();
    LodLevel level;
    SimplifySettings step = settings.simplify;
    step.target_ratio = 0.0;
    step.max_error = std::numeric_limits<double>::infinity();
    step.error_is_absolute = true;
    step.target_faces = 1;
    const double budget = target.value * chain.diagonal - previous.error_absolute;
    switch (target.kind) {
      case LodTarget::Kind::ratio:
        step.target_faces = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(target.value * static_cast<double>(input_faces))));
        break;
      case LodTarget::Kind::faces: step.target_faces = static_cast<std::size_t>(target.value); break;
      case LodTarget::Kind::error: step.max_error = budget; break;
    }
    // A level never has more faces than the previous one: a target at or above its count repeats it.
    const bool simplifies = target.kind == LodTarget::Kind::error ? budget > 0.0 : step.target_faces < previous.mesh.face_count();
    bool accepted = false;
    for (int attempt = 0; simplifies && !accepted && attempt <= kErrorRetries; ++attempt) {
      level.mesh = previous.mesh;
      auto t0 = std::chrono::steady_clock::now();
      const SimplifyResult result = simplify(level.mesh, step);
      level.simplify_ms += elapsed_ms(t0);
      level.stop_reason = result.stop_reason;
      t0 = std::chrono::steady_clock::now();
      level.step_error_absolute =
          result.collapses == 0 ? 0.0 : compare(previous.mesh, level.mesh, measure).hausdorff;
      level.measure_ms += elapsed_ms(t0);
      // The simplifier bounds an RMS plane distance, not the Hausdorff distance: an error level that overshoots
      // its budget tries again with a tighter bound.
      accepted = target.kind != LodTarget::Kind::error || level.step_error_absolute <= budget;
      step.max_error *= 0.5;
    }
    if (!accepted) {
      level.mesh = previous.mesh;
      level.step_error_absolute = 0.0;
      level.stop_reason = target.kind == LodTarget::Kind::error ? StopReason::max_error : StopReason::target_faces;
    }
    level.error_absolute = previous.error_absolute + level.step_error_absolute;
    level.error = chain.diagonal > 0.0 ? level.error_absolute / chain.diagonal : 0.0;
    chain.levels.push_back(std::move(level));
  }
  for (LodLevel& level : chain.levels) {
    const double side = level.error_absolute > 0.0
                            ? 2.0 * radius * settings.pixel_error / (level.error_absolute * settings.viewport_height)
                            : 1.0;
    level.screen_coverage = std::min(1.0, side * side);
  }
  return chain;
}

}  // namespace meshlod
