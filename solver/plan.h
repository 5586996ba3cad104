// A scan plan's predicted uncertainty, before any scan is taken (`lpcal plan`): the plate
// ray-traced from the configuration's nominal cell at the given robot poses, then the same
// covariance that a calibration of those scans computes (solver/covariance.h), with the
// detection noise and the robot's accuracy stated instead of measured.
//
//   1. Simulate (model/simulator.h) at the scans' flange poses, with the configuration's
//      values as the truth (its hand-eye, plate and intrinsics: the nominal cell), no noise.
//   2. At those values the residuals are zero; the information sums over the final stage's
//      points (detection form, plain squares) give H, H_s, B and R.
//   3. sigma_v is stated (the sums' measured noise set to it), and the residuals' expected sum
//      of squares E[r^T r] = sigma_v^2 sum s_i^2 + tr(U J_eta^T J_eta) stands in for the
//      measured one, so that
//        C_rob = sigma_v^2 H^+ H_s H^+ + H^+ B H^+,   C_ind = E[r^T r] / (N - rank) H^+,
//      exactly the calibration's formulas on data of that noise, and the identifiability of
//      the same J.
//   4. The expected DEV: sqrt(E[r^T r] / N), the DEV at the true parameters; a fit comes out
//      lower by what the parameters absorb of the robot's error (12 % on the paper preset).
// The detections of the scans are not used, only their poses, image size and ids.
#ifndef LPCAL_SOLVER_PLAN_H_
#define LPCAL_SOLVER_PLAN_H_

#include <string>
#include <vector>

#include "model/scan_set.h"
#include "model/simulator.h"
#include "solver/calibration_options.h"
#include "solver/covariance.h"
#include "solver/identifiability.h"

namespace lpcal {

struct PlanPrediction {
  bool computed = false;
  CovarianceEstimate covariance;  // covariance.Std(i): the predicted std (the chosen estimate)
  Identifiability identifiability;
  double sigma_v_px = 0.0;       // stated
  double expected_dev_mm = 0.0;  // step 4
  size_t points = 0;             // detected in the ray tracing, after clipping and reduction
  SimulationStats stats;         // of the ray tracing
  std::vector<std::string> warnings;
};

// The simulation of the configuration's nominal cell (its values as the truth, its plate),
// noise-free and without robot error, for images of width x height: what a plan is
// ray-traced with (here and solver/plan_proposal.h).
SimulationOptions NominalCellSimulation(const CalibrationOptions& options, int width, int height);

// Empty if a plan can be predicted for these scans and options, else why not (the
// configuration's "auto" starts, sensor_xz scans, invalid options).
std::string PlanRefusal(const ScanSet& scans, const CalibrationOptions& options);

PlanPrediction PredictPlan(const ScanSet& scans, const CalibrationOptions& options,
                           double sigma_v_px);

}  // namespace lpcal

#endif  // LPCAL_SOLVER_PLAN_H_
