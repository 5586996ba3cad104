#include "solver/calibrate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "solver/auto_start.h"
#include "solver/data_checks.h"
#include "solver/deviation.h"
#include "solver/gauge.h"
#include "solver/lm_calibration.h"
#include "solver/method.h"
#include "solver/observations.h"
#include "solver/powell_calibration.h"

namespace lpcal {

namespace {

// Above this share of the points beyond the final stage's Huber scale, a warning names the
// gate: a clean simulation leaves 0.27 % (one Gaussian) to 0.7 % (the paper's robot) beyond
// it, 1 % of gross outliers 1.1 %, where the std widen by at most 6 %; at 5 % they widened by
// up to 23 % (docs/model.md).
constexpr double kPulledShareWarning = 0.03;

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Directions that the model cannot observe whatever the data (the algebra of the chain).
void WarnStructuralNullDirections(const ParamFlags& free, std::vector<std::string>* warnings) {
  if (free[kF] && free[kDU] && free[kDV]) {
    warnings->push_back(
        "f, dU and dV enter the model only as dU/f and dV/f: with all three free one direction "
        "is exactly unobservable; fix dU and dV at the camera's pixel pitch");
  }
  if (free[kTheta] && free[kRXSZ] && free[kRYSZ] && free[kRZSZ]) {
    warnings->push_back(
        "theta turns {S} about Z_S, which the hand-eye rotation reproduces exactly: with both "
        "free one direction is unobservable; fix theta (the paper's 280 % std of theta)");
  }
}

// Data that parse but cannot calibrate: the reason, or empty. Adds a warning for a start
// that puts few points on the plate.
std::string RefusalOfData(const ScanSet& scans, const Observations& obs,
                          const CalibrationOptions& options, std::vector<std::string>* warnings) {
  const ParamFlags& free = options.optimize;
  int free_count = 0;
  for (bool b : free) free_count += b ? 1 : 0;
  if (obs.NumPoints() <= static_cast<size_t>(free_count)) {
    return "only " + std::to_string(obs.NumPoints()) +
           " points are left after clipping and reduction, not enough for " +
           std::to_string(free_count) + " free parameters";
  }
  bool hand_eye_free = false;
  for (int i = kHandEyeOffset; i < kHandEyeOffset + kPoseSize; ++i) hand_eye_free |= free[i];
  const double spread = OrientationSpreadDeg(scans);
  if (hand_eye_free && spread < kMinOrientationSpreadDeg) {
    std::ostringstream w;
    w << "all " << scans.scans.size() << " scans share one robot orientation (they differ by "
      << spread << " deg at most): the hand-eye pose cannot be separated from the plate's "
      << "pose; scan from several orientations (the paper tilts by +-10 deg about X and +-5 "
         "deg about Y), or fix the hand-eye parameters";
    return w.str();
  }
  bool pose_free = false;
  for (int i = kHandEyeOffset; i < kNumParams; ++i) pose_free |= free[i];
  const double spacing = PointSpacingAlongLineMm(obs, options.values);
  const double w_c = options.plate.GrooveHalfWidth(true);
  if (pose_free && spacing > w_c) {
    std::ostringstream w;
    w << "the points are too sparse along the line to find the plate: " << spacing
      << " mm apart (median), more than half the central grooves' width (" << w_c
      << " mm), so at most one point of a profile falls across them; lower the column "
         "reduction (dN = "
      << options.reduction.dN << ", solver/data_checks.h)";
    return w.str();
  }
  return "";
}

// A start that puts no point on the plate: the reason, or empty (a warning for few).
std::string RefusalOfStart(const Observations& obs, const CalibrationOptions& options,
                           std::vector<std::string>* warnings) {
  const Coverage coverage = PlateCoverage(obs, options.values, options.plate, options.lm.threads);
  if (coverage.on_plate == 0) {
    return "no point lands on the plate at the initial values (0 of " +
           std::to_string(coverage.total) +
           " within its footprint): the initial plate pose (X_BR ... RZ_BR) or hand-eye "
           "pose is far off, or the robot poses are not base_from_flange in the scans' "
           "pose_convention";
  }
  if (coverage.Fraction() < 0.2) {
    std::ostringstream w;
    w << "only " << 100.0 * coverage.Fraction()
      << " % of the points land on the plate at the initial values: check the initial plate "
         "pose (X_BR ... RZ_BR) and hand-eye pose if the fit does not converge";
    warnings->push_back(w.str());
  }
  return "";
}

// The warnings on the final DEV; true if DEV is within DEV_max and the gate rejected at most
// gate.max_rejected_fraction of the points.
bool JudgeDev(const DevSummary& dev, const CalibrationOptions& options,
              std::vector<std::string>* warnings) {
  const bool dev_ok = std::isfinite(dev.dev_mm) && dev.dev_mm <= options.dev_max_mm;
  if (!dev_ok) {
    std::ostringstream w;
    w << "service warning: DEV " << dev.dev_mm << " mm is above DEV_max " << options.dev_max_mm
      << " mm; check the robot's accuracy, clean the optics, check the image acquisition "
         "settings or refocus camera and projector, and check the initial values";
    warnings->push_back(w.str());
  }
  const double rejected_fraction =
      dev.accepted + dev.rejected > 0
          ? static_cast<double>(dev.rejected) / static_cast<double>(dev.accepted + dev.rejected)
          : 1.0;
  const bool share_ok = rejected_fraction <= options.gate.max_rejected_fraction;
  if (!share_ok) {
    std::ostringstream w;
    w << "not converged: the outlier gate rejected " << 100.0 * rejected_fraction
      << " % of the points (gate.max_rejected_fraction "
      << 100.0 * options.gate.max_rejected_fraction
      << " %): the fit is in a wrong minimum (check the initial plate and hand-eye poses), or "
         "the scans contain much that is not the plate (clip it)";
    warnings->push_back(w.str());
  } else if (rejected_fraction > 0.05) {
    std::ostringstream w;
    w << "the outlier gate rejected " << 100.0 * rejected_fraction
      << " % of the points (more than 5 %): the fit may be in a wrong minimum, or the scans "
         "contain much that is not the plate (clip it)";
    warnings->push_back(w.str());
  }
  return dev_ok && share_ok;
}

}  // namespace

PointLoss FinalStageLoss(const CalibrationOptions& options, const CalibrationResult& result) {
  // LM's Huber (or plain squares) at the scale its final stage used (the cap acts on a
  // per-point scale only, solver/point_loss.h), else the gate of the reported DEV (Powell's
  // merit, LM's final_stage_gated).
  if (options.method == SolverMethod::kLm && !options.lm.final_stage_gated &&
      !result.stages.empty()) {
    const StageRecord& last = result.stages.back();
    if (last.loss != LossType::kHuber) return PointLoss::Squared();
    PointLoss huber =
        PointLoss::Huber(last.loss_scale_mm, last.loss_detection_px, last.loss_floor_mm,
                         last.loss_detection_px > 0.0 ? options.gate.max_dz_mm : 0.0);
    huber.profile_floor_mm = last.loss_profile_floor_mm;
    return huber;
  }
  return PointLoss::Gated(result.gate_mm);
}

namespace {

// The uncertainty at the solution, on the final stage's surface and gate (Powell's too: the
// smallest blend is the exact plate to within a few micrometres of height) and its residual
// form (Powell's merit is the height deviation).
void AddUncertainty(const ScanSet& scans, const Observations& obs,
                    const CalibrationOptions& options, const FinalStageRows& rows,
                    CalibrationResult* result) {
  const ResidualForm form = options.method == SolverMethod::kPowell
                                ? ResidualForm::kHeight
                                : options.lm.final_stage_residual;
  const PlateSurface surface(options.lm.blend_schedule_mm.back());
  const PointLoss loss = FinalStageLoss(options, *result);
  // The columns wanted: the free parameters (the gauge's holds among them) and the fixed ones
  // with a stated u (their sensitivities).
  ParamFlags wanted = options.optimize;
  for (int i = 0; i < kNumParams; ++i) wanted[i] = wanted[i] || options.stated_u[i] > 0.0;
  // LM's final stage in the detection form: its roots the starts of the Newton here (empty
  // for Powell and the height form).
  const InformationSums sums =
      AccumulateInformation(obs, result->values, options.plate, surface, loss, form,
                            options.uncertainty, options.lm.threads, &rows, &wanted);
  // The gauge held by the solve, searched again at the solution (solver/gauge.h): the held
  // parameters still on an exactly null direction leave the covariance.
  ParamFlags free = options.optimize;
  if (!result->gauge.empty()) {
    std::vector<int> held;
    for (GaugeHold& h : result->gauge) {
      held.push_back(h.param);
      h.null = false;
    }
    const double t = options.uncertainty.svd_threshold;
    for (const GaugeHold& exact : FindGauge(sums.R, free, t, t, held)) {
      for (GaugeHold& h : result->gauge) {
        if (h.param != exact.param) continue;
        h.null = true;
        free[h.param] = false;
      }
    }
  }
  result->covariance =
      CovarianceFromInformation(sums, free, options.weight, options.uncertainty, options.stated_u);
  RemainingStep(sums, result->covariance, &result->final_step_std, &result->final_step_max_share);
  for (const std::string& w : result->covariance.warnings) result->warnings.push_back(w);
  // Many points beyond Huber's c: gross outliers, each pulling with c (solver/covariance.h).
  const CovarianceEstimate& c = result->covariance;
  const double pulled_share = static_cast<double>(c.points_pulled) /
                              static_cast<double>(std::max<size_t>(1, c.points + c.points_pulled));
  if (pulled_share > kPulledShareWarning) {
    std::ostringstream w;
    w.precision(3);
    w << 100.0 * pulled_share
      << " % of the points lie beyond the final stage's Huber scale (gross outliers: a "
         "reflection, a second line?); each pulls with the constant c and widens the std "
         "(measured against the gate on simulations: up to 1.23x with 5 %, 1.42x with 10 % "
         "outliers, docs/model.md); solver.final_stage_gated true leaves them out entirely";
    result->warnings.push_back(w.str());
  }
  result->identifiability = AnalyzeIdentifiability(result->covariance, options.uncertainty);
  for (const std::string& w : result->identifiability.warnings) result->warnings.push_back(w);
  result->gum = ComputeGumBudget(scans, obs, result->values, result->covariance, options);
}

}  // namespace

CalibrationResult Calibrate(const ScanSet& scans, const CalibrationOptions& requested,
                            const IterationCallbackFn& on_iteration,
                            const std::atomic<bool>* cancel) {
  const Clock::time_point t0 = Clock::now();
  CalibrationResult result;
  // The parameters the scans' kind does not have held fixed, the principal point left out
  // at the image centre (solver/data_checks.h); one stated free refuses the options.
  CalibrationOptions options = requested;
  if (const std::optional<DataProblem> p = AdaptToScans(scans, &options)) {
    result.refused = true;
    result.optimized = requested.optimize;
    result.initial = result.values = requested.values;
    result.warnings.push_back("invalid options: " + p->place + " " + p->what);
    return result;
  }
  result.method = options.method;
  result.initial = result.values = options.values;
  result.optimized = options.optimize;
  result.points_in_data = scans.NumPoints();
  result.dev_mm = result.dev_initial_mm = std::nan("");
  const std::string error = options.Check();
  if (!error.empty()) {
    result.refused = true;
    size_t start = 0;  // Check() separates its problems by "; "
    while (start < error.size()) {
      const size_t end = std::min(error.find("; ", start), error.size());
      if (end > start)
        result.warnings.push_back("invalid options: " + error.substr(start, end - start));
      start = end + 2;
    }
    return result;
  }
  const Observations obs = BuildObservations(scans, options.clip, options.reduction);
  result.points_used = obs.NumPoints();
  result.profiles_used = obs.profiles.size();
  std::string refusal = RefusalOfData(scans, obs, options, &result.warnings);
  result.hand_eye_start = options.hand_eye_start;
  result.plate_start = options.plate_start;
  const bool auto_hand_eye = options.hand_eye_start == StartSource::kAuto;
  const bool auto_plate = options.plate_start == StartSource::kAuto;
  if (refusal.empty() && (auto_hand_eye || auto_plate)) {
    result.auto_start = FindAutoStart(obs, options.values, options.optimize, options.plate,
                                      auto_hand_eye, auto_plate, options.lm.threads);
    if (!result.auto_start->failure.empty()) {
      refusal = result.auto_start->Describe();
    } else {
      options.values = result.initial = result.values = result.auto_start->values;
      options.fallback_to_auto_start = false;  // it would find the same start again
    }
  }
  if (refusal.empty()) refusal = RefusalOfStart(obs, options, &result.warnings);
  if (!refusal.empty()) {
    result.warnings.push_back(refusal);
    result.seconds_total = SecondsSince(t0);
    return result;
  }
  const DevSummary dev0 = ExactDev(obs, options.values, options);
  result.dev_initial_mm = dev0.dev_mm;
  result.seconds_setup = SecondsSince(t0);

  const MethodContext context{on_iteration, cancel, [t0] { return SecondsSince(t0); }, dev0};
  const MethodFn method = options.method == SolverMethod::kPowell ? &RunPowell : &RunLm;
  const std::vector<std::string> warnings_before = result.warnings;
  // The solve and the uncertainty at its solution; run again (below) if the final stage's
  // closing step landed farther from the optimum than it expected.
  auto solve = [&](const CalibrationOptions& options) {
    MethodOutcome outcome = method(obs, options, context);
    result.seconds_solve = SecondsSince(t0) - result.seconds_setup;
    result.values = outcome.values;
    result.cancelled = outcome.cancelled;
    result.stages = std::move(outcome.stages);
    result.shift_searches = std::move(outcome.shift_searches);
    result.attempts = std::move(outcome.attempts);
    // The gauge held by the solve (solver/gauge.h): those parameters were not optimized; the
    // exactly null ones leave the covariance too, the practically null ones stay in it (their
    // large std is the uncertainty along the direction held).
    result.gauge = std::move(outcome.gauge);
    for (const GaugeHold& h : result.gauge) result.optimized[h.param] = false;
    WarnStructuralNullDirections(result.optimized, &result.warnings);
    if (outcome.auto_start) {
      result.auto_start = std::move(outcome.auto_start);
      result.auto_start_fallback = true;
    }
    result.plate_quarter_turns = outcome.plate_quarter_turns;
    result.plate_exact_twins = outcome.plate_exact_twins;
    result.plate_twin_distance_deg = outcome.plate_twin_distance_deg;
    result.history = std::move(outcome.history);
    for (std::string& w : outcome.warnings) result.warnings.push_back(std::move(w));
    result.iterations = outcome.iterations;
    result.evaluations = outcome.evaluations;
    result.jacobian_evaluations = outcome.jacobian_evaluations;

    const DevSummary dev = outcome.dev ? *outcome.dev : ExactDev(obs, result.values, options);
    result.dev_mm = dev.dev_mm;
    result.gate_mm = dev.gate_mm;
    result.final_dev = dev;
    result.points_accepted = dev.accepted;
    result.points_rejected = dev.rejected;
    const bool dev_ok = JudgeDev(dev, options, &result.warnings);
    result.converged = outcome.usable && outcome.converged && dev_ok && !result.cancelled;
    if (options.uncertainty.enabled && outcome.usable && !result.cancelled &&
        std::isfinite(dev.gate_mm)) {
      const Clock::time_point tu = Clock::now();
      AddUncertainty(scans, obs, options, outcome.final_rows, &result);
      result.seconds_uncertainty = SecondsSince(tu);
    }
  };
  solve(options);
  const double tol = options.lm.final_step_tolerance_std;
  const bool closed =
      !result.stages.empty() && std::isfinite(result.stages.back().closing_step_std);
  if (closed && !result.cancelled && std::isfinite(result.final_step_std) &&
      result.final_step_std > tol) {
    // The closing step's check (solver/closing_step.h): from where it landed, the final stage
    // to Ceres' function tolerance. (Not measured: no uncertainty, or a parameter without a
    // std; the closing step's own expectation then stands, in the stage's record.)
    CalibrationOptions again = options;
    again.values = result.values;
    again.lm.final_step_tolerance_std = 0.0;
    std::ostringstream w;
    w.precision(3);
    w << "the final stage's closing Gauss-Newton step left " << result.final_step_std
      << " noise-only std (expected " << result.stages.back().closing_predicted_std
      << ", tolerance " << tol << "): solved again from it to the function tolerance";
    result.warnings = warnings_before;
    result.covariance = CovarianceEstimate();
    result.final_step_std = result.final_step_max_share = std::nan("");
    result.optimized = options.optimize;
    solve(again);
    result.closing_step_redone = true;
    result.warnings.push_back(w.str());
  }
  for (const GaugeHold& h : result.gauge) {
    result.warnings.push_back(DescribeGaugeHold(h, options.lm.gauge_threshold));
  }
  result.seconds_total = SecondsSince(t0);
  return result;
}

}  // namespace lpcal
