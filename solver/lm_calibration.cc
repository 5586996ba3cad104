#include "solver/lm_calibration.h"

#include <ceres/iteration_callback.h>
#include <ceres/manifold.h>
#include <ceres/solver.h>
#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "solver/compressed_cost.h"
#include "solver/covariance.h"
#include "solver/detection_noise.h"
#include "solver/deviation.h"
#include "solver/gauge.h"
#include "solver/median.h"
#include "solver/pitch_shift.h"
#include "solver/profile_cost.h"
#include "solver/start_attempts.h"

namespace lpcal {

namespace {

ceres::LinearSolverType ToCeres(LinearSolver s) {
  switch (s) {
    case LinearSolver::kDenseNormalCholesky:
      return ceres::DENSE_NORMAL_CHOLESKY;
    case LinearSolver::kDenseQr:
      return ceres::DENSE_QR;
    case LinearSolver::kCgnr:
      return ceres::CGNR;
    case LinearSolver::kSparseNormalCholesky:
      return ceres::SPARSE_NORMAL_CHOLESKY;
  }
  return ceres::DENSE_NORMAL_CHOLESKY;
}

// Records every Ceres iteration (with the exact DEV over the stage's points, if asked) and
// stops the solve on request.
class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(CalibrationProblem* problem, const CalibrationOptions& options, int stage,
                   int stages, const LmStage& plan, const MethodContext& context,
                   MethodOutcome* outcome, const GramSlots* slots = nullptr)
      : problem_(problem),
        options_(options),
        stage_(stage),
        stages_(stages),
        plan_(plan),
        context_(context),
        outcome_(outcome),
        slots_(slots) {}

