// Powell's direction-set method (solver/powell.h) on functions with known minima, the gate of
// eq. 17 on a constructed case, and the paper's Powell calibration on a reduced simulation
// against Levenberg-Marquardt (solver/powell_calibration.h).
#include "solver/powell.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "model/simulator.h"
#include "solver/calibrate.h"
#include "solver/deviation.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

TEST(PowellTest, BracketContainsTheMinimumOnEitherSide) {
  for (double centre : {5.0, -3.0, 0.3}) {
    int calls = 0;
    auto phi = [&](double t) {
      ++calls;
      return (t - centre) * (t - centre);
    };
    const LineBracket br = BracketMinimum(phi, phi(0.0), 1.0, 60);
    ASSERT_TRUE(br.found) << centre;
    EXPECT_LE(std::min(br.a, br.c), centre);
    EXPECT_GE(std::max(br.a, br.c), centre);
    EXPECT_LE(br.fb, br.fa);
    EXPECT_LE(br.fb, br.fc);
    EXPECT_DOUBLE_EQ(br.fb, phi(br.b));
    EXPECT_LT(calls, 12) << centre;  // golden growth: 5 needs ~4 steps of 1, 1.6, 2.6, ...
  }
}

TEST(PowellTest, BracketReportsAFunctionThatKeepsFalling) {
  const LineBracket br = BracketMinimum([](double t) { return -t; }, 0.0, 1.0, 10);
  EXPECT_FALSE(br.found);
  EXPECT_GT(br.b, 100.0);  // 1.618^11 ≈ 199 steps out, the best point seen
}

TEST(PowellTest, BrentFindsTheMinimumWithinTheTolerance) {
  // phi' = 0.1 - sin t: the minimum nearest 0 downhill is at pi - asin(0.1) (phi'' = -cos t > 0).
  auto phi = [](double t) { return std::cos(t) + 0.1 * t; };
  const double expected = M_PI - std::asin(0.1);
  const LineBracket br = BracketMinimum(phi, phi(0.0), 1.0, 60);
  ASSERT_TRUE(br.found);
  const LineMinimum m = BrentMinimize(phi, br, 1e-8, 100);
  // Brent's method stops when the interval is within ±2 tolerance of its best point.
  EXPECT_NEAR(m.t, expected, 4e-8);
  EXPECT_LT(m.iterations, 30);  // parabolic steps: superlinear near a smooth minimum
}

PowellOptions Tight() {
  PowellOptions o;
  o.line_tolerance = 1e-9;
  o.sweep_tolerance = 1e-14;
  o.max_sweeps = 2000;
  return o;
}

// f = sum_i lambda_i (q_i . (x - x*))^2 with eigenvalues 1 ... 1e4 on a rotated basis: a
// narrow valley oblique to every coordinate, which a coordinate search crosses in tiny steps.
TEST(PowellTest, BadlyScaledQuadratic) {
  const int n = 4;
  const std::vector<double> target = {1.0, -2.0, 0.5, 3.0};
  const std::vector<double> lambda = {1.0, 10.0, 1e3, 1e4};
  // q: an orthonormal basis from a fixed rotation (Householder reflection of a fixed vector).
  const std::vector<double> w = {0.5, -0.5, 0.5, 0.5};  // unit
  auto f = [&](const std::vector<double>& x) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      // q_i = e_i - 2 w w_i  (rows of I - 2 w w^T)
      double d = 0.0;
      for (int k = 0; k < n; ++k)
        d += ((i == k ? 1.0 : 0.0) - 2.0 * w[i] * w[k]) * (x[k] - target[k]);
      sum += lambda[i] * d * d;
    }
    return sum;
  };
  const PowellResult r = PowellMinimize(f, {0.0, 0.0, 0.0, 0.0}, Tight());
  ASSERT_TRUE(r.converged) << r.message;
  // At f <= 1e-12 the weakest direction (lambda 1) is within 1e-6 of the minimum.
  EXPECT_LT(r.f, 1e-12);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(r.x[i], target[i], 1e-5) << i;
  EXPECT_LT(r.sweeps, 50);  // conjugate directions: a quadratic takes ~n sweeps, not thousands
}

