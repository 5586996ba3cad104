// Locating a second plate with a finished calibration (solver/locate.h): the paper's
// section 5.3 on simulations, the second plate turned ~90 deg about Z_B elsewhere in the cell.
#include "solver/locate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "model/simulator.h"
#include "solver/simulation_config.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

ParameterCovariance CalibrationCovariance(const CovarianceEstimate& c) {
  ParameterCovariance out;
  std::vector<int> keep;
  for (size_t a = 0; a < c.params.size(); ++a) {
    if (c.params[a] < kPlateOffset) keep.push_back(static_cast<int>(a));
  }
  out.matrix.resize(keep.size(), keep.size());
  for (size_t a = 0; a < keep.size(); ++a) {
    out.params.push_back(c.params[keep[a]]);
    for (size_t b = 0; b < keep.size(); ++b) out.matrix(a, b) = c.Chosen()(keep[a], keep[b]);
  }
  return out;
}

TEST(LocateTest, SecondPlateWithinReportedStd) {
  // The calibration: the paper's robot, 20 profiles per scan.
  SimulationOptions first = SmallSimulation("paper", 20);
  first.seed = 1;
  const SimulationOutput sim1 = Simulate(first);
  CalibrationOptions o1 = ConfigForSimulation(first, sim1.scans).options;
  o1.lm.dev_every_iteration = false;
  const CalibrationResult cal = Calibrate(sim1.scans, o1);
  ASSERT_TRUE(cal.converged) << (cal.warnings.empty() ? "" : cal.warnings[0]);
  ASSERT_TRUE(cal.covariance.computed);

  // The second plate: elsewhere, turned about Z_B; other noise.
  SimulationOptions second = first;
  second.seed = 2;
  const double pose[6] = {700.0, 900.0, -239.7, 0.8, -0.3, 90.5};
  for (int k = 0; k < kPoseSize; ++k) second.truth[kPlateOffset + k] = pose[k];
  const SimulationOutput sim2 = Simulate(second);
  CalibrationOptions o2 = ConfigForSimulation(second, sim2.scans).options;
  for (int i = 0; i < kPlateOffset; ++i) o2.values[i] = cal.values[i];
  o2.lm.dev_every_iteration = false;
  const ParameterCovariance cc = CalibrationCovariance(cal.covariance);
  const LocateResult r = LocatePlate(sim2.scans, o2, &cc);
  ASSERT_TRUE(r.fit.converged) << (r.fit.warnings.empty() ? "" : r.fit.warnings[0]);
  ASSERT_TRUE(r.has_calibration_covariance);
  for (int k = 0; k < kPoseSize; ++k) {
    const int i = kPlateOffset + k;
    const double error = r.fit.values[i] - pose[k];
    // Within 3 std of what it reports (all six: ~98 % for a correct std; the seed is fixed).
    EXPECT_LE(std::abs(error), 3.0 * r.Std(k)) << ParamName(i) << " std " << r.Std(k);
    // The calibration's own uncertainty dominates the translations (its hand-eye
    // translations scatter by ~0.3 mm under this robot): the fit's alone would be too small.
    if (k < 3) {
      EXPECT_GT(r.calibration_covariance(k, k), r.fit_covariance(k, k));
    }
  }
  // Intrinsics and hand-eye stayed where the calibration put them.
  for (int i = 0; i < kPlateOffset; ++i) EXPECT_EQ(r.fit.values[i], cal.values[i]);
}

}  // namespace
}  // namespace lpcal