  // The closing step decided (solver/closing_step.h): over slots->columns; empty: none.
  const Eigen::VectorXd& closing_step() const { return closing_step_; }
  double closing_lambda() const { return closing_lambda_; }
  double closing_predicted() const { return closing_predicted_; }

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    IterationRecord r;
    r.method = SolverMethod::kLm;
    r.stage = stage_;
    r.stages = stages_;
    r.iteration = summary.iteration;
    r.blend_mm = plan_.surface.blend_mm;
    r.blur_mm = plan_.surface.blur_mm;
    r.cost = summary.cost;
    r.dev_mm = std::nan("");
    if (options_.lm.dev_every_iteration) {  // over the points of the stage, at most ~kLogDevPoints
      const Observations& obs = problem_->observations();
      const size_t points = obs.NumPoints() / static_cast<size_t>(plan_.profile_stride);
      const int thin = static_cast<int>(std::max<size_t>(1, points / kLogDevPoints));
      r.dev_mm = ExactDev(obs, problem_->values(), options_, plan_.profile_stride * thin).dev_mm;
      r.dev_thin = thin;
    }
    r.seconds = context_.Seconds();
    outcome_->history.push_back(r);
    if (context_.on_iteration) context_.on_iteration(r);
    if (context_.cancel && context_.cancel->load()) {
      outcome_->cancelled = true;
      return ceres::SOLVER_ABORT;
    }
    // The stop in std (solver/closing_step.h): after an accepted step (or the first
    // evaluation) the slots hold the Jacobian at the current point; a rejected step leaves
    // the point and its decrement as they were.
    if (slots_ != nullptr && summary.step_is_successful) {
      const NewtonDecrement d = DecrementFromSlots(*slots_, problem_->values());
      double predicted = 0.0;
      if (d.valid && TakeClosingStep(d.lambda, previous_lambda_,
                                     options_.lm.final_step_tolerance_std, &predicted)) {
        closing_step_ = d.step;
        closing_lambda_ = d.lambda;
        closing_predicted_ = predicted;
        return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
      }
      previous_lambda_ = d.valid ? d.lambda : 0.0;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  CalibrationProblem* problem_;
  const CalibrationOptions& options_;
  const int stage_;
  const int stages_;
  const LmStage& plan_;
  const MethodContext& context_;
  MethodOutcome* outcome_;
  const GramSlots* slots_;
  double previous_lambda_ = 0.0;
  Eigen::VectorXd closing_step_;
  double closing_lambda_ = std::nan("");
  double closing_predicted_ = std::nan("");
};

}  // namespace

std::vector<std::vector<int>> HeldColumns(const ParamFlags& optimize, bool extrinsics_only,
                                          bool hold_hand_eye_rotation) {
  constexpr int kOffsets[3] = {kIntrinsicOffset, kHandEyeOffset, kPlateOffset};
  constexpr int kSizes[3] = {kNumIntrinsics, kPoseSize, kPoseSize};
  std::vector<std::vector<int>> held(3);
  for (int b = 0; b < 3; ++b) {
    for (int i = 0; i < kSizes[b]; ++i) {
      const bool hold = (extrinsics_only && kOffsets[b] == kIntrinsicOffset) ||
                        (hold_hand_eye_rotation && kOffsets[b] == kHandEyeOffset && i >= 3);
      if (hold || !optimize[kOffsets[b] + i]) held[b].push_back(i);
    }
  }
  return held;
}

CalibrationProblem::CalibrationProblem(const Observations& obs, const CalibrationOptions& options)
    : obs_(obs), options_(options), values_(options.values) {}

std::vector<double> CalibrationProblem::Slopes(const PlateSurface& surface, int profile_stride,
                                               std::vector<double>* roots) const {
  CHECK_GE(profile_stride, 1);
  std::vector<double> slopes(obs_.NumPoints(), std::nan(""));
  if (roots) roots->assign(obs_.NumPoints(), std::nan(""));
  const double* parameters[3] = {values_.data() + kIntrinsicOffset, values_.data() + kHandEyeOffset,
                                 values_.data() + kPlateOffset};
  ParallelFor(obs_.profiles.size(), options_.lm.threads, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      if (k % static_cast<size_t>(profile_stride) != 0) continue;
      const ProfileObservation& p = obs_.profiles[k];
      const std::unique_ptr<ProfileCost> cost(ProfileCost::Of(obs_, p, options_.plate, surface));
      cost->DetectionScales(parameters, slopes.data() + p.begin,
                            roots ? roots->data() + p.begin : nullptr);
    }
  });
  return slopes;
}

std::vector<float> CalibrationProblem::RootsKept() const {
  std::vector<float> roots(obs_.NumPoints(), std::nanf(""));
  std::vector<double> profile;
  for (size_t k = 0; k < profile_costs_.size(); ++k) {
    if (!profile_costs_[k]) continue;
    const ProfileObservation& p = obs_.profiles[k];
    profile.resize(p.end - p.begin);
    profile_costs_[k]->RootsKept(profile.data());
    std::copy(profile.begin(), profile.end(), roots.begin() + p.begin);
  }
  return roots;
}