TEST(PowellTest, Rosenbrock) {
  auto f = [](const std::vector<double>& x) {
    return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
  };
  const PowellResult r = PowellMinimize(f, {-1.2, 1.0}, Tight());
  ASSERT_TRUE(r.converged) << r.message;
  // f ≈ (x - 1)^2 scale near (1, 1) along the valley: f < 1e-10 means |x - 1| < ~1e-4.
  EXPECT_LT(r.f, 1e-10);
  EXPECT_NEAR(r.x[0], 1.0, 1e-4);
  EXPECT_NEAR(r.x[1], 1.0, 2e-4);
}

TEST(PowellTest, HooksSeeEverySweepAndCanStop) {
  int begun = 0, ended = 0;
  PowellHooks hooks;
  hooks.begin_sweep = [&](const std::vector<double>&) { ++begun; };
  hooks.end_sweep = [&](const PowellSweepRecord& s) {
    ++ended;
    EXPECT_EQ(s.sweep, ended);
    return s.sweep < 2;
  };
  auto f = [](const std::vector<double>& x) {
    return 100.0 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1.0 - x[0], 2);
  };
  const PowellResult r = PowellMinimize(f, {-1.2, 1.0}, Tight(), hooks);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.sweeps, 2);
  EXPECT_EQ(begun, 2);
  EXPECT_EQ(ended, 2);
}

// Eq. 17 iterated: 40 points at |e| = 0.1, one at 0.45, one at 0.95, one at 3.0, maxDZ 1,
// maxDZF 5. By hand: gate 1 -> 42 points, DEV^2 = (40*0.01 + 0.2025 + 0.9025)/42, DEV 0.18930,
// gate 0.94650 -> 0.95 drops -> 41 points, DEV^2 = 0.6025/41, DEV 0.121224, gate 0.60612 ->
// 0.45 stays: fixed point.
TEST(GateTest, DropsExactlyThePointsEq17Says) {
  std::vector<double> e;
  for (int i = 0; i < 40; ++i) e.push_back(i % 2 ? 0.1 : -0.1);
  e.push_back(0.45);
  e.push_back(-0.95);
  e.push_back(3.0);
  GateOptions gate;
  gate.max_dz_mm = 1.0;
  gate.max_dzf = 5.0;
  const DevSummary d = GatedDev(e, gate);
  EXPECT_EQ(d.accepted, 41u);
  EXPECT_EQ(d.rejected, 2u);
  EXPECT_NEAR(d.dev_mm, std::sqrt(0.6025 / 41.0), 1e-12);
  EXPECT_NEAR(d.gate_mm, 5.0 * std::sqrt(0.6025 / 41.0), 1e-12);  // the last threshold applied
}

// Powell's merit under a fixed gate counts exactly the points whose |e| is below it.
TEST(GateTest, GatedSquaresMatchesTheResiduals) {
  SimulationOptions so = SmallSimulation("paper", 6);
  so.seed = 3;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;  // Table A1: far enough off that many points lie beyond the gate
  const Observations obs = BuildObservations(sim.scans, o.clip, o.reduction);
  const std::vector<double> e = PlateResiduals(obs, o.values, o.plate, PlateSurface(), 1);
  for (double threshold : {0.05, 0.3, 1.0}) {
    double sum = 0.0;
    size_t n = 0;
    for (double x : e) {
      if (std::abs(x) < threshold) sum += x * x, ++n;
    }
    ASSERT_GT(n, 0u);
    ASSERT_LT(n, e.size());  // the case exercises both sides of the gate
    for (int threads : {1, 2}) {
      const GatedSum s = GatedSquares(obs, o.values, o.plate, threshold, threads);
      EXPECT_EQ(s.accepted, n) << threshold;
      EXPECT_NEAR(s.sum_sq, sum, 1e-9 * sum) << threshold;  // summation order differs
    }
  }
}

struct PowellVsLm {
  CalibrationResult lm, powell;
};

