#include "solver/calibrate.h"

#include <ceres/iteration_callback.h>
#include <ceres/manifold.h>
#include <ceres/solver.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include "solver/data_checks.h"
#include "solver/deviation.h"
#include "solver/powell_calibration.h"
#include "solver/profile_cost.h"

namespace lpcal {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The final objective's residual form: the configured one for LM; Powell's merit is the
// height deviation.
ResidualForm FinalResidualForm(const CalibrationOptions& options) {
  ResidualForm form = ResidualForm::kHeight;
  if (options.method != "powell") {
    CHECK(ResidualFormFromString(options.lm.final_stage_residual, &form));
  }
  return form;
}

class ProgressCallback : public ceres::IterationCallback {
 public:
  ProgressCallback(CalibrationProblem* problem, const CalibrationOptions& options, int stage,
                   int stages, int profile_stride, const PlateSurface& surface,
                   Clock::time_point t0, CalibrationResult* result, const IterationCallbackFn& fn,
                   const std::atomic<bool>* cancel)
      : problem_(problem),
        options_(options),
        stage_(stage),
        stages_(stages),
        profile_stride_(profile_stride),
        surface_(surface),
        t0_(t0),
        result_(result),
        fn_(fn),
        cancel_(cancel) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    IterationRecord r;
    r.stage = stage_;
    r.stages = stages_;
    r.iteration = summary.iteration;
    r.blend_mm = surface_.blend_mm;
    r.blur_mm = surface_.blur_mm;
    r.cost = summary.cost;
    r.dev_mm = std::nan("");
    if (options_.lm.dev_every_iteration) {
      r.dev_mm =
          ExactDev(problem_->observations(), problem_->values(), options_, profile_stride_).dev_mm;
    }
    r.seconds = SecondsSince(t0_);
    result_->history.push_back(r);
    if (fn_) fn_(r);
    if (cancel_ && cancel_->load()) {
      result_->cancelled = true;
      return ceres::SOLVER_ABORT;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  CalibrationProblem* problem_;
  const CalibrationOptions& options_;
  const int stage_;
  const int stages_;
  const int profile_stride_;  // the log's DEV is over the points of the stage
  const PlateSurface surface_;
  const Clock::time_point t0_;
  CalibrationResult* result_;
  const IterationCallbackFn& fn_;
  const std::atomic<bool>* cancel_;
};

}  // namespace

CalibrationProblem::CalibrationProblem(const Observations& obs, const CalibrationOptions& options)
    : obs_(obs), options_(options), values_(options.values) {}

std::unique_ptr<ceres::Problem> CalibrationProblem::Build(const PlateSurface& surface,
                                                          const PointLoss& loss, int profile_stride,
                                                          bool extrinsics_only, ResidualForm form) {
  CHECK_GE(profile_stride, 1);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::TAKE_OWNERSHIP;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  auto problem = std::make_unique<ceres::Problem>(po);
  const bool detection = form == ResidualForm::kDetection;
  std::vector<std::unique_ptr<ProfileCost>> costs(obs_.profiles.size());
  scales_.assign(detection ? obs_.NumPoints() : 0, std::nan(""));
  for (size_t k = 0; k < obs_.profiles.size(); k += profile_stride) {
    const ProfileObservation& p = obs_.profiles[k];
    costs[k] = std::make_unique<ProfileCost>(options_.plate, p.base_from_flange,
                                             obs_.u.data() + p.begin, obs_.v.data() + p.begin,
                                             static_cast<int>(p.end - p.begin), surface, loss,
                                             detection ? scales_.data() + p.begin : nullptr);
  }
  if (detection) {  // s_i at the current values, every used profile
    const double* parameters[3] = {intrinsics(), hand_eye(), plate()};
    ParallelFor(obs_.profiles.size(), options_.lm.threads, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) {
        if (costs[k])
          costs[k]->DetectionScales(parameters, scales_.data() + obs_.profiles[k].begin);
      }
    });
  }
  for (std::unique_ptr<ProfileCost>& cost : costs) {
    if (cost) problem->AddResidualBlock(cost.release(), nullptr, intrinsics(), hand_eye(), plate());
  }
  struct Block {
    double* data;
    int offset, size;
  };
  for (const Block& b :
       {Block{intrinsics(), kIntrinsicOffset, kNumIntrinsics},
        Block{hand_eye(), kHandEyeOffset, kPoseSize}, Block{plate(), kPlateOffset, kPoseSize}}) {
    std::vector<int> fixed;
    for (int i = 0; i < b.size; ++i) {
      const bool hold = extrinsics_only && b.offset == kIntrinsicOffset;
      if (hold || !options_.optimize[b.offset + i]) fixed.push_back(i);
    }
    if (static_cast<int>(fixed.size()) == b.size) {
      problem->SetParameterBlockConstant(b.data);
    } else if (!fixed.empty()) {
      problem->SetManifold(b.data, new ceres::SubsetManifold(b.size, fixed));
    }
  }
  return problem;
}