std::unique_ptr<ceres::Problem> CalibrationProblem::Build(
    const PlateSurface& surface, const PointLoss& loss, int profile_stride, bool extrinsics_only,
    ResidualForm form, bool hold_hand_eye_rotation, std::vector<double> slopes,
    std::vector<double> roots, GramSlots* slots) {
  CHECK_GE(profile_stride, 1);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  auto problem = std::make_unique<ceres::Problem>(po);
  const bool detection = form == ResidualForm::kDetection;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs(obs_.profiles.size());
  // s_i at the current values, every used profile (the caller's, when it has them).
  scales_.clear();
  std::vector<double> own_roots;  // the roots found with the scales here
  const bool own = slopes.empty();
  if (detection) {
    scales_ = own ? Slopes(surface, profile_stride, &own_roots) : std::move(slopes);
  }
  const std::vector<double>& kept = own ? own_roots : roots;
  CHECK(!detection || scales_.size() == obs_.NumPoints());
  CHECK(kept.empty() || kept.size() == obs_.NumPoints());
  const double* at[3] = {intrinsics(), hand_eye(), plate()};
  // The held columns of each block (a SubsetManifold's fixed indices; all: constant).
  struct Block {
    double* data;
    int offset, size;
  };
  const Block blocks[3] = {Block{intrinsics(), kIntrinsicOffset, kNumIntrinsics},
                           Block{hand_eye(), kHandEyeOffset, kPoseSize},
                           Block{plate(), kPlateOffset, kPoseSize}};
  const std::vector<std::vector<int>> held =
      HeldColumns(options_.optimize, extrinsics_only, hold_hand_eye_rotation);
  profile_costs_.assign(obs_.profiles.size(), nullptr);
  if (slots != nullptr) {  // sized once: the blocks keep pointers into it
    *slots = GramSlots();
    if (options_.lm.compress_jacobian) {
      slots->blocks.resize((obs_.profiles.size() + profile_stride - 1) / profile_stride);
    }
  }
  for (size_t k = 0; k < obs_.profiles.size(); k += profile_stride) {
    const ProfileObservation& p = obs_.profiles[k];
    ProfileCost* profile = ProfileCost::Of(obs_, p, options_.plate, surface, loss.ForProfile(k),
                                           detection ? scales_.data() + p.begin : nullptr);
    profile_costs_[k] = profile;
    if (detection && !kept.empty()) profile->KeepRoots(at, kept.data() + p.begin);
    ceres::CostFunction* cost = profile;
    if (options_.lm.compress_jacobian) {
      CompressedCost* compressed = new CompressedCost(cost, held);
      if (slots != nullptr) {
        if (slots->columns.empty()) slots->columns = compressed->ActiveParams();
        compressed->set_slot(&slots->blocks[k / profile_stride]);
      }
      cost = compressed;
    }
    costs[k].reset(cost);
  }
  for (std::unique_ptr<ceres::CostFunction>& cost : costs) {
    if (cost) problem->AddResidualBlock(cost.release(), nullptr, intrinsics(), hand_eye(), plate());
  }
  for (int k = 0; k < 3; ++k) {
    const Block& b = blocks[k];
    if (static_cast<int>(held[k].size()) == b.size) {
      problem->SetParameterBlockConstant(b.data);
    } else if (!held[k].empty()) {
      problem->SetManifold(b.data, new ceres::SubsetManifold(b.size, held[k]));
    }
  }
  return problem;
}

