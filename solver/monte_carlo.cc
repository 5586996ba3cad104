#include "solver/monte_carlo.h"

#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <random>
#include <sstream>

#include "solver/median.h"
#include "solver/simulation_config.h"
#include "solver/uniform.h"

namespace lpcal {

std::string MonteCarloOptions::Check() const {
  std::ostringstream err;
  if (runs < 2) err << "runs must be >= 2; ";
  if (!(rotation_spread_deg >= 0.0) || !(translation_spread_mm >= 0.0))
    err << "spreads must be >= 0; ";
  if (mode == MonteCarloMode::kStated &&
      std::none_of(calibration.stated_u.begin(), calibration.stated_u.end(),
                   [](double u) { return u > 0.0; })) {
    err << "mode stated needs a fixed parameter with a stated uncertainty u; ";
  }
  err << simulation.Check() << calibration.Check();
  return err.str();
}

namespace {

// The hand-eye offset of run r: U(+-spread) per free hand-eye parameter, from its own seed.
ParamVector HandEyeOffset(const MonteCarloOptions& o, int r) {
  std::seed_seq seq{static_cast<uint64_t>(o.simulation.seed), static_cast<uint64_t>(r)};
  std::mt19937_64 rng(seq);
  const std::array<double, kPoseSize> offset =
      PoseOffset(o.translation_spread_mm, o.rotation_spread_deg, &rng);
  ParamVector d{};
  for (int k = 0; k < kPoseSize; ++k) {
    if (o.calibration.optimize[kHandEyeOffset + k]) d[kHandEyeOffset + k] = offset[k];
  }
  return d;
}

// Run r's draws of the fixed values with a stated u: u_q z, z ~ N(0, 1) from (seed, r, q).
ParamVector StatedDraw(const MonteCarloOptions& o, int r) {
  ParamVector d{};
  for (int q = 0; q < kNumParams; ++q) {
    if (o.calibration.optimize[q] || !(o.calibration.stated_u[q] > 0.0)) continue;
    std::seed_seq seq{static_cast<uint64_t>(o.simulation.seed), static_cast<uint64_t>(r),
                      static_cast<uint64_t>(q)};
    std::mt19937_64 rng(seq);
    d[q] = o.calibration.stated_u[q] * std::normal_distribution<double>(0.0, 1.0)(rng);
  }
  return d;
}

}  // namespace

MonteCarloReport RunMonteCarlo(const MonteCarloOptions& options,
                               const std::function<void(const MonteCarloRun&)>& progress) {
  const std::string error = options.Check();
  CHECK(error.empty()) << error;
  MonteCarloReport report;
  report.options = options;
  // The set-up with the first seed: mode starts calibrates it every run, mode noise in run 0.
  SimulationOutput first;
  const bool one_data_set =
      options.mode == MonteCarloMode::kStarts || options.mode == MonteCarloMode::kStated;
  if (one_data_set || options.calibration_from_simulation) {
    first = Simulate(options.simulation);
  }
  if (options.calibration_from_simulation) {
    const int threads = options.calibration.lm.threads;
    report.options.calibration = ConfigForSimulation(options.simulation, first.scans).options;
    report.options.calibration.lm.threads = threads;
    report.options.calibration.stated_u = options.calibration.stated_u;
  }
  const MonteCarloOptions& o = report.options;
  for (int r = 0; r < o.runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    MonteCarloRun run;
    run.run = r;
    SimulationOptions so = o.simulation;
    CalibrationOptions co = o.calibration;
    co.lm.dev_every_iteration = false;
    const ParamVector stated = StatedDraw(o, r);
    for (int q = 0; q < kNumParams; ++q) co.values[q] += stated[q];
    if (o.mode == MonteCarloMode::kNoise) {
      so.seed = o.simulation.seed + static_cast<uint64_t>(r);
    } else if (o.mode != MonteCarloMode::kStated) {
      const ParamVector d = HandEyeOffset(o, r);
      for (int i = 0; i < kNumParams; ++i) {
        co.values[i] += d[i];
        if (o.mode == MonteCarloMode::kHandEye) so.truth[i] += d[i];
      }
      if (o.mode == MonteCarloMode::kHandEye)
        so.seed = o.simulation.seed + static_cast<uint64_t>(r);
    }
    run.seed = so.seed;
    run.truth = so.truth;
    const bool reuse_first =
        one_data_set || (o.mode == MonteCarloMode::kNoise && r == 0 && !first.scans.scans.empty());
    const SimulationOutput local = reuse_first ? SimulationOutput() : Simulate(so);
    const ScanSet& scans = reuse_first ? first.scans : local.scans;
    const CalibrationResult result = Calibrate(scans, co);
    run.values = result.values;
    run.converged = result.converged;
    run.dev_mm = result.dev_mm;
    const CovarianceEstimate& c = result.covariance;
    for (int i = 0; i < kNumParams; ++i) {
      run.std_robot[i] = run.std_independent[i] = run.std_stated[i] = std::nan("");
    }
    if (c.computed) {
      for (size_t a = 0; a < c.params.size(); ++a) {
        run.std_robot[c.params[a]] = c.StdAt(c.robot, a);
        run.std_independent[c.params[a]] = c.StdAt(c.independent, a);
        run.std_stated[c.params[a]] = c.stated.rows() == static_cast<Eigen::Index>(c.params.size())
                                          ? c.StdAt(c.stated, a)
                                          : 0.0;
      }
    }
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (progress) progress(run);
    report.runs.push_back(run);
  }
  std::vector<const MonteCarloRun*> ok;
  for (const MonteCarloRun& run : report.runs) {
    if (run.converged) ok.push_back(&run);
  }
  report.converged = static_cast<int>(ok.size());
  std::vector<int> free;
  for (int i = 0; i < kNumParams; ++i) {
    if (o.calibration.optimize[i]) free.push_back(i);
  }
  // In hand-eye mode the truth moves: spreads of the error (value - truth), which for the
  // parameters that stay is the spread of the value.
  auto error_of = [](const MonteCarloRun& run, int i) { return run.values[i] - run.truth[i]; };
  const double n = static_cast<double>(ok.size());
  std::vector<double> mean_err(free.size(), 0.0);
  for (size_t a = 0; a < free.size(); ++a) {
    MonteCarloParameter p;
    p.param = free[a];
    std::vector<double> sr, si, ss_stated;
    int within = 0;
    for (const MonteCarloRun* run : ok) {
      p.mean += run->values[p.param] / n;
      mean_err[a] += error_of(*run, p.param) / n;
      sr.push_back(run->std_robot[p.param]);
      si.push_back(run->std_independent[p.param]);
      ss_stated.push_back(run->std_stated[p.param]);
      if (std::abs(error_of(*run, p.param)) <= 3.0 * run->std_robot[p.param]) ++within;
    }
    double ss = 0.0;
    for (const MonteCarloRun* run : ok) {
      const double e = error_of(*run, p.param) - mean_err[a];
      ss += e * e;
    }
    p.spread = n > 1 ? std::sqrt(ss / (n - 1)) : std::nan("");
    p.std_robot = Median(sr);
    p.std_independent = Median(si);
    p.std_stated = Median(ss_stated);
    p.within_3_std = n > 0 ? within / n : std::nan("");
    p.mean_error = mean_err[a];
    report.parameters.push_back(p);
  }
  report.sample_covariance.assign(free.size(), std::vector<double>(free.size(), std::nan("")));
  if (n > 1) {
    for (size_t a = 0; a < free.size(); ++a) {
      for (size_t b = 0; b < free.size(); ++b) {
        double s = 0.0;
        for (const MonteCarloRun* run : ok) {
          s += (error_of(*run, free[a]) - mean_err[a]) * (error_of(*run, free[b]) - mean_err[b]);
        }
        report.sample_covariance[a][b] = s / (n - 1);
      }
    }
  }
  return report;
}

}  // namespace lpcal
