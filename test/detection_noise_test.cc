// sigma_v from the flat-top second differences (solver/detection_noise.h): the difference
// against hand computations, and the measurement against the simulator's detection noise
// with and without the paper robot's per-scan error.
#include "solver/detection_noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "model/simulator.h"
#include "test/small_simulation.h"

namespace lpcal {
namespace {

// q = 2 + 0.5 a + 0.1 (-1)^a on columns 0..7: a line (cancelled) plus an alternating noise
// whose second difference is +-4 x 0.1 at every triplet, so |d| = 0.4 / sqrt(6) everywhere.
TEST(DetectionNoiseTest, AlternatingNoiseOnALine) {
  std::vector<std::pair<double, double>> points;
  for (int a = 7; a >= 0; --a) {  // given in reverse: sorted by the column first
    points.emplace_back(a, 2.0 + 0.5 * a + 0.1 * (a % 2 == 0 ? 1.0 : -1.0));
  }
  std::vector<double> d;
  AppendSecondDifferences(points, &d);
  ASSERT_EQ(d.size(), 6u);
  for (size_t k = 0; k < d.size(); ++k) {
    // The first triplet (columns 0, 1, 2) has noise +, -, +: d = (0.1 + 0.2 + 0.1) / sqrt(6).
    const double expected = (k % 2 == 0 ? 1.0 : -1.0) * 0.4 / std::sqrt(6.0);
    EXPECT_NEAR(d[k], expected, 1e-14) << k;  // rounding of q ~ 4e-16, times the weights
  }
}

// Unequal steps h1 = 1, h2 = 2 (columns 0, 1, 3): the weights (h2, -(h1 + h2), h1) / sqrt(14)
// cancel any line; a bump delta on the middle point gives -3 delta / sqrt(14).
TEST(DetectionNoiseTest, UnequalStepsCancelALine) {
  std::vector<double> d;
  AppendSecondDifferences({{0.0, 1.0}, {1.0, 1.25}, {3.0, 1.75}}, &d);  // slope 0.25
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0], 0.0, 1e-15);
  d.clear();
  AppendSecondDifferences({{0.0, 1.0}, {1.0, 1.25 + 0.3}, {3.0, 1.75}}, &d);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0], -3.0 * 0.3 / std::sqrt(14.0), 1e-15);
}

// A gap (one step more than 3 times the other: points missing between) is not a triplet.
TEST(DetectionNoiseTest, AGapIsSkipped) {
  std::vector<double> d;
  AppendSecondDifferences({{0.0, 0.0}, {1.0, 0.0}, {5.0, 0.0}}, &d);  // 4 > 3
  EXPECT_TRUE(d.empty());
  AppendSecondDifferences({{0.0, 0.0}, {1.0, 0.0}, {4.0, 0.0}}, &d);  // 3: kept
  EXPECT_EQ(d.size(), 1u);
}

// At the true parameters of a simulation whose detection noise is 0.1 px, with the paper
// robot's rigid error per scan or without it: the measurement is 0.1 px within 5 %. Over
// 1.3 x 10^4 second differences (measured) the median's sampling error is ~1.1 % (1.25 /
// sqrt(n)), so 5 % is 4.5 of it; measured 0.0988 and 0.0991 px. A robot error left in
// would show as the flat-top residuals' own spread: 0.19 px on the paper preset at 40
// profiles (docs/uncertainty.md, the GUM's former u_V). The simulator's noise is independent
// per point.
TEST(DetectionNoiseTest, MeasuresTheSimulatedNoiseThroughTheRobotsError) {
  for (const char* preset : {"detection-only", "paper"}) {
    const SimulationOptions so = SmallSimulation(preset, 12);
    ASSERT_EQ(so.sigma_v_px, 0.1);
    const SimulationOutput sim = Simulate(so);
    const CalibrationOptions options;
    const Observations obs = BuildObservations(sim.scans, options.clip, options.reduction);
    const DetectionNoise n = MeasureDetectionNoise(obs, so.truth, options.plate);
    std::printf("%s: sigma_v %.5f px from %zu second differences\n", preset, n.sigma_v, n.triplets);
    EXPECT_GT(n.triplets, 10000u) << preset;
    EXPECT_NEAR(n.sigma_v, 0.1, 0.005) << preset;
  }
}

// Every k-th profile (the final stage's loss takes sigma_v so, solver/lm_calibration.cc): the
// same second differences as the observations cut down to those profiles by hand, so the
// same sigma_v to the bit; and a quarter of the profiles still measures the simulated 0.1 px.
TEST(DetectionNoiseTest, EveryKthProfile) {
  const SimulationOptions so = SmallSimulation("detection-only", 12);
  const SimulationOutput sim = Simulate(so);
  const CalibrationOptions options;
  const Observations obs = BuildObservations(sim.scans, options.clip, options.reduction);
  Observations cut = obs;
  cut.profiles.clear();
  for (size_t k = 0; k < obs.profiles.size(); k += 4) cut.profiles.push_back(obs.profiles[k]);
  const DetectionNoise strided = MeasureDetectionNoise(obs, so.truth, options.plate, 2, 4);
  const DetectionNoise by_hand = MeasureDetectionNoise(cut, so.truth, options.plate, 1);
  const DetectionNoise all = MeasureDetectionNoise(obs, so.truth, options.plate, 2);
  EXPECT_EQ(strided.triplets, by_hand.triplets);
  EXPECT_EQ(strided.sigma_v, by_hand.sigma_v);
  std::printf("%zu of %zu profiles: %zu of %zu second differences\n", cut.profiles.size(),
              obs.profiles.size(), strided.triplets, all.triplets);
  EXPECT_LT(strided.triplets, all.triplets / 2);  // a quarter of the profiles
  EXPECT_GT(strided.triplets, 2500u);
  // 1.25 / sqrt(n) of the estimate at n > 2,500 is under 2.5 %: 8 % is over 3 of it.
  EXPECT_NEAR(strided.sigma_v, 0.1, 0.008);
}

}  // namespace
}  // namespace lpcal