namespace {

// The staged Levenberg-Marquardt solve (the header's description). Returns whether the
// final stage converged; *dev is the exact gated DEV after the last stage run.
bool SolveLm(CalibrationProblem* cp, const CalibrationOptions& options, Clock::time_point t0,
             CalibrationResult* result, const IterationCallbackFn& on_iteration,
             const std::atomic<bool>* cancel, bool* usable, DevSummary* dev) {
  const int threads = options.lm.threads > 0
                          ? options.lm.threads
                          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // The stages: coarse (blurred plate, intrinsics held), then smooth of decreasing blend.
  struct StagePlan {
    PlateSurface surface;
    int stride;
    bool extrinsics_only;
  };
  std::vector<StagePlan> plan;
  bool any_pose_free = false;
  for (int i = kHandEyeOffset; i < kNumParams; ++i) {
    any_pose_free = any_pose_free || options.optimize[i];
  }
  if (any_pose_free) {  // the coarse stages move only the poses
    for (double blur : options.lm.blur_schedule_mm) {
      plan.push_back({PlateSurface::Blurred(blur), options.lm.blur_profile_stride, true});
    }
  }
  for (size_t k = 0; k < options.lm.blend_schedule_mm.size(); ++k) {
    const int stride =
        k < options.lm.stage_profile_stride.size() ? options.lm.stage_profile_stride[k] : 1;
    plan.push_back({PlateSurface(options.lm.blend_schedule_mm[k]), stride, false});
  }
  bool final_converged = false;
  const Observations& obs = cp->observations();
  for (size_t s = 0; s < plan.size() && *usable && !result->cancelled; ++s) {
    const Clock::time_point ts = Clock::now();
    const PlateSurface& surface = plan[s].surface;
    const bool last = (s + 1 == plan.size());
    StageRecord stage;
    stage.blend_mm = surface.blend_mm;
    stage.blur_mm = surface.blur_mm;
    stage.extrinsics_only = plan[s].extrinsics_only;
    // The final stage minimizes the squares the gate accepts (the reported DEV itself).
    PointLoss loss = PointLoss::Squared();
    if (last && options.lm.final_stage_gated) {
      stage.gate_mm = dev->gate_mm;
      loss = PointLoss::Gated(dev->gate_mm);
    } else if (options.lm.loss == "huber") {
      double scale = options.lm.huber_scale_mm;
      if (scale <= 0.0) {
        const double sigma =
            RobustSigma(PlateResiduals(obs, cp->values(), options.plate, surface, threads));
        scale = std::max(options.lm.huber_min_scale_mm, options.lm.huber_auto_factor * sigma);
      }
      stage.huber_scale_mm = scale;
      loss = PointLoss::Huber(scale);
    }
    // Coarse and wide stages only bring the fit into the basin: a subset of the profiles is
    // enough, as long as at least 4 profiles per parameter and min_stage_points remain.
    const int stride = std::max(1, plan[s].stride);
    const size_t most = std::min<size_t>(
        obs.profiles.size() / (4 * kNumParams),
        obs.NumPoints() / static_cast<size_t>(std::max(1, options.lm.min_stage_points)));
    const int usable_stride = static_cast<int>(std::max<size_t>(1, std::min<size_t>(stride, most)));
    stage.profile_stride = usable_stride;
    const ResidualForm form = last ? FinalResidualForm(options) : ResidualForm::kHeight;
    stage.residual = form == ResidualForm::kDetection ? "detection" : "height";
    std::unique_ptr<ceres::Problem> problem =
        cp->Build(surface, loss, usable_stride, plan[s].extrinsics_only, form);

    ceres::Solver::Options so;
    so.minimizer_type = ceres::TRUST_REGION;
    so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    CHECK(ceres::StringToLinearSolverType(options.lm.linear_solver, &so.linear_solver_type));
    so.num_threads = threads;
    so.max_num_iterations = options.lm.max_iterations_per_stage;
    so.function_tolerance = last                      ? options.lm.function_tolerance
                            : plan[s].extrinsics_only ? options.lm.coarse_stage_function_tolerance
                                                      : options.lm.early_stage_function_tolerance;
    so.parameter_tolerance = options.lm.parameter_tolerance;
    so.gradient_tolerance = options.lm.gradient_tolerance;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    so.update_state_every_iteration = true;
    ProgressCallback callback(cp, options, static_cast<int>(s), static_cast<int>(plan.size()),
                              usable_stride, surface, t0, result, on_iteration, cancel);
    so.callbacks.push_back(&callback);

    ceres::Solver::Summary summary;
    ceres::Solve(so, problem.get(), &summary);
    stage.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
    stage.termination = ceres::TerminationTypeToString(summary.termination_type);
    stage.message = summary.message;
    result->iterations += stage.iterations;
    stage.evaluations = summary.num_residual_evaluations;
    result->evaluations += std::max(0, summary.num_residual_evaluations);
    result->jacobian_evaluations += std::max(0, summary.num_jacobian_evaluations);
    if (result->cancelled) {
      result->warnings.push_back("interrupted during stage " + std::to_string(s) +
                                 ": the result is incomplete");
    } else if (!summary.IsSolutionUsable()) {
      *usable = false;
      result->warnings.push_back("stage " + std::to_string(s) + " failed: " + summary.message);
    }
    if (last) final_converged = summary.termination_type == ceres::CONVERGENCE;
    if (last && summary.termination_type == ceres::NO_CONVERGENCE) {
      result->warnings.push_back(
          "Levenberg-Marquardt did not converge within " +
          std::to_string(options.lm.max_iterations_per_stage) +
          " iterations of the final stage; a parameter may be unobservable with this data "
          "(fix it in the configuration) or the initial values are too far off");
    }
    *dev = ExactDev(obs, cp->values(), options);
    stage.dev_mm = dev->dev_mm;
    stage.seconds = SecondsSince(ts);
    stage.seconds_residuals = summary.residual_evaluation_time_in_seconds;
    stage.seconds_jacobians = summary.jacobian_evaluation_time_in_seconds;
    stage.seconds_linear_solver = summary.linear_solver_time_in_seconds;
    stage.seconds_minimizer = summary.minimizer_time_in_seconds;
    result->stages.push_back(stage);
  }
  return final_converged;
}

}  // namespace

