// The default method (solver/method.h): minimize sum_i rho(r_i^2) over the free parameters,
// r_i every detected point's residual through the transform chain (solver/profile_cost.h),
// by Ceres' Levenberg-Marquardt with dense normal Cholesky, in stages (the plan below, from
// calibration_options.h's LmOptions):
//   coarse   the box-blurred plate of each blur_schedule_mm half-width, the poses only
//            (intrinsics held), every blur_profile_stride-th profile, Huber loss; in the
//            retry (below) the first blur once more before, the hand-eye rotation held too
//            (the plate and the hand-eye translation find the plane first; a hand-eye start
//            tens of degrees off otherwise lets the coarse fit turn the laser line along the
//            scan motion, where every scan's points collapse onto one line that any plane
//            holds: solver/calibration_options.h);
//   blend    the smooth plate (model/plate.h) of each blend_schedule_mm width, wide to fine,
//            every stage_profile_stride[k]-th profile, Huber loss (or none);
//   final    the last blend stage: every profile, the configured residual form
//            (final_stage_residual), Huber's loss (final_stage_loss) or, with
//            final_stage_gated, the squares that the paper's gate (eq. 17) accepts at its start.
// Before the first stage that frees the intrinsics, a free parameter on a (nearly) null
// direction is held at its start value for the rest of the plan (solver/gauge.h).
// A stride is lowered (down to 1) where it would leave fewer than 4 profiles per parameter
// or fewer than min_stage_points points, and raised where a stage before the final one would
// take more than max_stage_points points. After every blend stage the plate's whole-pitch
// shifts are searched (solver/pitch_shift.h). A failed fit runs again from the automatic
// start, then, if the best still fails, from the same start with the rotation held first
// (lm.retry_with_hand_eye_rotation_held); the best by the truncated score is kept
// (solver/start_attempts.h, shared with Powell). Fixed
// parameters are held by ceres::SubsetManifold (a whole block: constant). The Huber scale is set at
// each stage's start (calibration_options.h).
#ifndef LPCAL_SOLVER_LM_CALIBRATION_H_
#define LPCAL_SOLVER_LM_CALIBRATION_H_

#include <ceres/problem.h>

#include <memory>
#include <vector>

#include "model/parameters.h"
#include "model/plate.h"
#include "solver/calibration_options.h"
#include "solver/closing_step.h"
#include "solver/method.h"
#include "solver/observations.h"
#include "solver/point_loss.h"
#include "solver/types.h"

namespace lpcal {

// Per parameter block (intrinsics, flange_from_sensor, base_from_plate) the indices held
// fixed: not `optimize`d, or held by the stage (its intrinsics, or the hand-eye rotation).
// A SubsetManifold's fixed indices; every index: a constant block.
std::vector<std::vector<int>> HeldColumns(const ParamFlags& optimize, bool extrinsics_only = false,
                                          bool hold_hand_eye_rotation = false);

// The Ceres problem over one set of observations. Owns the parameter storage, laid out in
// three blocks (intrinsics, flange_from_sensor, base_from_plate) of the ParamVector.
class CalibrationProblem {
 public:
  CalibrationProblem(const Observations& obs, const CalibrationOptions& options);

  // A problem on the plate `surface` with `loss` on every point,
  // over every `profile_stride`-th profile; with `extrinsics_only` the intrinsics are held,
  // with `hold_hand_eye_rotation` also RX_SZ, RY_SZ, RZ_SZ.
  // The detection form's scales (solver/profile_cost.h) are taken at the current values
  // (`slopes`, when the caller has them from Slopes() with the same stride; else computed
  // here, with their roots) and kept here: the problem must not outlive this object or the
  // next Build(). `slots` (compressed blocks only; else left empty): each block's Gram
  // matrix at its Jacobian evaluations (solver/closing_step.h), one slot per block in order.
  std::unique_ptr<ceres::Problem> Build(const PlateSurface& surface, const PointLoss& loss,
                                        int profile_stride = 1, bool extrinsics_only = false,
                                        ResidualForm form = ResidualForm::kHeight,
                                        bool hold_hand_eye_rotation = false,
                                        std::vector<double> slopes = {},
                                        std::vector<double> roots = {}, GramSlots* slots = nullptr);

  // s_i = de/dv of every point of every `profile_stride`-th profile at the current values
  // (the detection form's scales, ProfileCost::DetectionScales; NaN where no root or in the
  // profiles skipped), in the order of obs_'s points.
  // `roots` (if given): the model's rows v^_i found with them (NaN where none), which Build
  // hands to the stage's costs so that their first evaluation need not find them again.
  std::vector<double> Slopes(const PlateSurface& surface, int profile_stride = 1,
                             std::vector<double>* roots = nullptr) const;

  // The roots kept by the costs of the last Build()'s problem (while it lives), per point of
  // obs_ (NaN where none, or in the profiles it skipped): the roots of its last evaluation.
  // (In float: FinalStageRows, solver/covariance.h.)
  std::vector<float> RootsKept() const;
  // The detection form's s_i of the last Build() (per point of obs_, NaN where none), moved
  // out: only once its problem is gone.
  std::vector<double> TakeScales() { return std::move(scales_); }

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
  // The last Build()'s profile costs (owned by its problem), per profile; nullptr: skipped.
  std::vector<const ProfileCost*> profile_costs_;
};

// One stage of the plan (the header's list), as data.
struct LmStage {
  PlateSurface surface;
  int profile_stride = 1;  // after the lowering rule
  bool extrinsics_only = false;
  bool hold_hand_eye_rotation = false;  // the first coarse stage (the header's list)
  bool is_final = false;
  ResidualForm form = ResidualForm::kHeight;
  double function_tolerance = 0.0;
};

std::vector<LmStage> PlanLmStages(const Observations& obs, const CalibrationOptions& options,
                                  bool hold_hand_eye_rotation_first = false);

// The staged solve (solver/method.h). converged: the final stage's Ceres termination is
// CONVERGENCE.
MethodOutcome RunLm(const Observations& obs, const CalibrationOptions& options,
                    const MethodContext& context);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_LM_CALIBRATION_H_
