// The plate's whole-pitch shifts (solver/pitch_shift.h): the shift itself by hand, the search
// on simulated scans, and a calibration started three pitches over.
#include "solver/pitch_shift.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "model/simulator.h"
#include "solver/calibrate.h"
#include "solver/observations.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

// The paper's truth with a level plate at (10, 20, -30) mm turned rz_deg about Z_B.
ParamVector LevelPlateAt(double rz_deg) {
  ParamVector v = PaperTruth();
  v[kXBR] = 10.0;
  v[kYBR] = 20.0;
  v[kZBR] = -30.0;
  v[kRXBR] = 0.0;
  v[kRYBR] = 0.0;
  v[kRZBR] = rz_deg;
  return v;
}

// base_from_plate turned 90 deg about Z (RZ_BR = 90): X_R points along Y_B and Y_R along
// -X_B, so (i, j) pitches move the plate's origin by 25 (i Y_B - j X_B) mm; nothing else moves.
TEST(PitchShiftTest, ShiftMovesTheOriginAlongThePlateAxes) {
  const ParamVector v = LevelPlateAt(90.0);
  const PlateGeometry plate;  // pitch 25 mm
  const ParamVector s = ShiftPlateByPitches(v, plate, 1, 2);
  EXPECT_NEAR(s[kXBR], 10.0 - 50.0, 1e-12);  // cos/sin of 90 deg: rounding only
  EXPECT_NEAR(s[kYBR], 20.0 + 25.0, 1e-12);
  EXPECT_NEAR(s[kZBR], -30.0, 1e-12);
  for (int i = 0; i < kNumParams; ++i) {
    if (i < kXBR || i > kZBR) {
      EXPECT_EQ(s[i], v[i]) << ParamName(i);
    }
  }
}

TEST(PitchShiftTest, AppliesOnlyWithThePlateTranslationFree) {
  CalibrationOptions o;
  EXPECT_TRUE(PitchShiftApplies(o.optimize));
  o.optimize[kZBR] = false;
  EXPECT_FALSE(PitchShiftApplies(o.optimize));
}

struct Sim {
  SimulationOutput out;
  Observations obs;
};
const Sim& DetectionOnly() {
  static const Sim* sim = [] {
    SimulationOptions so = SmallSimulation("detection-only", 16);
    so.seed = 5;
    auto* s = new Sim{Simulate(so), {}};
    s->obs = BuildObservations(s->out.scans, ClipOptions(), ReductionOptions());
    return s;
  }();
  return *sim;
}

// At the truth the detection noise (0.1 px) leaves almost every point within the 1 mm cap, and
// every scan crosses the central grooves (the scans sweep over x = 0, the line crosses
// y = 0), so a whole pitch either way moves a large share of the points beyond the cap.
// Measured: 0.0025 in place (points at the groove walls), 0.21 one pitch over along X_R,
// 0.27 three over along Y_R: the 1 % margin is 20x below the smallest step and 4x above the
// in-place share.
TEST(PitchShiftTest, TheTruthStaysAndAShiftedPlateIsFoundBack) {
  const Sim& sim = DetectionOnly();
  const PlateGeometry plate;
  const PitchShiftOptions po;
  const PitchShiftResult here = SearchPitchShifts(sim.obs, PaperTruth(), plate, po, 2);
  ASSERT_TRUE(here.searched);
  EXPECT_FALSE(here.Moves()) << here.Describe();
  EXPECT_FALSE(here.ambiguous) << here.Describe();
  EXPECT_LT(here.score_current, 0.5 * po.min_gain) << here.Describe();
  std::printf("in place: %s\n", here.Describe().c_str());
  for (const auto& [i, j] : {std::pair{0, 3}, std::pair{-2, 1}, std::pair{1, 0}}) {
    const ParamVector off = ShiftPlateByPitches(PaperTruth(), plate, i, j);
    const PitchShiftResult r = SearchPitchShifts(sim.obs, off, plate, po, 2);
    EXPECT_EQ(r.shift_x, -i) << r.Describe();
    EXPECT_EQ(r.shift_y, -j) << r.Describe();
    // The way back gives the truth's own score: the same points against the same plate.
    EXPECT_NEAR(r.score_best, here.score_current, 1e-12) << r.Describe();
    EXPECT_GT(r.score_current - r.score_best, 10.0 * po.min_gain) << r.Describe();  // 0.21+
    std::printf("(%d, %d) over: %s\n", i, j, r.Describe().c_str());
  }
}

// The two passes (pitch_shift.h) against the one-pass search over every shift, on the plate in
// place and moved by whole pitches: the same shift, scores and ambiguity to the last bit (the
// full scores are the same sums), with far fewer shifts scored over all the points.
TEST(PitchShiftTest, TwoPassesDecideAsOne) {
  const Sim& sim = DetectionOnly();
  const PlateGeometry plate;
  PitchShiftOptions two, one;
  one.min_coarse_points = std::numeric_limits<size_t>::max();
  for (const auto& [i, j] : {std::pair{0, 0}, std::pair{0, 3}, std::pair{-2, 1}, std::pair{1, 0}}) {
    const ParamVector off = ShiftPlateByPitches(PaperTruth(), plate, i, j);
    const PitchShiftResult a = SearchPitchShifts(sim.obs, off, plate, two, 2);
    const PitchShiftResult b = SearchPitchShifts(sim.obs, off, plate, one, 2);
    EXPECT_EQ(a.shift_x, b.shift_x);
    EXPECT_EQ(a.shift_y, b.shift_y);
    EXPECT_EQ(a.score_current, b.score_current);
    EXPECT_EQ(a.score_best, b.score_best);
    EXPECT_EQ(a.ambiguous, b.ambiguous);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(b.shifts_scored, 81u);
    EXPECT_LE(a.shifts_scored, 10u) << a.Describe();
    std::printf("(%d, %d): %zu of 81 shifts over all %zu points\n", i, j, a.shifts_scored,
                a.points);
  }
}

