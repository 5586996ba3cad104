// End-to-end round trips: truth -> simulate -> perturbed initial values (Table A1) ->
// calibrate -> compare, at reduced density (CI time); the full-density figures are in
// docs/validation.md and are produced by scripts/validate.sh.
#include "solver/calibrate.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "model/simulator.h"
#include "solver/covariance.h"
#include "solver/data_checks.h"
#include "solver/deviation.h"
#include "solver/lm_calibration.h"
#include "solver/simulation_config.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

double MaxAbs(const ParamVector& a, const ParamVector& b, std::initializer_list<int> idx) {
  double m = 0.0;
  for (int i : idx) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// `profiles` profiles of `points` points each (only the counts matter to the plan).
Observations CountedObservations(size_t profiles, uint32_t points) {
  Observations obs;
  obs.u.assign(profiles * points, 0);
  obs.v.assign(profiles * points, 0.0);
  for (size_t k = 0; k < profiles; ++k) {
    ProfileObservation p;
    p.begin = static_cast<uint32_t>(k * points);
    p.end = p.begin + points;
    obs.profiles.push_back(p);
  }
  return obs;
}

std::vector<int> Strides(const std::vector<LmStage>& plan) {
  std::vector<int> s;
  for (const LmStage& st : plan) s.push_back(st.profile_stride);
  return s;
}

// The stages' strides by hand (solver/calibration_options.h): the configured 16 (blur), 16,
// 4, 1 (blend), lowered to at most min(profiles / (4 x 24), N / min_stage_points) and, before
// the final stage, raised to at least ceil(N / max_stage_points).
TEST(PlanLmStagesTest, StridesFollowTheFloorsAndTheCap) {
  const CalibrationOptions options;
  // Full density: 6,390 profiles x 659 = 4,211,010 points; the cap 300,000 asks for 15 at
  // least (4,211,010 / 15 = 280,734), the floors allow 66.
  EXPECT_EQ(Strides(PlanLmStages(CountedObservations(6390, 659), options)),
            (std::vector<int>{16, 16, 15, 1}));
  // 53 profiles per scan (795, 523,905 points): the floor 795 / 96 = 8 lowers the 16s; the
  // cap asks for 2 and leaves the 4.
  EXPECT_EQ(Strides(PlanLmStages(CountedObservations(795, 659), options)),
            (std::vector<int>{8, 8, 4, 1}));
  // A cap the floors do not allow: raised only as far as they let it (8), never the final.
  CalibrationOptions capped = options;
  capped.lm.max_stage_points = 1000;
  EXPECT_EQ(Strides(PlanLmStages(CountedObservations(795, 659), capped)),
            (std::vector<int>{8, 8, 8, 1}));
}

struct SimRun {
  SimulationOutput sim;
  CalibrationOptions options;
  CalibrationResult result;
  DevSummary dev_truth;
};

// 15 scans x `profiles` profiles; the paper's defaults (theta, cU, cV, k2, dU, dV fixed at
// the truth), everything else from Table A1.
SimRun CalibrateSim(const std::string& preset, int profiles, uint64_t seed) {
  SimRun r;
  SimulationOptions so = SmallSimulation(preset, profiles);
  so.seed = seed;
  r.sim = Simulate(so);
  HoldFixedAtTruth(so.truth, &r.options);
  r.options.lm.dev_every_iteration = false;
  r.result = lpcal::Calibrate(r.sim.scans, r.options);
  const Observations obs = BuildObservations(r.sim.scans, r.options.clip, r.options.reduction);
  r.dev_truth = ExactDev(obs, so.truth, r.options);
  return r;
}

// Detection noise only, 40 profiles per scan (~400 k points, ~1/10 of the paper's density).
// At full density an independent simulation puts the scatter at a few um and a few
// thousandths of a degree (docs/model.md); at 1/10 of the points it is ~3x larger. The bounds
// below are ~3x the full-density acceptance bounds of the issue: a model or solver defect
// shows as errors of 0.1 mm and 0.1 deg and more (Table A1 starts 2-6 mm and 3-5 deg off).
TEST(CalibrateTest, DetectionOnlyRecoversTruth) {
  const SimRun r = CalibrateSim("detection-only", 40, 7);
  const ParamVector& t = PaperTruth();
  const ParamVector& e = r.result.values;
  ASSERT_TRUE(r.result.converged) << (r.result.warnings.empty() ? "" : r.result.warnings[0]);
  // The fit cannot be worse than the truth on its own data (it minimizes nearly the same sum).
  EXPECT_LE(r.result.dev_mm, r.dev_truth.dev_mm * (1 + 1e-4));
  EXPECT_GE(r.result.dev_mm, r.dev_truth.dev_mm * 0.99);
  EXPECT_LT(MaxAbs(e, t, {kXSZ, kYSZ, kZSZ, kXBR, kYBR, kZBR}), 0.03);         // mm
  EXPECT_LT(MaxAbs(e, t, {kRXSZ, kRYSZ, kRZSZ, kRXBR, kRYBR, kRZBR}), 0.015);  // deg
  EXPECT_LT(std::abs(e[kF] - t[kF]), 0.006);
  EXPECT_LT(std::abs(e[kAlpha] - t[kAlpha]), 0.003);
  EXPECT_LT(std::abs(e[kL] - t[kL]), 0.02);
  EXPECT_LT(std::abs(e[kK1] - t[kK1]), 0.006);
  // Fixed parameters stay where they were put.
  EXPECT_EQ(e[kCU], t[kCU]);
  EXPECT_EQ(e[kTheta], t[kTheta]);
  std::printf("DEV %.6f mm (truth %.6f), %d iterations\n", r.result.dev_mm, r.dev_truth.dev_mm,
              r.result.iterations);
}

// Detection noise of 0.3 px (3x the paper's) on 40 profiles per scan, the same data twice.
// With the height residual in the final stage, f and L come out 4.4 and 5.1 of their std
// high (the errors-in-variables bias, solver/profile_cost.h; measured with lpcal calibrate
// and solver.final_stage_residual "height"); the detection form leaves every free parameter
// within 3 std of the truth (measured: 1.6 std at most, RZ_BR).
TEST(CalibrateTest, DetectionFormHasNoErrorsInVariablesBias) {
  SimulationOptions so = SmallSimulation("detection-only", 40);
  so.sigma_v_px = 0.3;
  so.seed = 1;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o = ConfigForSimulation(so, sim.scans).options;
  o.lm.dev_every_iteration = false;
  CalibrationOptions height = o;
  height.lm.final_stage_residual = ResidualForm::kHeight;
  const CalibrationResult d = lpcal::Calibrate(sim.scans, o);
  const CalibrationResult h = lpcal::Calibrate(sim.scans, height);
  ASSERT_TRUE(d.converged) << (d.warnings.empty() ? "" : d.warnings[0]);
  ASSERT_TRUE(h.converged) << (h.warnings.empty() ? "" : h.warnings[0]);
  ASSERT_TRUE(d.covariance.computed);
  for (int p : d.covariance.params) {
    EXPECT_LT(std::abs(d.values[p] - so.truth[p]), 3.0 * d.covariance.Std(p)) << ParamName(p);
  }
  // The same data in the height form: f's bias is there to be removed (else this test could
  // not tell the forms apart).
  EXPECT_GT(h.values[kF] - so.truth[kF], 3.0 * h.covariance.Std(kF));
  EXPECT_GT(h.values[kL] - so.truth[kL], 3.0 * h.covariance.Std(kL));
  EXPECT_EQ(d.stages.back().residual, ResidualForm::kDetection);
  EXPECT_EQ(h.stages.back().residual, ResidualForm::kHeight);
}

// The final stage's Huber floor per profile (solver/point_loss.h) follows the robot's error
// where it is: detection-only scans (no robot error: every profile's residuals the detection
// noise's, tau_j ~ 0) with one scan's recorded poses moved by a rigid error, 0.3 mm along
// the flange's z and 0.02 deg, that the hand-eye and plate shared by the 15 scans cannot
// take up. That scan's profiles get floors far above every other profile's.
TEST(CalibrateTest, HuberFloorPerProfileFollowsTheRobotsError) {
  SimulationOptions so = SmallSimulation("detection-only", 20);
  so.seed = 3;
  SimulationOutput sim = Simulate(so);
  const int moved = 7;
  const double error[6] = {0.0, 0.0, 0.3, 0.02, 0.0, 0.0};  // mm, deg (xyz_fixed)
  const Rigid3<double> flange_from_moved = RigidFromPose(error);
  for (Rigid3<double>& pose : sim.scans.scans[moved].base_from_flange) {
    pose = Compose(pose, flange_from_moved);
  }
  CalibrationOptions o = ConfigForSimulation(so, sim.scans).options;
  o.lm.dev_every_iteration = false;
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  ASSERT_TRUE(r.converged) << (r.warnings.empty() ? "" : r.warnings[0]);
  const StageRecord& last = r.stages.back();
  ASSERT_EQ(last.loss, LossType::kHuber);
  ASSERT_TRUE(last.loss_profile_floor_mm);
  const Observations obs = BuildObservations(sim.scans, o.clip, o.reduction);
  ASSERT_EQ(last.loss_profile_floor_mm->size(), obs.profiles.size());
  double least_moved = 1e300, most_other = 0.0;
  for (size_t j = 0; j < obs.profiles.size(); ++j) {
    const double f = (*last.loss_profile_floor_mm)[j];
    if (obs.profiles[j].scan == moved) {
      least_moved = std::min(least_moved, f);
    } else {
      most_other = std::max(most_other, f);
    }
  }
  // Measured: the moved scan's k tau_j at least 0.88 mm (3 x about 0.29 mm: the 0.3 mm the fit
  // could not spread over the other scans), the others' at most 0.13 mm, one tau over all
  // points 0.081 mm; a factor 3 keeps the test clear of both.
  EXPECT_GT(least_moved, 3.0 * most_other);
  EXPECT_GT(least_moved, 3.0 * last.loss_floor_mm);
}

// The compressed residual blocks (solver/compressed_cost.h) hand Ceres the normal equations,
// cost and gradient of the full blocks, so LM takes the same steps: the same iterations per
// stage and the same estimate. Against the full problem (compress_jacobian false, Ceres' own
// 18-column Jacobian of every point) on the paper preset at 20 profiles per scan: each
// parameter within 1e-3 of its std (measured at full density: 8e-6 std at most; the two
// differ only by the rounding of J^T J and J^T r, amplified by the conditioning of f, L,
// alpha), the std within 1e-6 relative (the covariance pass does not
// use Ceres' blocks), the iterations per stage equal (a different step would show as more).
TEST(CalibrateTest, CompressedBlocksTakeTheFullProblemsSteps) {
  SimulationOptions so = SmallSimulation("paper", 20);
  so.seed = 5;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o = ConfigForSimulation(so, sim.scans).options;
  o.lm.dev_every_iteration = false;
  // Ceres' own stop in both (the closing step needs the compressed blocks' sums).
  o.lm.final_step_tolerance_std = 0.0;
  CalibrationOptions full = o;
  full.lm.compress_jacobian = false;
  const CalibrationResult c = lpcal::Calibrate(sim.scans, o);
  const CalibrationResult f = lpcal::Calibrate(sim.scans, full);
  ASSERT_TRUE(c.converged) << (c.warnings.empty() ? "" : c.warnings[0]);
  ASSERT_TRUE(f.converged) << (f.warnings.empty() ? "" : f.warnings[0]);
  ASSERT_EQ(c.stages.size(), f.stages.size());
  for (size_t k = 0; k < c.stages.size(); ++k) {
    EXPECT_EQ(c.stages[k].iterations, f.stages[k].iterations) << "stage " << k;
  }
  for (int p : f.covariance.params) {
    const double sd = f.covariance.Std(p);
    EXPECT_LT(std::abs(c.values[p] - f.values[p]), 1e-3 * sd) << ParamName(p);
    EXPECT_NEAR(c.covariance.Std(p), sd, 1e-6 * sd) << ParamName(p);
  }
}

// The final stage's closing Gauss-Newton step (solver/closing_step.h) against Ceres' own stop
// on the same data. The closing run stops early (its stage records the step), the step left
// at its solution, measured by the uncertainty's pass (RemainingStep, from sums that do not
// come from the closing step's), is within the tolerance, and every parameter lies within
// the two runs' steps left (plus 1e-3) of its noise-only std of the fully converged one:
// Cauchy-Schwarz bounds each parameter by the Mahalanobis length. At Ceres' function
// tolerance (1e-9 of the cost, ~2e5 points here) the step left is a few hundredths of that
// std at most (the last step's relative cost change times N, square-rooted: 0.014 for the
// last step, less for what it leaves): 0.02.
TEST(CalibrateTest, ClosingStepLandsWhereFullConvergenceDoes) {
  SimulationOptions so = SmallSimulation("paper", 20);
  so.seed = 6;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o = ConfigForSimulation(so, sim.scans).options;
  o.lm.dev_every_iteration = false;
  CalibrationOptions full = o;
  full.lm.final_step_tolerance_std = 0.0;
  const CalibrationResult c = lpcal::Calibrate(sim.scans, o);
  const CalibrationResult f = lpcal::Calibrate(sim.scans, full);
  ASSERT_TRUE(c.converged) << (c.warnings.empty() ? "" : c.warnings[0]);
  ASSERT_TRUE(f.converged) << (f.warnings.empty() ? "" : f.warnings[0]);
  ASSERT_FALSE(c.stages.empty());
  EXPECT_TRUE(std::isfinite(c.stages.back().closing_step_std));
  EXPECT_FALSE(std::isfinite(f.stages.back().closing_step_std));
  EXPECT_LE(c.stages.back().iterations, f.stages.back().iterations);
  EXPECT_FALSE(c.closing_step_redone);
  EXPECT_LE(c.final_step_std, o.lm.final_step_tolerance_std);
  EXPECT_LE(f.final_step_std, 0.02);
  const double bound = c.final_step_std + f.final_step_std + 1e-3;
  for (size_t a = 0; a < f.covariance.params.size(); ++a) {
    const int p = f.covariance.params[a];
    const double sd = f.covariance.StdAt(f.covariance.independent, a);
    EXPECT_LT(std::abs(c.values[p] - f.values[p]), bound * sd) << ParamName(p);
  }
}

// From Table A1 moved by the paper's randomization at its corner (+-5 deg, +-7.5 mm): Y_SZ
// starts 13.3 mm off, past half the groove pitch, where a fit on the smooth plate alone locks
// onto the neighbouring groove: on this very data with `blur_schedule_mm: []` it ends at DEV
// 0.45 mm, 26 mm off (measured with lpcal calibrate). The coarse stage brings it into the
// right basin.
TEST(CalibrateTest, FarStartConvergesThroughCoarseStages) {
  SimulationOptions so = SmallSimulation("detection-only", 40);
  so.seed = 11;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;
  HoldFixedAtTruth(so.truth, &o);
  o.values[kXSZ] += 7.5;
  o.values[kYSZ] -= 7.5;
  o.values[kZSZ] -= 7.5;
  o.values[kRXSZ] += 5.0;
  o.values[kRYSZ] -= 5.0;
  o.values[kRZSZ] += 5.0;
  o.lm.dev_every_iteration = false;
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  ASSERT_TRUE(r.converged) << (r.warnings.empty() ? "" : r.warnings[0]);
  // Same bounds as DetectionOnlyRecoversTruth: the start must not matter.
  EXPECT_LT(MaxAbs(r.values, so.truth, {kXSZ, kYSZ, kZSZ, kXBR, kYBR, kZBR}), 0.03);
  EXPECT_LT(MaxAbs(r.values, so.truth, {kRXSZ, kRYSZ, kRZSZ, kRXBR, kRYBR, kRZBR}), 0.015);
}

// A fixed cU with a stated u of 0.5 px (solver/covariance.h, "Stated uncertainties"): the std
// it adds to each free parameter is the linearized response |S| u, checked against the full
// nonlinear refits of the same scans with cU held u to either side (u != 1, so that u and
// u^2 differ). Measured with lpcal
// calibrate on the paper preset at 40 profiles: the central difference and |S| agree to 0.1 %
// for the four parameters cU moves (X_SZ 0.068 mm, Y_SZ 0.066 mm, RX_SZ 0.037 deg, RX_BR 0.033
// deg per px); 5 % leaves room for the fits' own convergence (function tolerance 1e-9) and
// is far below a wrong sign, factor or column (which moves the figure by its whole size).
TEST(CalibrateTest, StatedUncertaintyOfFixedCuIsTheRefitsResponse) {
  const SimRun base = CalibrateSim("detection-only", 20, 3);  // cU exact: the plain fit
  const SimulationOutput& sim = base.sim;
  CalibrationOptions o = base.options;
  o.stated_u[kCU] = 0.5;
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  ASSERT_TRUE(r.converged);
  const CovarianceEstimate& c = r.covariance;
  ASSERT_EQ(c.stated.rows(), static_cast<Eigen::Index>(c.params.size()));
  CalibrationOptions up = o, down = o;
  up.stated_u[kCU] = down.stated_u[kCU] = 0.0;
  up.values[kCU] += 0.5;
  down.values[kCU] -= 0.5;
  const CalibrationResult ru = lpcal::Calibrate(sim.scans, up);
  const CalibrationResult rd = lpcal::Calibrate(sim.scans, down);
  ASSERT_TRUE(ru.converged && rd.converged);
  int checked = 0;
  for (size_t a = 0; a < c.params.size(); ++a) {
    const int i = c.params[a];
    const double linear = c.StdAt(c.stated, a);
    const double refit = std::abs(ru.values[i] - rd.values[i]) / 2.0;
    if (linear < 0.05 * c.Std(i)) continue;  // cU barely moves it: convergence noise only
    ++checked;
    EXPECT_NEAR(linear, refit, 0.05 * refit) << ParamName(i);
    // And it is in the reported std: var = var(without u) + var(stated).
    EXPECT_GT(c.Std(i), linear) << ParamName(i);
  }
  EXPECT_GE(checked, 3);  // cU's weak direction: the hand-eye translations, RX_SZ, RX_BR
  // Without the stated u the std is the fit's alone: the stated part comes on top of it.
  const CalibrationResult& plain = base.result;
  ASSERT_TRUE(plain.converged);
  for (size_t a = 0; a < c.params.size(); ++a) {
    const double s0 = plain.covariance.StdAt(plain.covariance.robot, a);
    const double st = c.StdAt(c.stated, a);
    // The same fit (u does not enter the solve): equal up to rounding, 1e-9.
    EXPECT_NEAR(c.StdAt(c.robot, a), std::sqrt(s0 * s0 + st * st), 1e-9 * c.StdAt(c.robot, a))
        << ParamName(c.params[a]);
  }
}

// The plate's tolerances (uncertainty.u_plate_pitch_mm, u_plate_depth_mm) against the
// nonlinear refits with the plate's pitch, or both groove depths, moved by u. Measured with
// lpcal calibrate on the paper preset at 40 profiles, u = 0.01 mm: the pitch moves f by
// 0.0024 mm, alpha by 0.0035 deg, L by 0.0086 mm (the plate is the length standard), the
// depth Z_BR by 0.0084 mm, each within 2.5 % of the refit. One-sided refits (a pitch below 25
// mm would refuse the coarse blur of 12.5 mm), so 5 % also holds their O(u) curvature. The
// flatness (the top's bow, model/plate.h) at u = 0.05 mm, where the refits' convergence noise
// (~1e-6 in p2) stays below 5 %: measured here Z_BR 0.0485 against 0.0483 mm refitted, p2
// 5.11e-5 against 5.02e-5 (at u = 0.01 p2 missed by 10 %: the noise, not the model).
TEST(CalibrateTest, PlateTolerancesAreTheRefitsResponse) {
  const SimRun base = CalibrateSim("detection-only", 20, 4);
  const SimulationOutput& sim = base.sim;
  const CalibrationOptions& o = base.options;
  const CalibrationResult& nominal = base.result;
  ASSERT_TRUE(nominal.converged);
  for (int g = 0; g < kNumPlateTolerances; ++g) {
    const double u = g == 2 ? 0.05 : 0.01;
    CalibrationOptions stated = o, moved = o;
    double* stated_u[kNumPlateTolerances] = {&stated.uncertainty.u_plate_pitch_mm,
                                             &stated.uncertainty.u_plate_depth_mm,
                                             &stated.uncertainty.u_plate_flatness_mm};
    *stated_u[g] = u;
    moved.plate = PlateWithTolerance(o.plate, g, u);
    const CalibrationResult r = lpcal::Calibrate(sim.scans, stated);
    const CalibrationResult m = lpcal::Calibrate(sim.scans, moved);
    ASSERT_TRUE(r.converged && m.converged);
    const CovarianceEstimate& c = r.covariance;
    ASSERT_EQ(c.stated_u.size(), kNumParams + kNumPlateTolerances);
    EXPECT_EQ(c.stated_u[kNumParams + g], u);
    int checked = 0;
    for (size_t a = 0; a < c.params.size(); ++a) {
      const int i = c.params[a];
      const double linear = c.StdAt(c.stated, a);
      if (linear < 0.05 * c.Std(i)) continue;  // barely moved: convergence noise only
      ++checked;
      EXPECT_NEAR(linear, std::abs(m.values[i] - nominal.values[i]), 0.05 * linear)
          << PlateToleranceName(g) << " " << ParamName(i);
      std::printf("%s %s: linear %.6g, refit %.6g\n", PlateToleranceName(g), ParamName(i), linear,
                  std::abs(m.values[i] - nominal.values[i]));
    }
    EXPECT_GE(checked, 1) << PlateToleranceName(g);
    EXPECT_GT(r.gum.stated[3], 0.0);
  }
}

// The paper's robot error: the fit absorbs per-scan errors, so its DEV is below the truth's.
TEST(CalibrateTest, PaperPresetFitsBelowTruthDev) {
  const SimRun r = CalibrateSim("paper", 30, 3);
  EXPECT_LE(r.result.dev_mm, r.dev_truth.dev_mm);
  // ...but not far below: the per-scan errors are not parameters (at most ~20 % of the DEV).
  EXPECT_GT(r.result.dev_mm, 0.8 * r.dev_truth.dev_mm);
  // Every free parameter against the truth in units of its reported std (the robot
  // estimate, solver/covariance.h): the Monte Carlo of docs/uncertainty.md puts the reported
  // std at 0.92-1.20 of the spread for this preset, so a bound of 4 std fails by chance with
  // p ~ 1e-3 over the 18 free parameters (Gaussian), while a wrong minimum or a biased model
  // is off by tens of std.
  const CalibrationResult& c = r.result;
  ASSERT_TRUE(c.covariance.computed);
  for (int i = 0; i < kNumParams; ++i) {
    if (!c.optimized[i]) continue;
    const double z = (c.values[i] - PaperTruth()[i]) / c.covariance.Std(i);
    std::printf("%-6s error %+.4g, %+.2f std\n", ParamName(i), c.values[i] - PaperTruth()[i], z);
    EXPECT_LT(std::abs(z), 4.0) << ParamName(i);
  }
  // And in plain units, translations and rotations apart: their reported std here is at most
  // 0.47 mm (X_BR) and 0.08 deg (RX_SZ, RX_BR), measured; 2 mm and 0.5 deg are more than 4
  // and 6 of those, and far below the Table A1 start (5.8 mm off in Y_SZ, 5 deg in RZ_SZ) and
  // a wrong minimum (a groove pitch, 25 mm; tens of degrees).
  EXPECT_LT(MaxAbs(c.values, PaperTruth(), {kXSZ, kYSZ, kZSZ, kXBR, kYBR, kZBR}), 2.0);
  EXPECT_LT(MaxAbs(c.values, PaperTruth(), {kRXSZ, kRYSZ, kRZSZ, kRXBR, kRYBR, kRZBR}), 0.5);
  // One sigma_v per result, measured apart from the robot's error (solver/detection_noise.h):
  // the simulator's 0.1 px within 5 % (detection_noise_test: ~1 % sampling error at 12
  // profiles, less here), and the GUM's u_V is that very number.
  EXPECT_GE(c.covariance.sigma_v_triplets, kMinNoiseTriplets);
  EXPECT_NEAR(c.covariance.sigma_v_px, 0.1, 0.005);
  EXPECT_TRUE(c.gum.u_v_from_data);
  EXPECT_EQ(c.gum.u_v_px, c.covariance.sigma_v_px);
}

TEST(CalibrateTest, TooFewPointsIsAWarningNotACrash) {
  SimulationOptions so = PresetOptions("detection-only");
  so.profiles_per_scan = 3;
  so.plan.resize(1);
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;
  o.clip.left_columns = so.width;  // clips everything
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  EXPECT_FALSE(r.converged);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("points are left"), std::string::npos);
}

