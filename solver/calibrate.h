// One-step calibration (the paper's section 4.3): the orchestrator.
//
//   1. options.Check(): on a problem, a refused result (refused = true, every problem in
//      warnings), nothing run (as Ceres' Solver::Solve does on !options.IsValid());
//   2. the observations (clipping, reduction) and the data checks that end in a
//      not-converged result with the reason (too few points, one orientation, no point on
//      the plate at the initial values);
//   3. the method of options.method (solver/method.h): Levenberg-Marquardt
//      (solver/lm_calibration.h, the default) or the paper's Powell (solver/powell_calibration.h);
//   4. the reported DEV: exact plate, the paper's gate (solver/deviation.h);
//   5. the uncertainty at the solution (solver/covariance.h, identifiability.h, gum_budget.h);
//   6. the warnings: DEV above DEV_max (the paper's service warning), many points gated out.
// docs/model.md#solver has the figures.
#ifndef LPCAL_SOLVER_CALIBRATE_H_
#define LPCAL_SOLVER_CALIBRATE_H_

#include <atomic>

#include "model/scan_set.h"
#include "solver/calibration_options.h"
#include "solver/calibration_result.h"
#include "solver/point_loss.h"

namespace lpcal {

// Data problems (no point, no point on the plate, …) end as a result with converged = false
// and a warning, never as a crash; invalid options as a refused result. When *cancel turns
// true the solve stops after the iteration (LM) or sweep (Powell) under way: the result is
// then cancelled and not converged.
CalibrationResult Calibrate(const ScanSet& scans, const CalibrationOptions& options,
                            const IterationCallbackFn& on_iteration = {},
                            const std::atomic<bool>* cancel = nullptr);

// The loss of a finished fit's final stage, the one its covariance is taken with: LM's Huber
// (or plain squares) at the scale its last stage recorded, else the gate of its DEV (Powell,
// solver.final_stage_gated).
PointLoss FinalStageLoss(const CalibrationOptions& options, const CalibrationResult& result);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_CALIBRATE_H_
