// What a calibration returns (solver/calibrate.h): the parameters before and after, the DEV,
// the points used, the stages and iterations of the method that ran, the uncertainty, and
// the warnings. io/result_io.h writes it as lpcal-result/1 (docs/formats.md).
#ifndef LPCAL_SOLVER_CALIBRATION_RESULT_H_
#define LPCAL_SOLVER_CALIBRATION_RESULT_H_

#include <cmath>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "model/parameters.h"
#include "solver/auto_start.h"
#include "solver/covariance.h"
#include "solver/deviation.h"
#include "solver/gauge.h"
#include "solver/gum_budget.h"
#include "solver/identifiability.h"
#include "solver/types.h"

namespace lpcal {

// One iteration of LM (a stage's Ceres iteration) or one sweep of Powell's method (stage:
// the local minimization, the first or a restart).
struct IterationRecord {
  SolverMethod method = SolverMethod::kLm;
  int stage = 0;
  int stages = 0;         // in this calibration
  int iteration = 0;      // within the stage
  double blend_mm = 0.0;  // smooth stage: blend width
  double blur_mm = 0.0;   // coarse stage: blur half-width
  double cost = 0.0;      // Ceres' robust cost
  double dev_mm = 0.0;    // exact, gated, over the stage's points (NaN if not computed)
  int dev_thin = 1;       // dev_mm over every dev_thin-th of them (kLogDevPoints at most)
  double seconds = 0.0;   // since the start of the calibration
  long evaluations = 0;   // Powell: merit evaluations so far (LM: 0)
};

struct StageRecord {
  double blend_mm = 0.0;
  double blur_mm = 0.0;
  bool extrinsics_only = false;
  LossType loss = LossType::kNone;  // the robust loss of a stage before the final one
  double loss_scale_mm = 0.0;       // its scale c (solver/point_loss.h); 0: no such loss
  double loss_detection_px = 0.0;   // > 0: Huber's per-point scale (point_loss.h): k sigma_v
  double loss_floor_mm = 0.0;       // and k tau
  // and k tau_j of each profile (point_loss.h; unset: loss_floor_mm for every profile)
  std::shared_ptr<const std::vector<double>> loss_profile_floor_mm;
  double gate_mm = 0.0;  // > 0: squares gated at this |e| (the final stage)
  ResidualForm residual = ResidualForm::kHeight;  // solver/profile_cost.h
  int profile_stride = 1;                         // every n-th profile was used in this stage
  int iterations = 0;
  std::string termination;
  std::string message;  // Ceres' (or the Powell search's) reason for ending the stage
  // The final stage's closing Gauss-Newton step (solver/closing_step.h): the step left before
  // it and the error expected after it, in noise-only std; NaN: none taken.
  double closing_step_std = std::nan("");
  double closing_predicted_std = std::nan("");
  // The exact DEV after the stage: over every point for the last two stages of the plan (the
  // final stage's gate comes from the one before it), over the stage's own profiles
  // (profile_stride) before them.
  double dev_mm = 0.0;
  long evaluations = 0;  // LM: residual evaluations; Powell: merit evaluations
  double seconds = 0.0;
  // Ceres' own breakdown of the stage.
  double seconds_residuals = 0.0;
  double seconds_jacobians = 0.0;
  double seconds_linear_solver = 0.0;
  double seconds_minimizer = 0.0;
};

// One search of the plate's whole-pitch shifts (solver/pitch_shift.h) after an LM stage.
struct ShiftSearchRecord {
  int stage = 0;
  int shift_x = 0, shift_y = 0;  // the best shift, in pitches along X_R, Y_R
  double score_current = 0.0;    // share-equivalent of points beyond the cap, in place
  double score_best = 0.0;       // the same at the best shift
  size_t points = 0;
  bool applied = false;  // the plate was moved and the stage run again
  bool ambiguous = false;
};

// One run of the staged LM from the start, when a failed fit was retried (lm_calibration.h).
struct AttemptRecord {
  std::string plan;  // "plan" (the configured stages) or "hand-eye rotation held first"
  bool converged = false;
  double dev_mm = 0.0;
  double score = 0.0;  // the truncated score on the exact plate (solver/pitch_shift.h)
  bool kept = false;
};

struct CalibrationResult {
  bool converged = false;
  bool cancelled = false;  // stopped on request (Ctrl-C) before the end
  // The options failed their Check(): nothing was run, `warnings` holds every problem.
  bool refused = false;
  std::vector<std::string> warnings;
  SolverMethod method = SolverMethod::kLm;
  ParamVector initial{};
  ParamVector values{};
  ParamFlags optimized{};
  double dev_mm = 0.0;          // exact plate, gated, final
  double dev_initial_mm = 0.0;  // the same at the initial values
  double gate_mm = 0.0;
  DevSummary final_dev;  // the final exact-plate DEV with the moments of its deviations
  size_t points_in_data = 0;
  size_t points_used = 0;      // after clipping and reduction
  size_t points_accepted = 0;  // by the final gate
  size_t points_rejected = 0;
  size_t profiles_used = 0;
  int iterations = 0;  // all stages (Powell: sweeps)
  // LM: Ceres' residual and Jacobian evaluations of the whole problem; Powell: evaluations of
  // the merit DEV over all points (jacobian_evaluations 0).
  long evaluations = 0;
  long jacobian_evaluations = 0;
  // Where the hand-eye and the plate starts came from (`initial` holds them either way) and,
  // for "auto", the search's record (solver/auto_start.h).
  StartSource hand_eye_start = StartSource::kGiven;
  StartSource plate_start = StartSource::kGiven;
  std::optional<AutoStartResult> auto_start;
  bool auto_start_fallback =
      false;  // the search ran for a failed fit (fallback_to_auto_start, both methods)
  std::vector<StageRecord> stages;
  std::vector<ShiftSearchRecord> shift_searches;  // LM: every pitch-shift search, in order
  std::vector<AttemptRecord> attempts;            // LM: both runs when a failed fit was retried
  // LM: the parameters held at their start values for (nearly) null directions
  // (solver/gauge.h); `optimized` marks them false.
  std::vector<GaugeHold> gauge;
  // LM: the plate's twin kept (solver/pitch_shift.h): quarter turns about Z_R from the fit's
  // own, how many of the four fit exactly as well, the angle from the start's plate rotation.
  int plate_quarter_turns = 0;
  int plate_exact_twins = 1;
  double plate_twin_distance_deg = 0.0;
  std::vector<IterationRecord> history;
  // At the solution (options.uncertainty): the parameters' covariance and what the data
  // cannot tell apart. Not computed when the fit was refused or interrupted.
  CovarianceEstimate covariance;
  // The Newton step left at the solution, from the uncertainty's sums there
  // (solver/closing_step.h, RemainingStep): its length in noise-only std and its largest
  // share of a parameter's reported std; NaN: not computed.
  double final_step_std = std::nan("");
  double final_step_max_share = std::nan("");
  // The closing step left more than solver.final_step_tolerance_std: the final stage was run
  // again to Ceres' function tolerance from where it landed (the figures above are then the
  // second run's).
  bool closing_step_redone = false;
  Identifiability identifiability;
  GumBudget gum;
  double seconds_setup = 0.0;
  double seconds_solve = 0.0;
  double seconds_uncertainty = 0.0;
  double seconds_total = 0.0;

  // The plan of the attempt kept ("plan" when only the plan ran; solver/start_attempts.h).
  std::string KeptAttempt() const {
    for (const AttemptRecord& a : attempts) {
      if (a.kept) return a.plan;
    }
    return "plan";
  }
};

using IterationCallbackFn = std::function<void(const IterationRecord&)>;

}  // namespace lpcal

#endif  // LPCAL_SOLVER_CALIBRATION_RESULT_H_