PowellVsLm CalibrateBoth(int seed, bool with_lm, const ReductionOptions& reduction,
                         int max_iterations) {
  SimulationOptions so = SmallSimulation("paper", 40);
  so.seed = 11;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;
  HoldFixedAtTruth(so.truth, &o);
  o.reduction = reduction;
  o.dev_max_mm = 0.17;  // the simulator's choice for the paper preset (1.2 x DEV at truth)
  o.lm.dev_every_iteration = false;
  o.powell.seed = seed;
  o.powell.max_iterations = max_iterations;
  if (max_iterations < 10) {  // a short run: reproducibility only, no second try
    o.powell.search.max_sweeps = 30;
    o.fallback_to_auto_start = false;
  }
  PowellVsLm out;
  if (with_lm) out.lm = Calibrate(sim.scans, o);
  o.method = SolverMethod::kPowell;
  out.powell = Calibrate(sim.scans, o);
  return out;
}

TEST(PowellCalibrationTest, ReachesTheDevOfLevenbergMarquardt) {
  const PowellVsLm r = CalibrateBoth(1, true, {16, 2}, 100);  // 12 k points: seconds
  ASSERT_TRUE(r.lm.converged);
  ASSERT_TRUE(r.powell.converged) << (r.powell.warnings.empty() ? "" : r.powell.warnings.front());
  EXPECT_EQ(r.powell.method, SolverMethod::kPowell);
  EXPECT_TRUE(r.powell.gauge.empty());  // the paper's fixed set leaves no null direction
  // The acceptance: Powell's DEV within 2 % of LM's. LM minimizes the same gated
  // squares in its final stage, so it should not lose by more than a trace either.
  EXPECT_LT(r.powell.dev_mm, r.lm.dev_mm * 1.02);
  EXPECT_LT(r.lm.dev_mm, r.powell.dev_mm * 1.001);
  EXPECT_GT(r.powell.evaluations, 1000);  // a derivative-free search: thousands of DEVs
  EXPECT_GE(r.powell.stages.size(), 2u);  // the first local minimum and at least one restart
  // The stop rule (powell_calibration.h): the search ended at the first restart that did not
  // lower the best DEV by 0.02 % of it (a worse minimum lowers it by nothing); every restart
  // before it lowered it by more (DEV is below DEV_max here from the first local minimum on,
  // so nothing else keeps the search going).
  const double tolerance = CalibrationOptions().powell.dev_tolerance;
  double best = HUGE_VAL;
  int restarts = 0;
  for (size_t k = 0; k < r.powell.stages.size(); ++k) {
    const StageRecord& s = r.powell.stages[k];
    if (s.blur_mm > 0.0) continue;  // the coarse start
    if (std::isfinite(best)) {
      ++restarts;
      const double decrease = std::max(0.0, best - s.dev_mm) / best;
      if (k + 1 == r.powell.stages.size()) {
        EXPECT_LT(decrease, tolerance) << "stage " << k;
      } else {
        EXPECT_GE(decrease, tolerance) << "stage " << k;
      }
    }
    best = std::min(best, s.dev_mm);
  }
  EXPECT_GE(restarts, 1);
}

TEST(PowellCalibrationTest, RestartsAreReproducibleWithTheSeed) {
  const PowellVsLm a = CalibrateBoth(5, false, {32, 4}, 3);
  const PowellVsLm b = CalibrateBoth(5, false, {32, 4}, 3);
  ASSERT_GE(a.powell.stages.size(), 2u);  // restarts were drawn
  ASSERT_EQ(a.powell.history.size(), b.powell.history.size());
  for (size_t i = 0; i < a.powell.history.size(); ++i) {
    EXPECT_EQ(a.powell.history[i].dev_mm, b.powell.history[i].dev_mm) << i;
  }
  for (int i = 0; i < kNumParams; ++i) EXPECT_EQ(a.powell.values[i], b.powell.values[i]) << i;
  EXPECT_EQ(a.powell.evaluations, b.powell.evaluations);
}