CalibrationResult Calibrate(const ScanSet& scans, const CalibrationOptions& options,
                            const IterationCallbackFn& on_iteration,
                            const std::atomic<bool>* cancel) {
  const std::string error = options.Check();
  CHECK(error.empty()) << error;
  const Clock::time_point t0 = Clock::now();
  CalibrationResult result;
  result.method = options.method;
  result.initial = options.values;
  result.values = options.values;
  result.optimized = options.optimize;
  result.points_in_data = scans.NumPoints();

  // Directions that the model cannot observe whatever the data (the algebra of the chain):
  const ParamFlags& free = options.optimize;
  if (free[kF] && free[kDU] && free[kDV]) {
    result.warnings.push_back(
        "f, dU and dV enter the model only as dU/f and dV/f: with all three free one direction "
        "is exactly unobservable; fix dU and dV at the camera's pixel pitch");
  }
  if (free[kTheta] && free[kRXSZ] && free[kRYSZ] && free[kRZSZ]) {
    result.warnings.push_back(
        "theta turns {S} about Z_S, which the hand-eye rotation reproduces exactly: with both "
        "free one direction is unobservable; fix theta (the paper's 280 % std of theta)");
  }
  const Observations obs = BuildObservations(scans, options.clip, options.reduction);
  result.points_used = obs.NumPoints();
  result.profiles_used = obs.profiles.size();
  int free_count = 0;
  for (bool b : options.optimize) free_count += b ? 1 : 0;
  // Data that cannot calibrate end here, with the reason and a not-converged result.
  auto refuse = [&](const std::string& why) {
    result.warnings.push_back(why);
    result.dev_mm = result.dev_initial_mm = std::nan("");
    result.seconds_total = SecondsSince(t0);
    return result;
  };
  if (obs.NumPoints() <= static_cast<size_t>(free_count)) {
    return refuse("only " + std::to_string(obs.NumPoints()) +
                  " points are left after clipping and reduction, not enough for " +
                  std::to_string(free_count) + " free parameters");
  }
  bool hand_eye_free = false;
  for (int i = kHandEyeOffset; i < kHandEyeOffset + 6; ++i) hand_eye_free |= free[i];
  const double spread = OrientationSpreadDeg(scans);
  if (hand_eye_free && spread < kMinOrientationSpreadDeg) {
    std::ostringstream w;
    w << "all " << scans.scans.size() << " scans share one robot orientation (they differ by "
      << spread << " deg at most): the hand-eye pose cannot be separated from the plate's "
      << "pose; scan from several orientations (the paper tilts by +-10 deg about X and +-5 "
         "deg about Y), or fix the hand-eye parameters";
    return refuse(w.str());
  }
  const Coverage coverage = PlateCoverage(obs, options.values, options.plate, options.lm.threads);
  if (coverage.on_plate == 0) {
    return refuse("no point lands on the plate at the initial values (0 of " +
                  std::to_string(coverage.total) +
                  " within its footprint): the initial plate pose (X_BR ... RZ_BR) or hand-eye "
                  "pose is far off, or the robot poses are not base_from_flange in "
                  "xyz_fixed_deg");
  }
  if (coverage.Fraction() < 0.2) {
    std::ostringstream w;
    w << "only " << 100.0 * coverage.Fraction()
      << " % of the points land on the plate at the initial values: check the initial plate "
         "pose (X_BR ... RZ_BR) and hand-eye pose if the fit does not converge";
    result.warnings.push_back(w.str());
  }

  const DevSummary dev0 = ExactDev(obs, options.values, options);
  result.dev_initial_mm = dev0.dev_mm;
  CalibrationProblem cp(obs, options);
  result.seconds_setup = SecondsSince(t0);

  bool usable = true;
  bool final_converged = false;
  DevSummary dev = dev0;
  if (options.method == "powell") {
    const PowellOutcome outcome = RunPowellCalibration(
        obs, options, [t0] { return SecondsSince(t0); }, &result, on_iteration, cancel);
    cp.set_values(outcome.values);
    final_converged = outcome.stop_rule_met;
    dev = ExactDev(obs, cp.values(), options);
  } else {
    final_converged = SolveLm(&cp, options, t0, &result, on_iteration, cancel, &usable, &dev);
  }
  result.seconds_solve = SecondsSince(t0) - result.seconds_setup;

  result.values = cp.values();
  result.dev_mm = dev.dev_mm;
  result.gate_mm = dev.gate_mm;
  result.final_dev = dev;
  result.points_accepted = dev.accepted;
  result.points_rejected = dev.rejected;
  bool dev_ok = std::isfinite(dev.dev_mm) && dev.dev_mm <= options.dev_max_mm;
  if (!dev_ok) {
    std::ostringstream w;
    w << "service warning: DEV " << dev.dev_mm << " mm is above DEV_max " << options.dev_max_mm
      << " mm; check the robot's accuracy, clean the optics, check the image acquisition "
         "settings or refocus camera and projector, and check the initial values";
    result.warnings.push_back(w.str());
  }
  const double rejected_fraction =
      dev.accepted + dev.rejected > 0
          ? static_cast<double>(dev.rejected) / static_cast<double>(dev.accepted + dev.rejected)
          : 1.0;
  if (rejected_fraction > 0.05) {
    std::ostringstream w;
    w << "the outlier gate rejected " << 100.0 * rejected_fraction
      << " % of the points (more than 5 %): the fit may be in a wrong minimum, or the scans "
         "contain much that is not the plate (clip it)";
    result.warnings.push_back(w.str());
  }
  result.converged = usable && final_converged && dev_ok && !result.cancelled;
  if (options.uncertainty.enabled && usable && !result.cancelled && std::isfinite(dev.gate_mm)) {
    // On the final stage's surface and gate (Powell's too: the smallest blend is the exact
    // plate to within a few micrometres of height).
    const Clock::time_point tu = Clock::now();
    const PlateSurface surface(options.lm.blend_schedule_mm.back());
    const InformationSums sums =
        AccumulateInformation(obs, result.values, options.plate, surface, dev.gate_mm,
                              FinalResidualForm(options), options.uncertainty, options.lm.threads);
    result.covariance =
        CovarianceFromInformation(sums, options.optimize, options.weight, options.uncertainty);
    for (const std::string& w : result.covariance.warnings) result.warnings.push_back(w);
    result.identifiability = AnalyzeIdentifiability(result.covariance, options.uncertainty);
    for (const std::string& w : result.identifiability.warnings) result.warnings.push_back(w);
    result.gum = ComputeGumBudget(scans, obs, result.values, result.covariance, options);
    result.seconds_uncertainty = SecondsSince(tu);
  }
  result.seconds_total = SecondsSince(t0);
  return result;
}

}  // namespace lpcal
