// Monte Carlo checks of the uncertainty a calibration reports (the paper's Table 1,
// Figure 12 and Table 2), on simulations of the paper's set-up.
//
// Modes, run r = 0 .. runs-1 (seeds derived from `seed`, so a run is reproducible alone):
//   noise    re-simulated noise realizations (simulation seed seed + r) of one set-up, each
//            calibrated from the configuration's initial values (Figure 12);
//   starts   one simulation (seed `seed`), calibrated from the initial values plus
//            U(+-rotation_spread_deg) on the free hand-eye rotations and
//            U(+-translation_spread_mm) on its translations (Table 1);
//   hand-eye re-simulated set-ups whose true hand-eye pose is the paper's plus the same
//            U(+-...) offsets, plate and intrinsics unchanged (Table 2), each from initial
//            values that are the configuration's plus that offset;
//   stated   one simulation (seed `seed`), calibrated from the configuration with only its
//            fixed values that state an uncertainty drawn (below): the spread is the stated
//            uncertainties' part alone, set beside each run's std_stated (solver/covariance.h).
// In every mode each fixed parameter q with a stated u_q > 0 (CalibrationOptions::stated_u) is
// held, in run r, at its configured value + u_q z, z ~ N(0, 1) from the seed (seed, r, q):
// the reported std, which counts u_q, is then set against a spread that holds it too.
// Per parameter: the sample mean and standard deviation over the converged runs (the Monte
// Carlo spread), the median of the std each calibration reported (robot and independent
// estimates), their ratios to the spread, and the share of runs whose error against the
// truth lies within 3 reported std; the sample covariance over the runs beside the mean
// reported one.
#ifndef LPCAL_SOLVER_MONTE_CARLO_H_
#define LPCAL_SOLVER_MONTE_CARLO_H_

#include <functional>
#include <string>
#include <vector>

#include "model/simulator.h"
#include "solver/calibrate.h"
#include "solver/types.h"

namespace lpcal {

struct MonteCarloOptions {
  MonteCarloMode mode = MonteCarloMode::kNoise;
  SimulationOptions simulation;  // the set-up (seed: the first run's)
  CalibrationOptions calibration;
  // Instead of `calibration`'s settings (its lm.threads and stated_u kept): the configuration lpcal
  // simulate writes for the set-up (solver/simulation_config.h), from its first simulation
  // (the one mode starts shares and mode noise's run 0 uses, simulated once).
  bool calibration_from_simulation = false;
  int runs = 20;
  double rotation_spread_deg = 5.0;
  double translation_spread_mm = 7.5;
  std::string Check() const;
};

struct MonteCarloRun {
  int run = 0;
  uint64_t seed = 0;
  ParamVector truth{};
  ParamVector values{};
  ParamVector std_robot{};  // NaN where not estimated
  ParamVector std_independent{};
  ParamVector std_stated{};  // the stated uncertainties' part (0 where none is stated)
  bool converged = false;
  double dev_mm = 0.0;
  double seconds = 0.0;
};

struct MonteCarloParameter {
  int param = -1;
  double mean = 0.0;
  double spread = 0.0;           // sample std over the converged runs
  double std_robot = 0.0;        // median reported
  double std_independent = 0.0;  // median reported
  double std_stated = 0.0;       // median reported (the part of both from stated u)
  double within_3_std = 0.0;     // share of converged runs, robot estimate
  double mean_error = 0.0;       // mean of value - truth
};

struct MonteCarloReport {
  MonteCarloOptions options;
  std::vector<MonteCarloRun> runs;
  int converged = 0;
  std::vector<MonteCarloParameter> parameters;         // the free ones
  std::vector<std::vector<double>> sample_covariance;  // over the free ones
};

// progress(run) after every calibration.
MonteCarloReport RunMonteCarlo(const MonteCarloOptions& options,
                               const std::function<void(const MonteCarloRun&)>& progress = {});

}  // namespace lpcal

#endif  // LPCAL_SOLVER_MONTE_CARLO_H_
