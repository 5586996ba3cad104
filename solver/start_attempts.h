// A failed fit's next tries, the same for both methods (solver/method.h): Levenberg-Marquardt
// and the paper's Powell run their search from the given start through this, so that a bad
// start costs either method the same second chance.
//
//   1. The method's search from options.values (the "plan").
//   2. If it failed badly (FailedBadly below) and options.fallback_to_auto_start, for the
//      poses whose six parameters are all free: the automatic start (solver/auto_start.h),
//      found from the data alone, and the search once more from there ("automatic start").
//   3. If the best so far still fails (Failed below) and the method has a retry of its own
//      (LM: the hand-eye rotation held first, lm_calibration.h): that retry.
// The attempt kept is the one with the lowest truncated score on the exact plate
//   S = sum_k min(e_k^2, c^2) / (N c^2),  c = gate.max_dz_mm  (solver/pitch_shift.h),
// which counts a gated-out point and a point off the plate's footprint as c^2, so that a fit
// that explains fewer points cannot win by its DEV alone; a later attempt must beat the best
// by min_gain (1 % of the points), a tie keeps the earlier. Finally the plate's exact twin
// nearest the given start's plate rotation is reported (NearestPlateTwin): the given start
// then only chooses among the twins.
//
// Failed: usable and not interrupted, and not converged by the method's own stop rule, or DEV
// above dev_max_mm, or more than 5 % of the points gated out (calibrate.cc's warning).
// FailedBadly: Failed and not converged, or more than 5 % gated out, or DEV above twice
// DEV_max (a DEV a little above DEV_max is more often a poor cell's right fit, the service
// warning, than a wrong minimum, which gates points out).
#ifndef LPCAL_SOLVER_START_ATTEMPTS_H_
#define LPCAL_SOLVER_START_ATTEMPTS_H_

#include <functional>
#include <string>

#include "solver/calibration_options.h"
#include "solver/method.h"
#include "solver/observations.h"

namespace lpcal {

// The method's search from options.values; its outcome must carry `dev` (the reported DEV at
// its values) for the judgements above.
using SearchFn = std::function<MethodOutcome(const CalibrationOptions& options)>;

// A method's own last try from the given start (empty `run`: none).
struct OwnRetry {
  std::string plan;  // the attempt's name in solver.attempts
  std::function<MethodOutcome()> run;
};

bool Failed(const MethodOutcome& o, const CalibrationOptions& options);
bool FailedBadly(const MethodOutcome& o, const CalibrationOptions& options);

// Steps 1-3 above; the outcome kept carries every attempt (when more than one ran), the
// automatic start's search (when it ran) and the iterations and evaluations of all.
MethodOutcome RunStartAttempts(const Observations& obs, const CalibrationOptions& options,
                               const SearchFn& search, const OwnRetry& retry, int threads);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_START_ATTEMPTS_H_
