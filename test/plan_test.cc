// A plan's prediction (solver/plan.h) against the std that calibrations of scans from the same
// poses report, and its refusals.
#include "solver/plan.h"

#include <gtest/gtest.h>

#include <cmath>

#include "small_simulation.h"
#include "solver/calibrate.h"

namespace lpcal {
namespace {

// Detection noise 0.1 px, the paper's robot (0.1 mm, 0.01 deg per scan, 0.02 mm jitter), 20
// profiles a scan. The prediction (noise-free ray tracing at the truth, sigma_v stated) and the
// calibration of the noisy scans (sigma_v measured, H at the fitted values) compute the same
// covariance from different inputs: they differ by what the measured sigma_v (median of
// ~20,000 second differences: ~1 % std), the fitted values and the calibration's Huber
// (its pulled points' constant force, solver/covariance.h) move: measured 0.958 (RZ_SZ) to
// 1.000; 8 % bounds it with room. (That both are the spread of repeated calibrations is the
// Monte Carlo's to show: docs/plan-and-verify.md.)
TEST(PlanTest, PredictsTheStdACalibrationReports) {
  SimulationOptions so = SmallSimulation("paper", 20);
  so.seed = 2;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;
  HoldFixedAtTruth(so.truth, &o);
  o.lm.dev_every_iteration = false;
  const CalibrationResult r = Calibrate(sim.scans, o);
  ASSERT_TRUE(r.converged);
  CalibrationOptions nominal = o;
  nominal.values = so.truth;  // the cell the plan predicts for
  const PlanPrediction p = PredictPlan(sim.scans, nominal, so.sigma_v_px);
  ASSERT_TRUE(p.computed);
  int checked = 0;
  for (int i = 0; i < kNumParams; ++i) {
    if (!o.optimize[i]) continue;
    const double reported = r.covariance.Std(i), predicted = p.covariance.Std(i);
    std::printf("%-6s predicted %.4g reported %.4g (%.3f)\n", ParamName(i), predicted, reported,
                predicted / reported);
    EXPECT_NEAR(predicted, reported, 0.08 * reported) << ParamName(i);
    ++checked;
  }
  EXPECT_EQ(checked, 18);
  // The expected DEV is the data's at the truth (the noise and the robot's error), which the
  // fit undercuts by what it absorbs: between the fit's and 1.3 x it.
  EXPECT_GT(p.expected_dev_mm, r.dev_mm);
  EXPECT_LT(p.expected_dev_mm, 1.3 * r.dev_mm);
}

TEST(PlanTest, RefusesWhatHasNoNominalCell) {
  SimulationOptions so = SmallSimulation("detection-only", 3);
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;
  EXPECT_EQ(PlanRefusal(sim.scans, o), "");
  o.hand_eye_start = StartSource::kAuto;
  EXPECT_NE(PlanRefusal(sim.scans, o).find("a plan needs their nominal values"), std::string::npos);
  const PlanPrediction p = PredictPlan(sim.scans, o, 0.1);
  EXPECT_FALSE(p.computed);
  ASSERT_FALSE(p.warnings.empty());
}

}  // namespace
}  // namespace lpcal