// A quarter turn about Z_R by hand: RZ_BR 30 -> 120, 210 (= -150), 300 (= -60) deg with a level
// plate; the translation stays.
TEST(PitchShiftTest, QuarterTurnsAboutThePlateNormal) {
  const ParamVector v = LevelPlateAt(30.0);
  const double expected[4] = {30.0, 120.0, -150.0, -60.0};
  for (int k = 0; k < 4; ++k) {
    const ParamVector t = TurnPlateQuarters(v, k);
    EXPECT_NEAR(t[kRZBR], expected[k], 1e-12) << k;
    EXPECT_NEAR(t[kRXBR], 0.0, 1e-12) << k;
    EXPECT_NEAR(t[kRYBR], 0.0, 1e-12) << k;
    EXPECT_EQ(t[kXBR], 10.0);
    EXPECT_EQ(t[kZBR], -30.0);
  }
}

// The half-turned plate fits exactly as well (the plate is symmetric), so a fit that ended
// there is turned back to the twin nearest the start; at the truth nothing turns. These scans
// never come near an edge, so the quarter turns tie too (measured: 4 exact twins).
TEST(PitchShiftTest, TheTwinNearestTheStartIsKept) {
  const Sim& sim = DetectionOnly();
  const PlateGeometry plate;
  const PitchShiftOptions po;
  const PlateTwin here = NearestPlateTwin(sim.obs, PaperTruth(), PaperTruth(), plate, po, 2);
  EXPECT_EQ(here.quarter_turns, 0);
  EXPECT_GE(here.exact_twins, 2);      // the half turn at least
  EXPECT_LT(here.distance_deg, 1e-3);  // acos near 1 resolves ~1e-6 deg; a twin is 90+ away
  const ParamVector half = TurnPlateQuarters(PaperTruth(), 2);
  const PlateTwin back = NearestPlateTwin(sim.obs, half, PaperTruth(), plate, po, 2);
  EXPECT_EQ(back.quarter_turns, 2);
  EXPECT_LT(back.distance_deg, 1e-3);
  std::printf("exact twins at the truth: %d\n", here.exact_twins);
}

// Issue 13: a start three pitches over ends at the truth (or exits 1 with the reason), never
// converged at the wrong place. Table A1 intrinsics and hand-eye, the plate 75 mm over along
// Y_R, converging within the bounds of calibrate_test's DetectionOnlyRecoversTruth (at 16
// instead of 40 profiles: 2x). With the gated final stage the search after it moves the plate
// back (the gate lets the final stage fit the points it accepts, DEV 0.54 -> 0.08 mm, and the
// shift then stands out). With Huber's final stage (the default; its c capped at the gate's
// 1 mm) the plan ends in place at DEV 0.55 mm, a bad failure, and the automatic start's try
// is kept (solver/start_attempts.h): measured with this test's data.
TEST(PitchShiftTest, ACalibrationStartedThreePitchesOverEndsAtTheTruth) {
  const Sim& sim = DetectionOnly();
  for (const bool gated : {true, false}) {
    CalibrationOptions o;
    HoldFixedAtTruth(PaperTruth(), &o);
    o.lm.dev_every_iteration = false;
    o.lm.final_stage_gated = gated;
    o.uncertainty.enabled = false;
    const ParamVector start = ShiftPlateByPitches(PaperTruth(), o.plate, 0, 3);
    for (int i = kXBR; i < kNumParams; ++i) o.values[i] = start[i];
    const CalibrationResult r = Calibrate(sim.out.scans, o);
    ASSERT_TRUE(r.converged) << (r.warnings.empty() ? "" : r.warnings[0]);
    bool moved_back = false;
    for (const ShiftSearchRecord& s : r.shift_searches) {
      moved_back |= s.applied && s.shift_x == 0 && s.shift_y == -3;
    }
    if (gated) {
      EXPECT_TRUE(moved_back);
      EXPECT_EQ(r.KeptAttempt(), "plan");
    } else {
      EXPECT_TRUE(moved_back || r.KeptAttempt() == "automatic start") << r.KeptAttempt();
    }
    const ParamVector& t = PaperTruth();
    for (int i : {kXSZ, kYSZ, kZSZ, kXBR, kYBR, kZBR}) {
      EXPECT_LT(std::abs(r.values[i] - t[i]), 0.06) << ParamName(i) << " gated " << gated;  // mm
    }
    for (int i : {kRXSZ, kRYSZ, kRZSZ, kRXBR, kRYBR, kRZBR}) {
      EXPECT_LT(std::abs(r.values[i] - t[i]), 0.03) << ParamName(i) << " gated " << gated;  // deg
    }
  }
}

}  // namespace
}  // namespace lpcal
