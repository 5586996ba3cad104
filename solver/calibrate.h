// One-step calibration (the paper's section 4.3). With method "powell" the paper's own
// // optimizer runs instead (solver/powell_calibration.h); what follows describes "lm", the
// default: minimize sum_i rho(e_i^2) over the free parameters, e_i = Ref_b(X_R, Y_R) - Z_R of every
// detected point (solver/profile_cost.h), rho = Huber per point (solver/point_loss.h), by
// Levenberg-Marquardt with dense normal Cholesky, in stages (calibration_options.h): a coarse
// stage on the box-blurred plate (poses only), then the smooth plate of decreasing blend width
// b; the final stage minimizes the squares that the paper's gate accepts. Fixed parameters
// are held by ceres::SubsetManifold (a whole block: constant). The result's DEV is the
// paper's: exact plate, gated (solver/deviation.h). docs/model.md#solver has the figures.
#ifndef LPCAL_SOLVER_CALIBRATE_H_
#define LPCAL_SOLVER_CALIBRATE_H_

#include <ceres/problem.h>

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "model/parameters.h"
#include "model/scan_set.h"
#include "solver/calibration_options.h"
#include "solver/covariance.h"
#include "solver/deviation.h"
#include "solver/gum_budget.h"
#include "solver/identifiability.h"
#include "solver/observations.h"
#include "solver/point_loss.h"
#include "solver/profile_cost.h"

namespace lpcal {

// The Ceres problem over one set of observations. Owns the parameter storage, laid out in
// three blocks (intrinsics, flange_from_sensor, base_from_plate) of the ParamVector.
class CalibrationProblem {
 public:
  CalibrationProblem(const Observations& obs, const CalibrationOptions& options);

  // A problem on the plate `surface` with `loss` on every point,
  // over every `profile_stride`-th profile; with `extrinsics_only` the intrinsics are held.
  // The detection form's scales (solver/profile_cost.h) are taken at the current values and
  // kept here: the problem must not outlive this object or the next Build().
  std::unique_ptr<ceres::Problem> Build(const PlateSurface& surface, const PointLoss& loss,
                                        int profile_stride = 1, bool extrinsics_only = false,
                                        ResidualForm form = ResidualForm::kHeight);

  ParamVector values() const { return values_; }
  void set_values(const ParamVector& v) { values_ = v; }
  double* intrinsics() { return values_.data() + kIntrinsicOffset; }
  double* hand_eye() { return values_.data() + kHandEyeOffset; }
  double* plate() { return values_.data() + kPlateOffset; }
  const Observations& observations() const { return obs_; }

 private:
  const Observations& obs_;
  const CalibrationOptions& options_;
  ParamVector values_;
  std::vector<double> scales_;  // per point of obs_, the detection form's s_i
};

// One iteration of LM (a stage's Ceres iteration) or one sweep of Powell's method (stage:
// the local minimization, the first or a restart).
struct IterationRecord {
  std::string method = "lm";
  int stage = 0;
  int stages = 0;         // in this calibration
  int iteration = 0;      // within the stage
  double blend_mm = 0.0;  // smooth stage: blend width
  double blur_mm = 0.0;   // coarse stage: blur half-width
  double cost = 0.0;      // Ceres' robust cost
  double dev_mm = 0.0;    // exact, gated, over the stage's points (NaN if not computed)
  double seconds = 0.0;   // since the start of the calibration
  long evaluations = 0;   // Powell: merit evaluations so far (LM: 0)
};

struct StageRecord {
  double blend_mm = 0.0;
  double blur_mm = 0.0;
  bool extrinsics_only = false;
  double huber_scale_mm = 0.0;      // 0: no Huber loss
  double gate_mm = 0.0;             // > 0: squares gated at this |e| (the final stage)
  std::string residual = "height";  // "height" or "detection" (solver/profile_cost.h)
  int profile_stride = 1;           // every n-th profile was used in this stage
  int iterations = 0;
  std::string termination;
  std::string message;  // Ceres' (or the Powell search's) reason for ending the stage
  double dev_mm = 0.0;
  long evaluations = 0;  // LM: residual evaluations; Powell: merit evaluations
  double seconds = 0.0;
  // Ceres' own breakdown of the stage.
  double seconds_residuals = 0.0;
  double seconds_jacobians = 0.0;
  double seconds_linear_solver = 0.0;
  double seconds_minimizer = 0.0;
};

struct CalibrationResult {
  bool converged = false;
  bool cancelled = false;  // stopped on request (Ctrl-C) before the end
  std::vector<std::string> warnings;
  std::string method = "lm";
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
  std::vector<StageRecord> stages;
  std::vector<IterationRecord> history;
  // At the solution (options.uncertainty): the parameters' covariance and what the data
  // cannot tell apart. Not computed when the fit was refused or interrupted.
  CovarianceEstimate covariance;
  Identifiability identifiability;
  GumBudget gum;
  double seconds_setup = 0.0;
  double seconds_solve = 0.0;
  double seconds_uncertainty = 0.0;
  double seconds_total = 0.0;
};

using IterationCallbackFn = std::function<void(const IterationRecord&)>;

// options must pass Check() (CHECKed). Data problems (no point, no point on the plate, …)
// end as a result with converged = false and a warning, never as a crash. When *cancel turns
// true the solve stops after the iteration (LM) or sweep (Powell) under way: the result is
// then cancelled and not converged.
CalibrationResult Calibrate(const ScanSet& scans, const CalibrationOptions& options,
                            const IterationCallbackFn& on_iteration = {},
                            const std::atomic<bool>* cancel = nullptr);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_CALIBRATE_H_