bool HasWarning(const CalibrationResult& r, const char* text) {
  for (const std::string& w : r.warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

// Data that parse but cannot calibrate: a refusal with its reason, never a good-looking result.
TEST(CalibrateTest, OneOrientationIsRefused) {
  SimulationOptions so = SmallSimulation("detection-only", 12);
  std::vector<ScanPlanEntry> level;
  for (const ScanPlanEntry& e : so.plan) {
    if (e.rx_deg == 0.0 && e.ry_deg == 0.0) level.push_back(e);  // the three standoffs
  }
  ASSERT_EQ(level.size(), 3u);
  so.plan = level;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(HasWarning(r, "share one robot orientation")) << r.warnings[0];
  EXPECT_EQ(r.values, o.values);  // nothing was fitted
  EXPECT_TRUE(std::isnan(r.dev_mm));
  // With the hand-eye known (fixed) the same scans locate the plate: no refusal.
  CalibrationOptions fixed = o;
  for (int i = kHandEyeOffset; i < kHandEyeOffset + 6; ++i) fixed.optimize[i] = false;
  fixed.lm.max_iterations_per_stage = 2;
  fixed.lm.dev_every_iteration = false;
  EXPECT_FALSE(HasWarning(lpcal::Calibrate(sim.scans, fixed), "share one robot orientation"));
}

// A library call with invalid options returns a refused result naming every problem (as
// Ceres' Solve does on invalid options); nothing runs, nothing crashes.
TEST(CalibrateTest, InvalidOptionsAreARefusedResult) {
  const SimulationOutput sim = Simulate(SmallSimulation("detection-only", 3));
  CalibrationOptions o;
  o.values[kF] = -1.0;
  o.lm.max_iterations_per_stage = 0;
  o.lm.final_step_tolerance_std = 1e-4;  // below what the check at the solution resolves
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  EXPECT_TRUE(r.refused);
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(HasWarning(r, "invalid options: f must be > 0 mm (is -1)"));
  EXPECT_TRUE(HasWarning(r, "invalid options: solver.max_iterations_per_stage must be >= 1"));
  EXPECT_TRUE(HasWarning(r,
                         "invalid options: solver.final_step_tolerance_std must be 0 (off) or "
                         "in [0.001, 1) (std)"));
  EXPECT_EQ(r.values, o.values);
  EXPECT_TRUE(r.stages.empty());
  EXPECT_TRUE(std::isnan(r.dev_mm));
  // Valid options are not refused.
  CalibrationOptions good;
  good.lm.max_iterations_per_stage = 1;
  good.lm.dev_every_iteration = false;
  EXPECT_FALSE(lpcal::Calibrate(sim.scans, good).refused);
}

TEST(CalibrateTest, ScansMissingThePlateAreRefused) {
  const SimulationOutput sim = Simulate(SmallSimulation("detection-only", 12));
  CalibrationOptions o;
  o.values[kXBR] += 2000.0;  // the plate 2 m from where it is
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(HasWarning(r, "no point lands on the plate at the initial values"));
  EXPECT_EQ(r.values, o.values);
}

// Initial values far beyond what the coarse stages can pull in (the hand-eye turned 90 deg
// about Z): the plan fails, and the try from the automatic start (solver/auto_start.h) that
// follows reaches the truth (the retry with the hand-eye rotation held is then not needed).
CalibrationOptions FarOffStart() {
  CalibrationOptions o;
  HoldFixedAtTruth(PaperTruth(), &o);
  o.values[kRZSZ] += 90.0;
  // 30 iterations a stage: a failed fit runs again, each run with up to 4 pitch-shift reruns;
  // at 100 iterations a failing run took 17 s.
  o.lm.max_iterations_per_stage = 30;
  o.lm.dev_every_iteration = false;
  return o;
}

TEST(CalibrateTest, FarOffStartEndsAtTheTruthFromTheAutomaticStart) {
  const SimulationOutput sim = Simulate(SmallSimulation("detection-only", 12));
  const CalibrationResult r = lpcal::Calibrate(sim.scans, FarOffStart());
  EXPECT_TRUE(r.converged) << (r.warnings.empty() ? "" : r.warnings[0]);
  ASSERT_EQ(r.attempts.size(), 2u);
  EXPECT_EQ(r.attempts[0].plan, "plan");
  EXPECT_EQ(r.attempts[1].plan, "automatic start");
  EXPECT_FALSE(r.attempts[0].kept);
  EXPECT_TRUE(r.attempts[1].kept);
  // Kept by the truncated score: the failed run scores far worse (measured 0.131 against
  // 0.0025 from the automatic start).
  EXPECT_LT(r.attempts[1].score, 0.5 * r.attempts[0].score);
  ASSERT_TRUE(r.auto_start.has_value());
  EXPECT_TRUE(r.auto_start_fallback);
  EXPECT_EQ(r.hand_eye_start, StartSource::kGiven);
  // At the truth, not in a wrong minimum (a groove pitch, 25 mm; tens of degrees away): the
  // tolerances of FarStartConvergesThroughCoarseStages.
  EXPECT_LT(MaxAbs(r.values, PaperTruth(), {kXSZ, kYSZ, kZSZ, kXBR, kYBR, kZBR}), 2.0);
  EXPECT_LT(MaxAbs(r.values, PaperTruth(), {kRXSZ, kRYSZ, kRZSZ, kRXBR, kRYBR, kRZBR}), 0.5);
}

// With the automatic start off, the failed fit is retried with the hand-eye rotation held
// first, and the better of the two by the truncated score is kept (both fail here).
TEST(CalibrateTest, WithoutTheAutomaticStartAFarOffStartEndsNotConverged) {
  const SimulationOutput sim = Simulate(SmallSimulation("detection-only", 12));
  CalibrationOptions o = FarOffStart();
  o.fallback_to_auto_start = false;
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(HasWarning(r, "above DEV_max") || HasWarning(r, "no point lands on the plate"))
      << (r.warnings.empty() ? "" : r.warnings[0]);
  ASSERT_EQ(r.attempts.size(), 2u);
  EXPECT_EQ(r.attempts[0].plan, "plan");
  EXPECT_EQ(r.attempts[1].plan, "hand-eye rotation held first");
  const int kept = r.attempts[0].kept ? 0 : 1;
  EXPECT_NE(r.attempts[0].kept, r.attempts[1].kept);
  EXPECT_LE(r.attempts[kept].score, r.attempts[1 - kept].score + 0.01);  // a tie keeps the first
  EXPECT_FALSE(r.auto_start.has_value());
}

// A column reduction that leaves the points of a profile farther apart than half the central
// grooves' width (10.97 mm) is refused before any solve (solver/data_checks.h). The spacing
// scales with dN: measured 0.116 mm per column at full density (the median over the paper's
// stand-offs), 6.8 mm at dN = 64; dN = 128 puts the points ~15 mm apart.
TEST(CalibrateTest, TooSparseAlongTheLineIsRefused) {
  const SimulationOutput sim = Simulate(SmallSimulation("detection-only", 12));
  CalibrationOptions o;
  const double full =
      PointSpacingAlongLineMm(BuildObservations(sim.scans, o.clip, o.reduction), o.values);
  EXPECT_GT(full, 0.08);  // mm per column, the bounds of the stand-offs 75..125 mm
  EXPECT_LT(full, 0.2);
  o.reduction.dN = 128;
  o.lm.dev_every_iteration = false;
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 0);
  EXPECT_TRUE(HasWarning(r, "too sparse along the line"))
      << (r.warnings.empty() ? "" : r.warnings[0]);
  o.reduction.dN = 64;
  const double at64 =
      PointSpacingAlongLineMm(BuildObservations(sim.scans, o.clip, o.reduction), o.values);
  EXPECT_LT(at64, 10.97);
  EXPECT_NEAR(at64, 64 * full, 0.2 * 64 * full);  // a missing column here and there
  std::printf("point spacing along the line: %.4f mm per column, %.2f mm at dN = 64\n", full, at64);
}

// The moments of the accepted deviations, by hand: {-1, 0, 1, 2} (and 9 beyond the gate):
// mean 0.5, m2 = 1.25, m3 = 0 (symmetric), m4 = 2.5625, kurtosis 2.5625 / 1.5625 = 1.64.
TEST(DeviationTest, MomentsOfTheAcceptedPoints) {
  GateOptions gate;
  gate.max_dz_mm = 5.0;
  gate.max_dzf = 100.0;
  const DevSummary d = GatedDev({-1.0, 0.0, 1.0, 2.0, 9.0}, gate);
  ASSERT_EQ(d.accepted, 4u);
  EXPECT_NEAR(d.mean_mm, 0.5, 1e-15);
  EXPECT_NEAR(d.std_mm, std::sqrt(1.25), 1e-15);
  EXPECT_NEAR(d.skewness, 0.0, 1e-15);
  EXPECT_NEAR(d.kurtosis, 1.64, 1e-14);
}

// The arm model of the robot estimate (uncertainty.robot_model "arm", solver/covariance.h)
// against a full nonlinear calibration: one cell of the simulator's arm, noise-free detections
// and no joint noise, so that the fit's offset from the true geometry is the arm's bias alone.
// The covariance's linear model predicts that offset as dp = H^-1 (sum_j C_j A_j) w over the
// points the final gate accepts, w the cell's errors in units of their std (the same draw,
// PerturbedArm from the cell's seed): what its arm term D D^T is the covariance of. The
// errors a tenth of the defaults (0.001 deg, 0.01 mm, 0.001 deg), where the response is
// linear. Measured at 20 profiles per scan: the hand-eye's and the plate's offsets (up to
// 0.058 mm, 0.0013 deg) within 1.3 % of the largest; 5 % leaves room for the fit's
// convergence, while a wrong sign, column or lever moves the prediction by its whole size.
// Not the intrinsics: their response (~1e-4) hangs on the ~90 groove-edge points the gate
// drops, which the linear model, taken at zero error, cannot know (measured: with those points
// counted the prediction for f moves from -3.4e-5 to -8.9e-5 mm; the fit's -4.6e-5; L, alpha
// 50-100 % off their own offsets; the Monte Carlo over cells of docs/uncertainty.md checks
// their std). At the default errors the weak stand-off pair Z_SZ, Z_BR leaves the linear
// regime (0.40 against 0.48 mm predicted).
TEST(CalibrateTest, ArmModelIsTheNonlinearFitsResponse) {
  SimulationOptions so = SmallSimulation("arm", 20);
  so.sigma_v_px = 0.0;
  so.arm_errors = {0.001, 0.01, 0.001, 0.0};  // joint offsets, links, twists; no joint noise
  so.arm_cell_seed = 5;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o = ConfigForSimulation(so, sim.scans).options;
  o.lm.final_stage_gated = true;  // least squares over the accepted points (no Huber scale)
  o.lm.dev_every_iteration = false;
  o.uncertainty.robot_model = RobotErrorModel::kArm;
  o.uncertainty.arm_errors = so.arm_errors;
  const CalibrationResult r = lpcal::Calibrate(sim.scans, o);
  ASSERT_TRUE(r.converged) << (r.warnings.empty() ? "" : r.warnings[0]);
  // The cell's errors, per unit of their std, from the simulator's own draw.
  std::mt19937_64 rng(so.arm_cell_seed);
  const Arm nominal = GenericArm();
  const Arm actual = PerturbedArm(nominal, so.arm_errors, rng);
  const std::array<double, kArmErrorParams> u = ArmErrorStd(so.arm_errors);
  Eigen::VectorXd w(kArmCellErrors);
  for (int i = 0; i < 6; ++i) {
    w[4 * i] = (actual[i].offset_deg - nominal[i].offset_deg) / u[4 * i];
    w[4 * i + 1] = (actual[i].a_mm - nominal[i].a_mm) / u[4 * i + 1];
    w[4 * i + 2] = (actual[i].d_mm - nominal[i].d_mm) / u[4 * i + 2];
    w[4 * i + 3] = (actual[i].alpha_deg - nominal[i].alpha_deg) / u[4 * i + 3];
  }
  const Observations obs = BuildObservations(sim.scans, o.clip, o.reduction);
  const InformationSums sums = AccumulateInformation(
      obs, r.values, o.plate, PlateSurface(o.lm.blend_schedule_mm.back()),
      PointLoss::Gated(r.gate_mm), o.lm.final_stage_residual, o.uncertainty, 2);
  std::vector<int> f;
  for (int i = 0; i < kNumParams; ++i) {
    if (o.optimize[i]) f.push_back(i);
  }
  const int n = static_cast<int>(f.size());
  Eigen::MatrixXd H(n, n), D = Eigen::MatrixXd::Zero(n, kArmCellErrors);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) H(a, b) = sums.H(f[a], f[b]);
    for (const ScanInformation& s : sums.scans) D.row(a) += s.arm_D.row(f[a]);
  }
  const Eigen::VectorXd predicted = H.ldlt().solve(D * w);
  double largest = 0.0;  // mm and deg alike among the poses' parameters
  for (int a = 0; a < n; ++a) {
    if (f[a] >= kHandEyeOffset) largest = std::max(largest, std::abs(predicted[a]));
  }
  ASSERT_GT(largest, 0.02);  // the arm's bias here: hundredths of a millimetre
  int checked = 0;
  for (int a = 0; a < n; ++a) {
    if (f[a] < kHandEyeOffset) continue;  // the intrinsics: see above
    ++checked;
    EXPECT_NEAR(r.values[f[a]] - so.truth[f[a]], predicted[a], 0.05 * largest) << ParamName(f[a]);
  }
  EXPECT_EQ(checked, 12);
}

}  // namespace
}  // namespace lpcal
