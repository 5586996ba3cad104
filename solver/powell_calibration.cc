#include "solver/powell_calibration.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>
#include <vector>

#include "solver/covariance.h"
#include "solver/deviation.h"
#include "solver/gauge.h"
#include "solver/powell.h"
#include "solver/start_attempts.h"
#include "solver/uniform.h"

namespace lpcal {

namespace {

constexpr double kOutsideDomain = 1e10;

bool InsideDomain(const ParamVector& c) {
  return c[kF] > 0.0 && c[kL] > 0.0 && c[kAlpha] > 0.0 && c[kAlpha] < 90.0;
}

// The weighted free parameters P_j = C_j / Weight_j (eq. 15) and back; the others keep the
// values of `base`.
class WeightedParameters {
 public:
  WeightedParameters(const ParamVector& base, const ParamVector& weight, std::vector<int> free)
      : base_(base), weight_(weight), free_(std::move(free)) {}
  std::vector<double> ToP(const ParamVector& c) const {
    std::vector<double> p;
    for (int i : free_) p.push_back(c[i] / weight_[i]);
    return p;
  }
  ParamVector ToC(const std::vector<double>& p) const {
    ParamVector c = base_;
    for (size_t k = 0; k < free_.size(); ++k) c[free_[k]] = p[k] * weight_[free_[k]];
    return c;
  }

