// Automatic starts (solver/auto_start.h): the poses found from the data against the
// simulator's truth, and the calibration from them against the one started at the truth, on
// the paper's cell and on a second geometry, with and without gross outliers.
#include "solver/auto_start.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "model/pose.h"
#include "model/simulator.h"
#include "solver/calibrate.h"
#include "solver/observations.h"
#include "solver/simulation_config.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

// The rotation angle between two poses' rotations (deg) and their translations' distance.
double RotationAngleDeg(const double* a, const double* b) {
  const Rigid3<double> ra = RigidFromPose(a), rb = RigidFromPose(b);
  double trace = 0.0;  // trace(Ra^T Rb)
  for (int i = 0; i < 9; ++i) trace += ra.R[i] * rb.R[i];
  return std::acos(std::clamp(0.5 * (trace - 1.0), -1.0, 1.0)) / kDegToRad;
}
double TranslationMm(const double* a, const double* b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

// The paper's cell at 20 profiles a scan; the second geometry: the sensor rolled 90 deg on
// the flange (about Z_Z), the plate yawed 30 deg about Z_B, every stand-off 15 mm longer.
SimulationOptions PaperCell() {
  SimulationOptions so = SmallSimulation("paper", 20);
  so.seed = 3;
  return so;
}
SimulationOptions SecondGeometry() {
  SimulationOptions so = PaperCell();
  double* he = so.truth.data() + kHandEyeOffset;
  const double x = he[0], y = he[1];
  he[0] = -y;  // Rz(90) t
  he[1] = x;
  he[5] += 90.0;  // Rz(90) R: RZ + 90 in R = Rz Ry Rx
  so.truth[kRZBR] += 30.0;
  for (ScanPlanEntry& e : so.plan) e.standoff_mm += 15.0;
  return so;
}

// The configuration `lpcal simulate` writes (Table A1's start, the fixed parameters at the
// truth, DEV_max at the data's noise floor, the simulated robot's accuracy stated).
CalibrationOptions AutoOptions(const SimulationOptions& so, const ScanSet& scans, bool hand_eye,
                               bool plate) {
  CalibrationOptions o = ConfigForSimulation(so, scans).options;
  o.lm.dev_every_iteration = false;
  if (hand_eye) o.hand_eye_start = StartSource::kAuto;
  if (plate) o.plate_start = StartSource::kAuto;
  return o;
}

// The calibration from the automatic start ends where the one started at the truth ends (the
// same minimum: within TOL_SAME of a std; see its reason below), and every free parameter
// lies within 3 reported std of the truth (issue 13's criterion).
void ExpectTheCommonMinimum(const SimulationOptions& so, double outliers) {
  SimulationOptions sim = so;
  sim.outlier_fraction = outliers;
  sim.dropout_fraction = outliers > 0.0 ? 0.02 : 0.0;
  const SimulationOutput out = Simulate(sim);
  const CalibrationResult a = Calibrate(out.scans, AutoOptions(sim, out.scans, true, true));
  ASSERT_TRUE(a.converged) << (a.warnings.empty() ? "" : a.warnings.back());
  ASSERT_TRUE(a.auto_start.has_value());
  EXPECT_EQ(a.hand_eye_start, StartSource::kAuto);
  EXPECT_EQ(a.plate_start, StartSource::kAuto);
  CalibrationOptions from_truth = AutoOptions(sim, out.scans, false, false);
  for (int i = kHandEyeOffset; i < kNumParams; ++i) from_truth.values[i] = so.truth[i];
  const CalibrationResult t = Calibrate(out.scans, from_truth);
  ASSERT_TRUE(t.converged);
  // TOL_SAME: without outliers the two ends differ by the solver's tolerances and the final
  // stage's per-profile loss floors taken at its start, which follow the start continuously
  // (solver/point_loss.h: 6.5e-7 std at most, measured on both cells); with them, the gate's
  // accept-or-reject of points near it is discrete and the two paths end a few gated points apart
  // (0.018 std at most, measured). Another minimum lies whole std or a plate pitch away.
  const double tol_same = outliers > 0.0 ? 0.1 : 1e-4;
  for (int i = 0; i < kNumParams; ++i) {
    if (!a.optimized[i]) continue;
    const double std = a.covariance.Std(i);
    ASSERT_GT(std, 0.0) << ParamName(i);
    EXPECT_LT(std::abs(a.values[i] - t.values[i]), tol_same * std) << ParamName(i);
    EXPECT_LT(std::abs(a.values[i] - so.truth[i]), 3.0 * std) << ParamName(i);
  }
}

TEST(AutoStartTest, FindsBothPosesNearTheTruthOnThePaperCell) {
  const SimulationOptions so = PaperCell();
  const SimulationOutput out = Simulate(so);
  const CalibrationOptions o = AutoOptions(so, out.scans, true, true);
  const Observations obs = BuildObservations(out.scans, o.clip, o.reduction);
  const AutoStartResult r = FindAutoStart(obs, o.values, o.optimize, o.plate, true, true, 0);
  ASSERT_TRUE(r.failure.empty()) << r.failure;
  // Within the calibration's basin with room to spare: from +-15 deg / +-30 mm it reached the
  // truth from every start that was not a plate period off (docs/benchmarks.md, "The basin").
  // The translations are the loosest: the tilts alone tell Z_SZ from Z_BR (8-9 mm measured).
  const double* found_he = r.values.data() + kHandEyeOffset;
  const double* found_plate = r.values.data() + kPlateOffset;
  EXPECT_LT(RotationAngleDeg(found_he, so.truth.data() + kHandEyeOffset), 5.0);
  EXPECT_LT(TranslationMm(found_he, so.truth.data() + kHandEyeOffset), 20.0);
  EXPECT_LT(RotationAngleDeg(found_plate, so.truth.data() + kPlateOffset), 5.0);
  EXPECT_LT(TranslationMm(found_plate, so.truth.data() + kPlateOffset), 20.0);
  // The intrinsics come back as given (the top-face fit refines them only on the way).
  for (int i = 0; i < kHandEyeOffset; ++i) EXPECT_EQ(r.values[i], o.values[i]) << ParamName(i);
  // The plate's half-turn twin always ties; the one kept has X_R along +X_B (the truth's
  // RZ_BR is 0.5 deg, so that is the truth's own).
  EXPECT_GE(r.plate_twins, 2);
  // The kept place beats every other turn and pitch shift by the factor the pitch-shift search
  // needs to move a plate (max_ratio 0.5, solver/pitch_shift.h); measured 0.067 against 0.163
  // at 53 profiles.
  EXPECT_LT(r.in_plane_score, 0.5 * r.in_plane_score_second);
  // The same data, the same start (fixed chunking, no random choice).
  const AutoStartResult again = FindAutoStart(obs, o.values, o.optimize, o.plate, true, true, 0);
  EXPECT_EQ(again.values, r.values);
}

TEST(AutoStartTest, PaperCellReachesTheCommonMinimum) { ExpectTheCommonMinimum(PaperCell(), 0.0); }

TEST(AutoStartTest, SecondGeometryReachesTheCommonMinimum) {
  ExpectTheCommonMinimum(SecondGeometry(), 0.0);
}

TEST(AutoStartTest, TenPercentGrossOutliersReachTheCommonMinimum) {
  ExpectTheCommonMinimum(PaperCell(), 0.10);
}

TEST(AutoStartTest, OnlyThePlateFromTheData) {
  const SimulationOptions so = SecondGeometry();
  const SimulationOutput out = Simulate(so);
  CalibrationOptions o = AutoOptions(so, out.scans, false, true);
  for (int i = kHandEyeOffset; i < kPlateOffset; ++i) o.values[i] = so.truth[i];
  const Observations obs = BuildObservations(out.scans, o.clip, o.reduction);
  const AutoStartResult r = FindAutoStart(obs, o.values, o.optimize, o.plate, false, true, 0);
  ASSERT_TRUE(r.failure.empty()) << r.failure;
  for (int i = kHandEyeOffset; i < kPlateOffset; ++i) EXPECT_EQ(r.values[i], o.values[i]);
  EXPECT_LT(RotationAngleDeg(r.values.data() + kPlateOffset, so.truth.data() + kPlateOffset), 5.0);
  EXPECT_LT(TranslationMm(r.values.data() + kPlateOffset, so.truth.data() + kPlateOffset), 20.0);
}

TEST(AutoStartTest, AnAutomaticPoseHeldFixedIsRefused) {
  const SimulationOptions so = PaperCell();
  const SimulationOutput out = Simulate(so);
  CalibrationOptions o = AutoOptions(so, out.scans, true, false);
  o.optimize[kRZSZ] = false;
  const CalibrationResult r = Calibrate(out.scans, o);
  EXPECT_TRUE(r.refused);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings[0].find("RZ_SZ is \"auto\" but not optimized"), std::string::npos)
      << r.warnings[0];
}

TEST(AutoStartTest, TooFewPointsIsAFailureWithTheReason) {
  SimulationOptions so = PaperCell();
  so.profiles_per_scan = 2;
  const SimulationOutput out = Simulate(so);
  CalibrationOptions o = AutoOptions(so, out.scans, true, true);
  o.reduction.dN = 128;  // 5 points a profile, 150 in all: fewer than the 200 needed
  const Observations obs = BuildObservations(out.scans, o.clip, o.reduction);
  const AutoStartResult r = FindAutoStart(obs, o.values, o.optimize, o.plate, true, true, 0);
  EXPECT_NE(r.failure.find("too few to find the plate's top face"), std::string::npos) << r.failure;
  EXPECT_NE(r.Describe().find("no automatic start"), std::string::npos);
}

}  // namespace
}  // namespace lpcal