std::vector<LmStage> PlanLmStages(const Observations& obs, const CalibrationOptions& options,
                                  bool hold_hand_eye_rotation_first) {
  const LmOptions& lm = options.lm;
  std::vector<LmStage> plan;
  bool any_pose_free = false;
  for (int i = kHandEyeOffset; i < kNumParams; ++i) any_pose_free |= options.optimize[i];
  bool hand_eye_rotation_free = false;
  for (int i = kRXSZ; i <= kRZSZ; ++i) hand_eye_rotation_free |= options.optimize[i];
  bool plate_free = false;
  for (int i = kPlateOffset; i < kNumParams; ++i) plate_free |= options.optimize[i];
  if (any_pose_free) {  // the coarse stages move only the poses
    if (hold_hand_eye_rotation_first && hand_eye_rotation_free && plate_free &&
        !lm.blur_schedule_mm.empty()) {
      LmStage s;
      s.surface = PlateSurface::Blurred(lm.blur_schedule_mm.front());
      s.profile_stride = lm.blur_profile_stride;
      s.extrinsics_only = true;
      s.hold_hand_eye_rotation = true;
      s.function_tolerance = lm.coarse_stage_function_tolerance;
      plan.push_back(s);
    }
    for (double blur : lm.blur_schedule_mm) {
      LmStage s;
      s.surface = PlateSurface::Blurred(blur);
      s.profile_stride = lm.blur_profile_stride;
      s.extrinsics_only = true;
      s.function_tolerance = lm.coarse_stage_function_tolerance;
      plan.push_back(s);
    }
  }
  for (size_t k = 0; k < lm.blend_schedule_mm.size(); ++k) {
    LmStage s;
    s.surface = PlateSurface(lm.blend_schedule_mm[k]);
    s.profile_stride = k < lm.stage_profile_stride.size() ? lm.stage_profile_stride[k] : 1;
    s.function_tolerance = lm.early_stage_function_tolerance;
    plan.push_back(s);
  }
  // Coarse and wide stages only bring the fit into the basin: a subset of the profiles is
  // enough, as long as at least 4 profiles per parameter of the scans' model (image_v: the
  // paper's 24; sensor_xz: sx, sz and the two poses) and min_stage_points remain.
  const size_t model_params = obs.sensor_xz ? kNumParams - kNumCameraIntrinsics : kNumParams - 2;
  const size_t n_points = obs.NumPoints();
  const size_t most =
      std::min<size_t>(obs.profiles.size() / (4 * model_params),
                       n_points / static_cast<size_t>(std::max(1, lm.min_stage_points)));
  // And no stage before the final one takes more than max_stage_points points (the
  // stride's ceiling of N / max_stage_points, within the floors above).
  const size_t cap = static_cast<size_t>(std::max(1, lm.max_stage_points));
  const size_t at_least = (n_points + cap - 1) / cap;
  for (size_t k = 0; k < plan.size(); ++k) {
    size_t stride = static_cast<size_t>(std::max(1, plan[k].profile_stride));
    if (k + 1 < plan.size()) stride = std::max(stride, at_least);
    plan[k].profile_stride = static_cast<int>(std::max<size_t>(1, std::min(stride, most)));
  }
  // The stage before the final one only brings the final stage near its optimum
  // (calibration_options.h, stage_before_final_function_tolerance).
  if (plan.size() >= 2 && !plan[plan.size() - 2].extrinsics_only) {
    plan[plan.size() - 2].function_tolerance = lm.stage_before_final_function_tolerance;
  }
  LmStage& last = plan.back();
  last.is_final = true;
  last.form = lm.final_stage_residual;
  last.function_tolerance = lm.function_tolerance;
  return plan;
}