 private:
  const ParamVector base_;
  const ParamVector weight_;
  const std::vector<int> free_;
};

// The paper's search (and the coarse start) from given.values: the header's description.
MethodOutcome PowellSearch(const Observations& obs, const CalibrationOptions& given,
                           const MethodContext& context, int threads) {
  auto elapsed = [&context] { return context.Seconds(); };
  MethodOutcome outcome;
  CalibrationOptions options = given;  // the merit's own maxDZ
  options.gate.max_dz_mm = given.powell.max_dz_mm;
  const PowellCalibrationOptions& po = options.powell;
  long evaluations = 0;  // of the merit, over all local minimizations

  std::vector<int> free, free_poses;
  bool any_restart_interval = false;
  for (int i = 0; i < kNumParams; ++i) {
    if (!options.optimize[i]) continue;
    free.push_back(i);
    if (i >= kHandEyeOffset) free_poses.push_back(i);
    any_restart_interval = any_restart_interval || options.ri[i] > 0.0;
  }
  CHECK(!free.empty());
  const bool coarse = po.coarse_blur_mm > 0.0 && !free_poses.empty();

  // The gated DEV at its fixed point on `surface`, one pass over the points.
  auto fixed_point_dev = [&](const ParamVector& c, const PlateSurface& surface) {
    ++evaluations;
    return GatedDev(PlateResiduals(obs, c, options.plate, surface, threads), options.gate);
  };

  // One local minimization from `start` over `indices` on `surface`; stage is the record's
  // index. The gate is set from the current point's DEV before every sweep.
  // huber > 0: the merit is sqrt(mean Huber rho(e^2)) of every point instead (the coarse start).
  auto local_search = [&](const ParamVector& start, const std::vector<int>& indices,
                          const PlateSurface& surface, double huber, int stage,
                          ParamVector* found) {
    const WeightedParameters weighted(start, options.weight, indices);
    double gate = options.gate.max_dz_mm;
    auto merit = [&](const std::vector<double>& p) {
      const ParamVector c = weighted.ToC(p);
      if (!InsideDomain(c)) return kOutsideDomain;
      if (huber > 0.0) {
        const std::vector<double> e = PlateResiduals(obs, c, options.plate, surface, threads);
        double sum = 0.0;
        for (double x : e) {
          const double a = std::abs(x);
          sum += a <= huber ? a * a : 2.0 * huber * a - huber * huber;
        }
        const double rms = std::sqrt(sum / static_cast<double>(std::max<size_t>(1, e.size())));
        return std::isfinite(rms) ? rms : kOutsideDomain;
      }
      const GatedSum s = GatedSquares(obs, c, options.plate, gate, threads, surface);
      if (s.accepted == 0) return gate;
      const double dev = std::sqrt(s.sum_sq / static_cast<double>(s.accepted));
      return std::isfinite(dev) ? dev : kOutsideDomain;
    };
    PowellHooks hooks;
    hooks.begin_sweep = [&](const std::vector<double>& p) {
      if (huber > 0.0) return;  // the Huber merit has no gate
      const DevSummary d = fixed_point_dev(weighted.ToC(p), surface);
      gate = std::isfinite(d.dev_mm)
                 ? std::min(options.gate.max_dz_mm, options.gate.max_dzf * d.dev_mm)
                 : options.gate.max_dz_mm;
    };
    hooks.end_sweep = [&](const PowellSweepRecord& s) {
      IterationRecord r;
      r.method = SolverMethod::kPowell;
      r.stage = stage;
      r.stages = po.max_iterations + (coarse ? 1 : 0);
      r.iteration = s.sweep;
      r.blur_mm = surface.blur_mm;
      r.cost = s.f;
      r.dev_mm = s.f;
      r.seconds = elapsed();
      r.evaluations = evaluations + s.evaluations;  // this search's own, and all before it
      outcome.history.push_back(r);
      if (context.on_iteration) context.on_iteration(r);
      if (context.cancel && context.cancel->load()) {
        outcome.cancelled = true;
        return false;
      }
      return true;
    };
    const PowellResult local = PowellMinimize(merit, weighted.ToP(start), po.search, hooks);
    evaluations += local.evaluations;
    *found = weighted.ToC(local.x);
    return local;
  };

  ParamVector best = options.values;
  int stage_index = 0;
  int sweeps_total = 0;
  // The coarse start: the poses alone on the blurred plate (as LM's coarse stage).
  if (coarse) {
    const double t_stage = elapsed();
    const long before = evaluations;
    ParamVector found;
    const PlateSurface blurred = PlateSurface::Blurred(po.coarse_blur_mm);
    // LM's coarse-stage loss: Huber at 3 robust sigma of the residuals at the start.
    const double huber =
        std::max(options.lm.huber_min_scale_mm,
                 options.lm.huber_auto_factor *
                     RobustSigma(PlateResiduals(obs, best, options.plate, blurred, threads)));
    const PowellResult local = local_search(best, free_poses, blurred, huber, 0, &found);
    sweeps_total += local.sweeps;
    best = found;
    StageRecord stage;
    stage.blur_mm = po.coarse_blur_mm;
    stage.extrinsics_only = true;
    stage.iterations = local.sweeps;
    stage.termination = local.converged ? "CONVERGENCE" : "NO_CONVERGENCE";
    stage.message = "coarse start (poses on the blurred plate): " + local.message;
    stage.dev_mm = fixed_point_dev(best, PlateSurface()).dev_mm;
    stage.gate_mm = options.gate.max_dz_mm;
    stage.evaluations = evaluations - before;
    stage.seconds = elapsed() - t_stage;
    outcome.stages.push_back(stage);
    ++stage_index;
  }
  if (outcome.cancelled) {
    outcome.warnings.push_back("interrupted: the result is incomplete");
    outcome.iterations = sweeps_total;
    outcome.evaluations = evaluations;
    outcome.values = best;
    return outcome;
  }

  // The gauge (the header): held for the paper's search and its restarts.
  if (options.lm.gauge_threshold > 0.0) {
    const Eigen::MatrixXd R = SquareRootInformation(
        obs, best, options.plate, PlateSurface(options.lm.blend_schedule_mm.front()),
        ResidualForm::kHeight, 1, threads);
    outcome.gauge = FindGauge(R, options.optimize, options.uncertainty.svd_threshold,
                              options.lm.gauge_threshold);
    for (GaugeHold& h : outcome.gauge) {
      h.value = best[h.param];
      free.erase(std::remove(free.begin(), free.end(), h.param), free.end());
    }
    any_restart_interval = false;
    for (int i : free) any_restart_interval = any_restart_interval || options.ri[i] > 0.0;
    if (free.empty()) {  // every free parameter on a null direction: nothing to search
      outcome.warnings.push_back("every free parameter lies on a null direction of the data");
      outcome.values = best;
      outcome.evaluations = evaluations;
      outcome.dev = ExactDev(obs, best, given);
      return outcome;
    }
  }

  std::mt19937_64 rng(static_cast<uint64_t>(po.seed));
  double best_dev = fixed_point_dev(best, PlateSurface()).dev_mm;
  if (!std::isfinite(best_dev)) best_dev = std::numeric_limits<double>::infinity();
  bool stop_rule_met = false;
  for (int it = 0; it < po.max_iterations; ++it) {
    const double t_stage = elapsed();
    const long before = evaluations;
    ParamVector start = best;
    if (it > 0) {  // eq. 16
      for (int i : free) start[i] += options.ri[i] * (2.0 * Uniform01(&rng) - 1.0);
    }
    ParamVector found;
    const PowellResult local =
        local_search(start, free, PlateSurface(), 0.0, stage_index++, &found);
    sweeps_total += local.sweeps;
    const DevSummary d = fixed_point_dev(found, PlateSurface());
    const bool improved = std::isfinite(d.dev_mm) && d.dev_mm < best_dev;
    const double change = improved ? (best_dev - d.dev_mm) / best_dev : 0.0;
    if (improved) {
      best = found;
      best_dev = d.dev_mm;
    }

    StageRecord stage;
    stage.gate_mm = d.gate_mm;
    stage.iterations = local.sweeps;
    stage.termination = local.converged ? "CONVERGENCE" : "NO_CONVERGENCE";
    std::ostringstream msg;
    msg << (it == 0 ? "first local minimization" : "restart " + std::to_string(it)) << ": "
        << local.message << "; DEV " << d.dev_mm << " mm, "
        << (improved ? "kept" : "not kept (the best DEV stays " + std::to_string(best_dev) + ")");
    stage.message = msg.str();
    stage.dev_mm = d.dev_mm;
    stage.evaluations = evaluations - before;
    stage.seconds = elapsed() - t_stage;
    outcome.stages.push_back(stage);

    if (outcome.cancelled) break;
    const bool dev_ok = best_dev <= options.dev_max_mm;
    if (!any_restart_interval) {  // nothing to randomize: the first local minimum decides
      stop_rule_met = dev_ok && local.converged;
      break;
    }
    if (it > 0 && change < po.dev_tolerance && dev_ok) {
      stop_rule_met = true;
      break;
    }
  }
  if (outcome.cancelled) {
    outcome.warnings.push_back("interrupted: the result is incomplete");
  } else if (!stop_rule_met) {
    std::ostringstream w;
    w << "Powell's method did not meet the stop rule (relative DEV change below "
      << po.dev_tolerance << " with DEV <= " << options.dev_max_mm << " mm) within "
      << po.max_iterations << " local minimizations";
    outcome.warnings.push_back(w.str());
  }
  outcome.iterations = sweeps_total;
  outcome.evaluations = evaluations;
  outcome.jacobian_evaluations = 0;
  outcome.converged = stop_rule_met;
  outcome.values = best;
  outcome.dev = ExactDev(obs, best, given);  // the configuration's gate, as reported
  return outcome;
}

}  // namespace

MethodOutcome RunPowell(const Observations& obs, const CalibrationOptions& options,
                        const MethodContext& context) {
  const int threads = ResolveThreads(options.lm.threads);
  auto search = [&](const CalibrationOptions& from) {
    return PowellSearch(obs, from, context, threads);
  };
  return RunStartAttempts(obs, options, search, OwnRetry{}, threads);
}

}  // namespace lpcal
