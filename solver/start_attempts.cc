#include "solver/start_attempts.h"

#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "solver/auto_start.h"
#include "solver/pitch_shift.h"

namespace lpcal {

namespace {

double GatedShare(const DevSummary& d) {
  const size_t n = d.accepted + d.rejected;
  return n > 0 ? static_cast<double>(d.rejected) / static_cast<double>(n) : 0.0;
}

bool AllFree(const CalibrationOptions& options, int offset) {
  for (int i = offset; i < offset + kPoseSize; ++i) {
    if (!options.optimize[i]) return false;
  }
  return true;
}

}  // namespace

bool Failed(const MethodOutcome& o, const CalibrationOptions& options) {
  if (!o.usable || o.cancelled) return false;
  if (!o.converged || !o.dev) return true;
  return !(o.dev->dev_mm <= options.dev_max_mm) || GatedShare(*o.dev) > 0.05;
}

bool FailedBadly(const MethodOutcome& o, const CalibrationOptions& options) {
  if (!Failed(o, options)) return false;
  if (!o.converged || !o.dev) return true;
  return !(o.dev->dev_mm <= 2.0 * options.dev_max_mm) || GatedShare(*o.dev) > 0.05;
}

MethodOutcome RunStartAttempts(const Observations& obs, const CalibrationOptions& options,
                               const SearchFn& search, const OwnRetry& retry, int threads) {
  PitchShiftOptions po;
  po.cap_mm = options.gate.max_dz_mm;
  // The plate's twin nearest the start (only the plate moves; its score is the fit's own).
  auto nearest_twin = [&](MethodOutcome* o) {
    const bool rotation_free =
        options.optimize[kRXBR] && options.optimize[kRYBR] && options.optimize[kRZBR];
    if (!rotation_free || !o->usable || o->cancelled) return;
    const PlateTwin twin =
        NearestPlateTwin(obs, o->values, options.values, options.plate, po, threads);
    o->plate_quarter_turns = twin.quarter_turns;
    o->plate_exact_twins = twin.exact_twins;
    o->plate_twin_distance_deg = twin.distance_deg;
    if (twin.quarter_turns != 0) o->values = TurnPlateQuarters(o->values, twin.quarter_turns);
  };
  MethodOutcome first = search(options);
  if (!Failed(first, options)) {
    nearest_twin(&first);
    return first;
  }
  std::vector<MethodOutcome> runs;
  std::vector<AttemptRecord> attempts;
  size_t best = 0;
  auto add = [&](MethodOutcome o, const std::string& plan) {
    AttemptRecord a;
    a.plan = plan;
    a.converged = o.converged;
    a.dev_mm = o.dev ? o.dev->dev_mm : std::nan("");
    a.score = SearchPitchShifts(obs, o.values, options.plate, po, threads).score_current;
    attempts.push_back(a);
    const size_t k = runs.size();
    runs.push_back(std::move(o));
    if (k > 0 && runs[k].usable && !runs[k].cancelled &&
        attempts[k].score < attempts[best].score - po.min_gain) {
      best = k;
    }
  };
  add(std::move(first), "plan");
  const bool auto_hand_eye = AllFree(options, kHandEyeOffset);
  const bool auto_plate = AllFree(options, kPlateOffset);
  std::optional<AutoStartResult> auto_start;
  if (options.fallback_to_auto_start && (auto_hand_eye || auto_plate) &&
      FailedBadly(runs[0], options) && !runs[0].cancelled) {
    auto_start = FindAutoStart(obs, options.values, options.optimize, options.plate, auto_hand_eye,
                               auto_plate, threads);
    if (auto_start->failure.empty()) {
      CalibrationOptions from_auto = options;
      from_auto.values = auto_start->values;
      add(search(from_auto), "automatic start");
    }
  }
  if (retry.run && Failed(runs[best], options) && !runs[best].cancelled) {
    add(retry.run(), retry.plan);
  }
  attempts[best].kept = true;
  MethodOutcome kept = std::move(runs[best]);
  for (size_t k = 0; k < runs.size(); ++k) {
    if (k == best) continue;
    kept.iterations += runs[k].iterations;
    kept.evaluations += runs[k].evaluations;
    kept.jacobian_evaluations += runs[k].jacobian_evaluations;
    if (runs[k].cancelled) kept.cancelled = true;
  }
  if (attempts.size() > 1) kept.attempts = std::move(attempts);
  kept.auto_start = std::move(auto_start);
  nearest_twin(&kept);
  return kept;
}

}  // namespace lpcal