// The restarts of eq. 16 never move the plate (Table A1: RI 0) and a hand-eye turned 90 deg
// about Z is beyond them: the search from the given start fails, the one from the automatic
// start that follows (solver/start_attempts.h, as for LM) reaches the truth and is kept.
TEST(PowellCalibrationTest, AFarOffStartEndsAtTheTruthFromTheAutomaticStart) {
  const SimulationOutput sim = Simulate(SmallSimulation("detection-only", 12));
  CalibrationOptions o;
  HoldFixedAtTruth(PaperTruth(), &o);
  o.values[kRZSZ] += 90.0;
  o.method = SolverMethod::kPowell;
  o.reduction = {16, 1};  // 7 k points: a merit evaluation in a fraction of a ms
  // The failing search gives up sooner than the default 100; from the automatic start the
  // stop rule was met at the 3rd restart.
  o.powell.max_iterations = 5;
  const CalibrationResult r = Calibrate(sim.scans, o);
  EXPECT_TRUE(r.converged) << (r.warnings.empty() ? "" : r.warnings[0]);
  ASSERT_EQ(r.attempts.size(), 2u);
  EXPECT_EQ(r.attempts[0].plan, "plan");
  EXPECT_FALSE(r.attempts[0].converged);
  EXPECT_EQ(r.attempts[1].plan, "automatic start");
  EXPECT_TRUE(r.attempts[1].kept);
  ASSERT_TRUE(r.auto_start.has_value());
  EXPECT_TRUE(r.auto_start_fallback);
  // At the truth, not in a wrong minimum (a groove pitch is 25 mm, the start 90 deg off):
  // the tolerances of calibrate_test's LM case.
  double translation = 0.0, rotation = 0.0;
  for (int i : {kXSZ, kYSZ, kZSZ, kXBR, kYBR, kZBR}) {
    translation = std::max(translation, std::abs(r.values[i] - PaperTruth()[i]));
  }
  for (int i : {kRXSZ, kRYSZ, kRZSZ, kRXBR, kRYBR, kRZBR}) {
    rotation = std::max(rotation, std::abs(r.values[i] - PaperTruth()[i]));
  }
  EXPECT_LT(translation, 2.0);
  EXPECT_LT(rotation, 0.5);
}

// Every parameter free (but sx, sz, which image rows cannot carry): the gauge (solver/gauge.h)
// holds theta and dU, the model's exactly null directions (theta with the hand-eye rotation,
// dU with f: docs/model.md, "The gauge"), at their start values for Powell's search as for
// LM's, and names them in the warnings. A short search (3 local minimizations of at most 30
// sweeps): what is checked is what the search is allowed to move, not where it ends.
TEST(PowellCalibrationTest, HoldsTheGauge) {
  SimulationOptions so = SmallSimulation("paper", 40);
  so.seed = 11;
  const SimulationOutput sim = Simulate(so);
  CalibrationOptions o;
  HoldFixedAtTruth(so.truth, &o);
  for (int i = 0; i < kNumParams; ++i) o.optimize[i] = i != kSX && i != kSZ;
  o.reduction = {32, 4};
  o.method = SolverMethod::kPowell;
  o.powell.max_iterations = 3;
  o.powell.search.max_sweeps = 30;
  o.fallback_to_auto_start = false;
  const CalibrationResult r = Calibrate(sim.scans, o);
  std::vector<int> held;
  for (const GaugeHold& h : r.gauge) held.push_back(h.param);
  for (int i : {static_cast<int>(kTheta), static_cast<int>(kDU)}) {
    EXPECT_NE(std::find(held.begin(), held.end(), i), held.end()) << ParamName(i) << " not held";
    EXPECT_EQ(r.values[i], o.values[i]) << ParamName(i);  // at its start value, untouched
    EXPECT_FALSE(r.optimized[i]) << ParamName(i);
  }
  int named = 0;
  for (const std::string& w : r.warnings) named += w.find("theta") != std::string::npos;
  EXPECT_GE(named, 1);
}

}  // namespace
}  // namespace lpcal