namespace {

// Ceres' first trust-region radius for a stage that starts near its optimum (SolveStage).
constexpr double kNearStartTrustRegion = 1e6;

// The least points the final stage's Huber measures sigma_v from (PerPointHuber).
constexpr size_t kLossNoisePoints = 1000000;

// The final stage's automatic Huber with its per-point scale (solver/point_loss.h): sigma_v
// measured from the flat-top second differences (solver/detection_noise.h) and tau from the
// residuals; one c (FinalStageLoss) where sigma_v cannot be measured.
// `slopes`, `roots`: CalibrationProblem::Slopes at cp's values and its roots v^_i (the stage's
// problem uses them too); tau_j of each profile from its points' d_i = s_i (v_i - v^_i), the
// detection residual the loss acts on (solver/profile_cost.h), tau over all of them for the
// points without slope and the profiles too small for their own (point_loss.h).
PointLoss PerPointHuber(const Observations& obs, const CalibrationOptions& options,
                        const PlateSurface& surface, int profile_stride, int threads,
                        const CalibrationProblem& cp, const std::vector<double>& slopes,
                        const std::vector<double>& roots,
                        const std::function<double()>& robust_sigma) {
  // sigma_v from every k-th profile, at least kLossNoisePoints points: here it only sets the
  // loss' scale (the result's sigma_v is measured again at the solution over every profile,
  // solver/covariance.h); at full density every 4th profile holds about a quarter of
  // the 263,207 second differences measured over all of them, so a median good to ~0.5 %
  // (1.25 / sqrt(n)), against the factor 3 the loss puts on it.
  const int noise_stride =
      static_cast<int>(std::max<size_t>(1, obs.NumPoints() / kLossNoisePoints));
  const DetectionNoise noise =
      MeasureDetectionNoise(obs, cp.values(), options.plate, threads, noise_stride);
  auto one_c = [&] { return FinalStageLoss(options.lm, robust_sigma, options.gate.max_dz_mm); };
  if (noise.triplets < kMinNoiseTriplets || !(noise.sigma_v > 0.0)) return one_c();
  // tau from every k-th profile of the stage's, about kResidualFloorPoints points (a residual
  // pass over all of them cost 0.2 s at full density for the 1e5 ResidualFloor keeps).
  const size_t k_profiles =
      static_cast<size_t>(profile_stride) *
      std::max<size_t>(
          1, obs.NumPoints() / static_cast<size_t>(profile_stride) / kResidualFloorPoints);
  const std::vector<double> e =
      PlateResiduals(obs, cp.values(), options.plate, surface, threads, k_profiles);
  std::vector<double> e_slopes;  // the slopes of the same points, in the same order
  e_slopes.reserve(e.size());
  for (size_t j = 0; j < obs.profiles.size(); j += k_profiles) {
    const ProfileObservation& po = obs.profiles[j];
    e_slopes.insert(e_slopes.end(), slopes.begin() + po.begin, slopes.begin() + po.end);
  }
  CHECK_EQ(e_slopes.size(), e.size());
  const double tau = ResidualFloor(e, e_slopes, noise.sigma_v);
  // s_ref from every k-th point, about kResidualFloorPoints of them (as tau: a median of 1e5
  // is good to ~0.4 %; over all 4.2 M points at full density it cost 0.2 s).
  const size_t k_points = std::max<size_t>(1, slopes.size() / kResidualFloorPoints);
  std::vector<double> magnitude;
  magnitude.reserve(slopes.size() / k_points + 1);
  for (size_t i = 0; i < slopes.size(); i += k_points) {
    if (std::isfinite(slopes[i])) magnitude.push_back(std::abs(slopes[i]));
  }
  if (magnitude.empty()) return one_c();
  const double k = options.lm.huber_auto_factor;
  const double s_ref = Median(magnitude);
  const double detection_px = k * noise.sigma_v, floor_mm = k * tau;
  const double c =
      std::max(options.lm.huber_min_scale_mm, std::hypot(detection_px * s_ref, floor_mm));
  PointLoss loss =
      PointLoss::Huber(c, detection_px, std::max(floor_mm, 0.0), options.gate.max_dz_mm);
  // Each profile's own tau_j (point_loss.h), from the points the stage holds.
  std::vector<double> floors =
      ProfileResidualFloors(obs, slopes, roots, noise.sigma_v, tau, profile_stride, threads);
  for (double& f : floors) f *= k;
  loss.profile_floor_mm = std::make_shared<const std::vector<double>>(std::move(floors));
  return loss;
}

// One stage of the plan from cp's values: the loss (the gate after `dev_before` for the final
// stage, else Huber at the stage's start), Ceres' LM, and the stage's record. Iterations go to
// `outcome` (history, counters, warnings); `usable`/`cancelled` are set there.
StageRecord SolveStage(const Observations& obs, const CalibrationOptions& options,
                       const MethodContext& context, int threads, const LmStage& ls, int index,
                       int stages, const DevSummary& dev_before, CalibrationProblem* cp,
                       MethodOutcome* outcome) {
  const double t_stage = context.Seconds();
  StageRecord stage;
  stage.blend_mm = ls.surface.blend_mm;
  stage.blur_mm = ls.surface.blur_mm;
  stage.extrinsics_only = ls.extrinsics_only;
  stage.profile_stride = ls.profile_stride;
  stage.residual = ls.form;
  PointLoss loss = PointLoss::Squared();
  std::vector<double> slopes, roots;  // the detection form's s_i and v^_i, when computed here
  if (ls.is_final && options.lm.final_stage_gated) {
    stage.gate_mm = dev_before.gate_mm;
    loss = PointLoss::Gated(dev_before.gate_mm);
  } else {
    auto robust_sigma = [&] {
      return RobustSigma(PlateResiduals(obs, cp->values(), options.plate, ls.surface, threads,
                                        ls.profile_stride));  // the stage's own points
    };
    if (!ls.is_final) {
      loss = ConfiguredLoss(options.lm, robust_sigma);
    } else if (options.lm.final_stage_loss == LossType::kHuber &&
               options.lm.huber_scale_mm <= 0.0 && ls.form == ResidualForm::kDetection &&
               !obs.sensor_xz) {
      slopes = cp->Slopes(ls.surface, ls.profile_stride, &roots);
      loss = PerPointHuber(obs, options, ls.surface, ls.profile_stride, threads, *cp, slopes, roots,
                           robust_sigma);
    } else {
      loss = FinalStageLoss(options.lm, robust_sigma, options.gate.max_dz_mm);
    }
    stage.loss = ls.is_final ? options.lm.final_stage_loss : options.lm.loss;
    stage.loss_scale_mm = loss.scale;
    stage.loss_detection_px = loss.detection_px;
    stage.loss_floor_mm = loss.floor_mm;
    stage.loss_profile_floor_mm = loss.profile_floor_mm;
  }
  // The final stage's stop in std (solver/closing_step.h), on the compressed blocks.
  const bool closing =
      ls.is_final && options.lm.compress_jacobian && options.lm.final_step_tolerance_std > 0.0;
  GramSlots slots;
  std::unique_ptr<ceres::Problem> problem = cp->Build(
      ls.surface, loss, ls.profile_stride, ls.extrinsics_only, ls.form, ls.hold_hand_eye_rotation,
      std::move(slopes), std::move(roots), closing ? &slots : nullptr);

  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ToCeres(options.lm.linear_solver);
  so.num_threads = threads;
  so.max_num_iterations = options.lm.max_iterations_per_stage;
  so.function_tolerance = ls.function_tolerance;
  so.parameter_tolerance = options.lm.parameter_tolerance;
  so.gradient_tolerance = options.lm.gradient_tolerance;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.update_state_every_iteration = true;
  ProgressCallback callback(cp, options, index, stages, ls, context, outcome,
                            closing ? &slots : nullptr);
  so.callbacks.push_back(&callback);

  // The final stage starts near its optimum, where the Gauss-Newton model holds (the actual
  // over the predicted decrease 1.03-1.07): Ceres' default first radius (1e4) damps that
  // first step, measured on the paper preset at full density a step ratio of 0.08 against
  // 0.045 undamped (docs/benchmarks.md).
  if (ls.is_final) so.initial_trust_region_radius = kNearStartTrustRegion;
  ceres::Solver::Summary summary;
  ceres::Solve(so, problem.get(), &summary);
  const bool closed = summary.termination_type == ceres::USER_SUCCESS &&
                      callback.closing_step().size() == static_cast<int>(slots.columns.size()) &&
                      !slots.columns.empty();
  // The roots of the final stage's last evaluation, the starts of the covariance's Newton at
  // its solution (solver/covariance.h, FinalStageRows).
  if (ls.is_final && ls.form == ResidualForm::kDetection && !obs.sensor_xz &&
      ls.profile_stride == 1) {
    outcome->final_rows.roots = cp->RootsKept();
    problem.reset();  // its costs point into the scales
    const std::vector<double> scales = cp->TakeScales();
    outcome->final_rows.scales.assign(scales.begin(), scales.end());
  } else if (ls.is_final) {
    outcome->final_rows = FinalStageRows();
  }
  stage.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
  stage.termination = ceres::TerminationTypeToString(summary.termination_type);
  stage.message = summary.message;
  if (closed) {  // the closing Gauss-Newton step, after the roots' capture (their warm start)
    ParamVector v = cp->values();
    for (size_t t = 0; t < slots.columns.size(); ++t) {
      v[slots.columns[t]] += callback.closing_step()[static_cast<int>(t)];
    }
    cp->set_values(v);
    stage.closing_step_std = callback.closing_lambda();
    stage.closing_predicted_std = callback.closing_predicted();
    std::ostringstream m;
    m.precision(3);
    m << "closing Gauss-Newton step taken: " << stage.closing_step_std
      << " noise-only std left before it, about " << stage.closing_predicted_std
      << " expected after it (solver.final_step_tolerance_std "
      << options.lm.final_step_tolerance_std << ")";
    stage.message = m.str();
    stage.termination = "CONVERGENCE";
  }
  outcome->iterations += stage.iterations;
  stage.evaluations = summary.num_residual_evaluations;
  outcome->evaluations += std::max(0, summary.num_residual_evaluations);
  outcome->jacobian_evaluations += std::max(0, summary.num_jacobian_evaluations);
  if (outcome->cancelled) {
    outcome->warnings.push_back("interrupted during stage " + std::to_string(index) +
                                ": the result is incomplete");
  } else if (!summary.IsSolutionUsable()) {
    outcome->usable = false;
    outcome->warnings.push_back("stage " + std::to_string(index) + " failed: " + summary.message);
  }
  if (ls.is_final) {
    outcome->converged = summary.termination_type == ceres::CONVERGENCE || closed;
    if (summary.termination_type == ceres::NO_CONVERGENCE) {
      outcome->warnings.push_back(
          "Levenberg-Marquardt did not converge within " +
          std::to_string(options.lm.max_iterations_per_stage) +
          " iterations of the final stage; a parameter may be unobservable with this data "
          "(fix it in the configuration) or the initial values are too far off");
    }
  }
  stage.seconds = context.Seconds() - t_stage;
  stage.seconds_residuals = summary.residual_evaluation_time_in_seconds;
  stage.seconds_jacobians = summary.jacobian_evaluation_time_in_seconds;
  stage.seconds_linear_solver = summary.linear_solver_time_in_seconds;
  stage.seconds_minimizer = summary.minimizer_time_in_seconds;
  return stage;
}

ShiftSearchRecord RecordOf(const PitchShiftResult& shift, int stage) {
  ShiftSearchRecord record;
  record.stage = stage;
  record.shift_x = shift.shift_x;
  record.shift_y = shift.shift_y;
  record.score_current = shift.score_current;
  record.score_best = shift.score_best;
  record.points = shift.points;
  record.ambiguous = shift.ambiguous;
  return record;
}

// The gauge's holds (solver/gauge.h) at `values`, on the stage's surface and profiles.
std::vector<GaugeHold> SearchGauge(const Observations& obs, const CalibrationOptions& options,
                                   const ParamVector& values, const LmStage& ls, int threads) {
  if (!(options.lm.gauge_threshold > 0.0)) return {};
  const Eigen::MatrixXd R = SquareRootInformation(
      obs, values, options.plate, ls.surface, ResidualForm::kHeight, ls.profile_stride, threads);
  std::vector<GaugeHold> holds =
      FindGauge(R, options.optimize, options.uncertainty.svd_threshold, options.lm.gauge_threshold);
  for (GaugeHold& h : holds) h.value = values[h.param];
  return holds;
}

// The staged solve along one plan from options.values.
MethodOutcome RunPlan(const Observations& obs, const CalibrationOptions& options,
                      const MethodContext& context, const std::vector<LmStage>& plan, int threads) {
  const int stages = static_cast<int>(plan.size());
  MethodOutcome outcome;
  // The options the stages see: the gauge's holds (solver/gauge.h) leave `optimize` here.
  CalibrationOptions held = options;
  CalibrationProblem cp(obs, held);
  bool gauge_searched = false;
  // The final stage's gate comes from the DEV after the stage before it (or at the start).
  DevSummary dev = context.initial_dev;
  bool dev_exact = true;  // dev over every point
  const bool shift_search = options.lm.pitch_shift_search && PitchShiftApplies(options.optimize);
  PitchShiftOptions po;
  po.cap_mm = options.gate.max_dz_mm;
  int reruns = 0;
  for (size_t s = 0, next = 1; s < plan.size() && outcome.usable && !outcome.cancelled;
       s = next++) {
    const LmStage& ls = plan[s];
    if (!ls.extrinsics_only && !gauge_searched) {  // after the coarse stages (gauge.h)
      gauge_searched = true;
      outcome.gauge = SearchGauge(obs, held, cp.values(), ls, threads);
      for (const GaugeHold& h : outcome.gauge) held.optimize[h.param] = false;
    }
    StageRecord stage = SolveStage(obs, held, context, threads, ls, static_cast<int>(s), stages,
                                   dev, &cp, &outcome);
    // Every point for the final stage (the result's DEV) and, when the final stage is gated,
    // for the stage before it (its gate); the stage's own profiles otherwise (a record; 0.1 s
    // a pass at full density). A plan that stops early gets its exact DEV after the loop.
    dev_exact = s + 1 == plan.size() || (s + 2 == plan.size() && options.lm.final_stage_gated);
    dev = ExactDev(obs, cp.values(), options, dev_exact ? 1 : ls.profile_stride);
    stage.dev_mm = dev.dev_mm;
    outcome.stages.push_back(stage);
    if (!shift_search || ls.extrinsics_only || !outcome.usable || outcome.cancelled) continue;
    // The plate a whole pitch (or more) over: move it and run the stage again.
    PitchShiftResult shift = SearchPitchShifts(obs, cp.values(), options.plate, po, threads);
    ShiftSearchRecord record = RecordOf(shift, static_cast<int>(s));
    record.applied = shift.Moves() && reruns < options.lm.max_pitch_shift_reruns;
    outcome.shift_searches.push_back(record);
    if (record.applied) {
      ++reruns;
      cp.set_values(ShiftPlateByPitches(cp.values(), options.plate, shift.shift_x, shift.shift_y));
      dev = ExactDev(obs, cp.values(), options);
      dev_exact = true;
      next = s;  // the same stage again, from the moved plate
      continue;
    }
    if (ls.is_final && shift.Moves()) {
      outcome.converged = false;
      outcome.warnings.push_back("not converged: the plate fits better " +
                                 std::to_string(shift.shift_x) + ", " +
                                 std::to_string(shift.shift_y) + " pitches over (X_R, Y_R) after " +
                                 std::to_string(reruns) + " moves already (" + shift.Describe() +
                                 "): check the initial plate and hand-eye poses");
    } else if (ls.is_final && shift.ambiguous) {
      outcome.warnings.push_back(
          "the plate's place along its groove period is ambiguous: no scan sees a central "
          "groove or an edge well enough to tell whole-pitch shifts apart (" +
          shift.Describe() +
          "); X_BR, Y_BR may be whole pitches off, the intrinsics and the hand-eye are not "
          "affected; scan across the central grooves");
    }
  }
  outcome.values = cp.values();
  if (!dev_exact) dev = ExactDev(obs, cp.values(), options);
  if (!outcome.stages.empty()) outcome.dev = dev;  // at the values after the last stage run
  return outcome;
}

}  // namespace

MethodOutcome RunLm(const Observations& obs, const CalibrationOptions& options,
                    const MethodContext& context) {
  const int threads = ResolveThreads(options.lm.threads);
  auto search = [&](const CalibrationOptions& from) {
    return RunPlan(obs, from, context, PlanLmStages(obs, from), threads);
  };
  OwnRetry retry;
  const std::vector<LmStage> held = PlanLmStages(obs, options, true);
  if (options.lm.retry_with_hand_eye_rotation_held && !held.empty() &&
      held.front().hold_hand_eye_rotation) {
    retry.plan = "hand-eye rotation held first";
    retry.run = [&] { return RunPlan(obs, options, context, held, threads); };
  }
  return RunStartAttempts(obs, options, search, retry, threads);
}

}  // namespace lpcal
